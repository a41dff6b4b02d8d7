// The fused MADDPG and MATD3 updates (rl/deterministic_fused.h) against LibTorch autograd: the
// gradients of an update for every network shape, parameters after several steps (MATD3 with
// its policy delay), determinism on one and two threads, and the refusals.
#include "rl/deterministic_fused.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rng.h"
#include "fused_test_support.h"
#include "rl/maddpg.h"
#include "rl/matd3.h"
#include "rl/networks.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl {
namespace {

using fused_test::expect_tensors_match;
using fused_test::mlp_parameter_sizes;
using fused_test::relative_error;

constexpr double kTolerance = 1e-4;
constexpr int kAgents = 3, kObs = 5, kBatch = 24;

ReplayBuffer filled_replay(int heads) { return fused_test::filled_replay(kAgents, kObs, heads); }

enum class Learner { kMaddpg, kMatd3 };

struct Shape {
  std::string name;
  Learner learner;
  bool shared_actor;
  bool agent_index;
  CriticView view;
  int heads;
};

void PrintTo(const Shape& shape, std::ostream* os) { *os << shape.name; }

TrainConfig config_of(const Shape& shape, UpdateKernels kernels, int threads, int policy_delay) {
  TrainConfig config;
  config.algorithm = shape.learner == Learner::kMaddpg ? Algorithm::kMaddpg : Algorithm::kMatd3;
  config.hidden_sizes = {16, 12};
  config.shared_actor = shape.shared_actor;
  config.actor_agent_index = shape.agent_index;
  config.critic_view = shape.view;
  config.batch_size = kBatch;
  config.threads = threads;
  config.update_kernels = kernels;
  config.policy_delay = policy_delay;
  return config;
}

// One agent of either learner behind the interface the tests need.
struct Agent {
  std::unique_ptr<Maddpg> maddpg;
  std::unique_ptr<Matd3> matd3;
  UpdateStats update(const ReplayBatch& batch) {
    return maddpg ? maddpg->update(batch) : matd3->update(batch);
  }
  DeterministicAgentState state() const { return maddpg ? maddpg->state() : matd3->state(); }
  torch::Tensor act(const torch::Tensor& observations) {
    return maddpg ? maddpg->act(observations, Acting::kDeterministic)
                  : matd3->act(observations, Acting::kDeterministic);
  }
};

// Networks from torch seed 11 whatever the kernels and threads.
Agent make_agent(const Shape& shape, UpdateKernels kernels, int threads = 1, int policy_delay = 1) {
  torch::manual_seed(11);
  const TrainConfig config = config_of(shape, kernels, threads, policy_delay);
  Agent agent;
  if (shape.learner == Learner::kMaddpg) {
    agent.maddpg = std::make_unique<Maddpg>(config, kAgents, kObs, shape.heads, 21);
  } else {
    agent.matd3 = std::make_unique<Matd3>(config, kAgents, kObs, shape.heads, 21);
  }
  return agent;
}

class FusedDeterministicTest : public ::testing::TestWithParam<Shape> {};

// The critic gradient of the LibTorch update before its actor step: the actor's loss is taken
// through the critic, so LibTorch's backward of it adds to the critic's gradient buffer too
// (harmless: the next critic step zeroes it), which the fused update does not do.
// - MATD3 (policy delay 2): the first update is a critic step alone.
// - MADDPG: its critic loss, taken here with the fresh reference agent's networks.
torch::Tensor reference_critic_gradient(const Shape& shape, const ReplayBatch& batch) {
  Agent reference = make_agent(shape, UpdateKernels::kLibTorch, 1, 2);
  if (reference.matd3) {
    reference.update(batch);
    return reference.state().critic_gradient;
  }
  Maddpg& agent = *reference.maddpg;
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    const double gamma = config_of(shape, UpdateKernels::kLibTorch, 1, 2).gamma;
    target = batch.rewards + gamma * (1.0 - batch.terminals) *
                                 agent.critic_target()->forward(
                                     batch.next_observations,
                                     agent.actor_target()->mean_action(batch.next_observations));
  }
  torch::mse_loss(agent.critic()->forward(batch.observations, batch.actions), target).backward();
  return agent.state().critic_gradient;
}

TEST_P(FusedDeterministicTest, GradientsOfAnUpdateMatchAutograd) {
  const Shape& shape = GetParam();
  const ReplayBuffer replay = filled_replay(shape.heads);
  Rng rng(8);
  const ReplayBatch batch = replay.sample(kBatch, rng);
  // The critic gradient of the first update (MATD3: a critic step alone, delay 2).
  Agent critic_only = make_agent(shape, UpdateKernels::kFused, 1, 2);
  critic_only.update(batch);
  // Whole updates (delay 1: every update also steps the actor).
  Agent reference = make_agent(shape, UpdateKernels::kLibTorch);
  Agent fused = make_agent(shape, UpdateKernels::kFused);
  ASSERT_TRUE(torch::equal(fused.state().actor, reference.state().actor));
  const UpdateStats reference_stats = reference.update(batch);
  const UpdateStats fused_stats = fused.update(batch);
  const DeterministicAgentState r = reference.state(), f = fused.state();

  const int critics = shape.learner == Learner::kMaddpg ? 1 : 2;
  const int critic_out = shape.view == CriticView::kJoint ? shape.heads : 1;
  std::vector<std::int64_t> critic_sizes;
  for (int c = 0; c < critics; ++c) {
    const auto sizes = mlp_parameter_sizes(kAgents * (kObs + 1), {16, 12}, critic_out);
    critic_sizes.insert(critic_sizes.end(), sizes.begin(), sizes.end());
  }
  std::vector<std::int64_t> actor_sizes;
  const int actor_in = kObs + (shape.shared_actor && shape.agent_index ? kAgents : 0);
  for (int n = 0; n < (shape.shared_actor ? 1 : kAgents); ++n) {
    const auto sizes = mlp_parameter_sizes(actor_in, {16, 12}, 1);
    actor_sizes.insert(actor_sizes.end(), sizes.begin(), sizes.end());
  }
  expect_tensors_match(critic_only.state().critic_gradient, reference_critic_gradient(shape, batch),
                       critic_sizes, kTolerance, "critic gradient");
  // The fused update's critic gradient is its critic loss's alone, whether the actor steps.
  EXPECT_TRUE(torch::equal(f.critic_gradient, critic_only.state().critic_gradient));
  // The actor's loss is taken through the critic after its step: both critics moved by Adam
  // from gradients equal to rounding, so the actor gradients agree to rounding too.
  expect_tensors_match(f.actor_gradient, r.actor_gradient, actor_sizes, kTolerance,
                       "actor gradient");
  for (const auto& [name, value] : reference_stats) {
    ASSERT_EQ(fused_stats.count(name), 1u) << name;
    EXPECT_NEAR(fused_stats.at(name), value, 1e-4 * (1.0 + std::abs(value))) << name;
  }
  EXPECT_EQ(fused_stats.size(), reference_stats.size());
}

TEST_P(FusedDeterministicTest, ParametersFollowTheLibTorchUpdateOverSteps) {
  const Shape& shape = GetParam();
  const ReplayBuffer replay = filled_replay(shape.heads);
  // MATD3 with TD3's delay: the actor and the targets move every second update.
  const int delay = shape.learner == Learner::kMatd3 ? 2 : 1;
  Agent reference = make_agent(shape, UpdateKernels::kLibTorch, 1, delay);
  Agent fused = make_agent(shape, UpdateKernels::kFused, 1, delay);
  Rng rng_reference(9), rng_fused(9);
  for (int step = 0; step < 6; ++step) {
    const UpdateStats a = reference.update(replay.sample(kBatch, rng_reference));
    const UpdateStats b = fused.update(replay.sample(kBatch, rng_fused));
    EXPECT_EQ(a.count("actor_loss"), b.count("actor_loss")) << step;
  }
  const DeterministicAgentState r = reference.state(), f = fused.state();
  const DeterministicAgentState start = make_agent(shape, UpdateKernels::kLibTorch).state();
  EXPECT_LT(relative_error(f.actor - start.actor, r.actor - start.actor), 1e-3);
  EXPECT_LT(relative_error(f.critics - start.critics, r.critics - start.critics), 1e-3);
  EXPECT_LT(
      relative_error(f.actor_target - start.actor_target, r.actor_target - start.actor_target),
      1e-3);
  EXPECT_LT(relative_error(f.critic_targets - start.critic_targets,
                           r.critic_targets - start.critic_targets),
            1e-3);
}

TEST_P(FusedDeterministicTest, SameSeedSameRunOnOneOrTwoThreads) {
  const Shape& shape = GetParam();
  const ReplayBuffer replay = filled_replay(shape.heads);
  Agent one = make_agent(shape, UpdateKernels::kFused, 1);
  Agent again = make_agent(shape, UpdateKernels::kFused, 1);
  Agent two = make_agent(shape, UpdateKernels::kFused, 2);
  Rng rng_one(4), rng_again(4), rng_two(4);
  for (int step = 0; step < 4; ++step) {
    one.update(replay.sample(kBatch, rng_one));
    again.update(replay.sample(kBatch, rng_again));
    two.update(replay.sample(kBatch, rng_two));
  }
  const DeterministicAgentState a = one.state(), b = again.state(), c = two.state();
  for (const auto* other : {&b, &c}) {
    EXPECT_TRUE(torch::equal(a.actor, other->actor));
    EXPECT_TRUE(torch::equal(a.critics, other->critics));
    EXPECT_TRUE(torch::equal(a.actor_target, other->actor_target));
    EXPECT_TRUE(torch::equal(a.critic_targets, other->critic_targets));
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor observations = torch::randn({6, kAgents, kObs});
  EXPECT_TRUE(torch::equal(one.act(observations), two.act(observations)));
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, FusedDeterministicTest,
    ::testing::Values(Shape{"maddpg_centred_per_agent_heads", Learner::kMaddpg, true, false,
                            CriticView::kAgentCentred, kAgents},
                      Shape{"maddpg_centred_team_head", Learner::kMaddpg, true, false,
                            CriticView::kAgentCentred, 1},
                      Shape{"maddpg_indexed_joint_team_head", Learner::kMaddpg, true, true,
                            CriticView::kJoint, 1},
                      Shape{"maddpg_per_agent_actors_joint_per_agent_heads", Learner::kMaddpg,
                            false, false, CriticView::kJoint, kAgents},
                      Shape{"matd3_centred_per_agent_heads", Learner::kMatd3, true, false,
                            CriticView::kAgentCentred, kAgents},
                      Shape{"matd3_centred_team_head", Learner::kMatd3, true, false,
                            CriticView::kAgentCentred, 1},
                      Shape{"matd3_indexed_joint_per_agent_heads", Learner::kMatd3, true, true,
                            CriticView::kJoint, kAgents},
                      Shape{"matd3_per_agent_actors_joint_team_head", Learner::kMatd3, false, false,
                            CriticView::kJoint, 1},
                      Shape{"matd3_per_agent_actors_centred", Learner::kMatd3, false, false,
                            CriticView::kAgentCentred, kAgents}),
    [](const ::testing::TestParamInfo<Shape>& info) { return info.param.name; });

TEST(FusedDeterministicTest, BatchesOfOtherSizesMatchAutogradToo) {
  const Shape shape{"matd3", Learner::kMatd3, true, false, CriticView::kAgentCentred, kAgents};
  const ReplayBuffer replay = filled_replay(kAgents);
  for (const int size : {1, 7, kBatch + 9}) {
    SCOPED_TRACE(size);
    Agent reference = make_agent(shape, UpdateKernels::kLibTorch);
    Agent fused = make_agent(shape, UpdateKernels::kFused);
    Rng rng_reference(2), rng_fused(2);
    reference.update(replay.sample(size, rng_reference));
    fused.update(replay.sample(size, rng_fused));
    const DeterministicAgentState r = reference.state(), f = fused.state();
    EXPECT_LT(relative_error(f.actor_gradient, r.actor_gradient), kTolerance);
    Agent critic_only = make_agent(shape, UpdateKernels::kFused, 1, 2);
    Rng rng_critic(2);
    const ReplayBatch batch = replay.sample(size, rng_critic);
    critic_only.update(batch);
    EXPECT_LT(relative_error(critic_only.state().critic_gradient,
                             reference_critic_gradient(shape, batch)),
              kTolerance);
  }
}

TEST(FusedDeterministicTest, RefusesWhatItCannotCompute) {
  torch::manual_seed(1);
  TrainConfig config;
  config.hidden_sizes = {8};
  const MultiAgentActor stochastic =
      make_actor(config, kAgents, kObs, ActorHead::kSquashedGaussian);
  const MultiAgentActor deterministic =
      make_actor(config, kAgents, kObs, ActorHead::kDeterministic);
  CentralCritic critic = make_critic(config, kAgents, kObs, 1);
  using Modules = std::vector<torch::nn::Module*>;
  using enum PackedParameters::Gradients;
  const PackedParameters stochastic_params(Modules{stochastic.ptr().get()}, kTrainable);
  const PackedParameters actor_params(Modules{deterministic.ptr().get()}, kTrainable);
  const PackedParameters critic_params(Modules{critic.ptr().get()}, kTrainable);
  EXPECT_THROW(FusedDeterministicGradients(config, kAgents, kObs, 1,
                                           {*stochastic,
                                            *stochastic,
                                            {critic.get()},
                                            {critic.get()},
                                            stochastic_params,
                                            stochastic_params,
                                            critic_params,
                                            critic_params},
                                           {}),
               std::invalid_argument);
  EXPECT_THROW(FusedDeterministicGradients(config, kAgents, kObs, 1,
                                           {*deterministic,
                                            *deterministic,
                                            {},
                                            {},
                                            actor_params,
                                            actor_params,
                                            critic_params,
                                            critic_params},
                                           {}),
               std::invalid_argument);
  EXPECT_THROW(FusedDeterministicGradients(config, kAgents, kObs, 2,
                                           {*deterministic,
                                            *deterministic,
                                            {critic.get()},
                                            {critic.get()},
                                            actor_params,
                                            actor_params,
                                            critic_params,
                                            critic_params},
                                           {}),
               std::invalid_argument);
  // Smoothing noise must come exactly when smoothing is on.
  FusedDeterministicGradients unsmoothed(config, kAgents, kObs, 1,
                                         {*deterministic,
                                          *deterministic,
                                          {critic.get()},
                                          {critic.get()},
                                          actor_params,
                                          actor_params,
                                          critic_params,
                                          critic_params},
                                         {});
  const ReplayBuffer replay = filled_replay(1);
  Rng rng(1);
  const ReplayBatch batch = replay.sample(4, rng);
  std::vector<float> noise(4 * kAgents, 0.0F);
  EXPECT_THROW(unsmoothed.critic_gradient(batch, noise.data(), nullptr), std::invalid_argument);
  EXPECT_NO_THROW(unsmoothed.critic_gradient(batch, nullptr, nullptr));
}

}  // namespace
}  // namespace auvtrack::rl
