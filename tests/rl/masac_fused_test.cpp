// The hand-written passes (rl/dense_mlp.h) and the fused MASAC update (rl/masac_fused.h)
// against LibTorch autograd: gradients of every layer and of whole updates for every network
// shape, parameters after several steps, determinism, one and two threads.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rng.h"
#include "fused_test_support.h"
#include "rl/dense_mlp.h"
#include "rl/masac.h"
#include "rl/networks.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl {
namespace {

using fused_test::mlp_parameter_sizes;
using fused_test::relative_error;

constexpr double kTolerance = 1e-4;

TEST(DenseMlpTest, ForwardAndEveryLayersGradientsMatchAutograd) {
  torch::manual_seed(4);
  Mlp mlp(7, std::vector<int>{9, 5}, 3);
  const PackedParameters packed({mlp.get()}, PackedParameters::Gradients::kTrainable);
  const DenseMlp dense = DenseMlp::of(*mlp, packed);
  ASSERT_EQ(dense.layers().size(), 3u);
  const int rows = 11;
  const torch::Tensor x = torch::randn({rows, 7}).requires_grad_(true);
  const torch::Tensor d_out = torch::randn({rows, 3});

  const torch::Tensor out = mlp->forward(x);
  packed.values().mutable_grad().zero_();
  (out * d_out).sum().backward();

  DenseMlpPass pass;
  dense.reserve(pass, rows);
  const torch::Tensor input = x.detach().contiguous();
  const float* params = packed.values().data_ptr<float>();
  dense.forward(params, input.data_ptr<float>(), rows, pass);
  const torch::Tensor dense_out = torch::from_blob(pass.output.data(), {rows, 3}).clone();
  EXPECT_LT(relative_error(dense_out, out.detach()), 1e-6);
  // Some hidden units are off for some rows, so the ReLU masks are exercised.
  EXPECT_GT((torch::from_blob(pass.hidden[0].data(), {rows, 9}) == 0).sum().item<int>(), 0);

  std::vector<float> grads(static_cast<std::size_t>(packed.size()), 0.0F);
  std::vector<float> d_input(static_cast<std::size_t>(rows) * 3, 0.0F);
  const torch::Tensor d_out_contiguous = d_out.contiguous();
  dense.backward(params, d_out_contiguous.data_ptr<float>(), pass, grads.data(), d_input.data(), 2,
                 3);
  const torch::Tensor dense_grads = torch::from_blob(grads.data(), {packed.size()}).clone();
  const torch::Tensor& autograd = packed.values().grad();
  for (const DenseLayer& layer : dense.layers()) {
    const auto w = layer.in * layer.out;
    EXPECT_LT(relative_error(dense_grads.narrow(0, layer.weight_offset, w),
                             autograd.narrow(0, layer.weight_offset, w)),
              kTolerance);
    EXPECT_LT(relative_error(dense_grads.narrow(0, layer.bias_offset, layer.out),
                             autograd.narrow(0, layer.bias_offset, layer.out)),
              kTolerance);
  }
  EXPECT_LT(relative_error(torch::from_blob(d_input.data(), {rows, 3}), x.grad().narrow(1, 2, 3)),
            kTolerance);
}

TEST(DenseMlpTest, RefusesLayersThatDoNotChainTooManyRowsAndBadColumns) {
  EXPECT_THROW(DenseMlp(std::vector<DenseLayer>{}), std::invalid_argument);
  EXPECT_THROW(DenseMlp(std::vector<DenseLayer>{{0, 12, 3, 4}, {16, 36, 5, 1}}),
               std::invalid_argument);
  const DenseMlp dense(std::vector<DenseLayer>{{0, 6, 3, 2}});
  DenseMlpPass pass;
  dense.reserve(pass, 2);
  std::vector<float> params(8, 0.1F), input(9, 1.0F), d_out(6, 1.0F), d_in(6);
  EXPECT_THROW(dense.forward(params.data(), input.data(), 3, pass), std::invalid_argument);
  dense.forward(params.data(), input.data(), 2, pass);
  EXPECT_THROW(dense.backward(params.data(), d_out.data(), pass, nullptr, d_in.data(), 2, 2),
               std::invalid_argument);
  EXPECT_THROW(dense.backward(params.data(), d_out.data(), pass, nullptr, d_in.data(), 0, 0),
               std::invalid_argument);
  // A layer whose parameters are not in the packed buffer.
  torch::manual_seed(1);
  Mlp mlp(3, std::vector<int>{4}, 2), other(3, std::vector<int>{4}, 2);
  const PackedParameters packed({mlp.get()}, PackedParameters::Gradients::kTrainable);
  EXPECT_THROW(DenseMlp::of(*other, packed), std::invalid_argument);
}

constexpr int kAgents = 3, kObs = 5, kBatch = 24;

ReplayBuffer filled_replay(int heads) { return fused_test::filled_replay(kAgents, kObs, heads); }

struct Shape {
  std::string name;
  bool shared_actor;
  bool agent_index;
  CriticView view;
  int heads;
  bool clamped_log_std = false;  // push every raw log-std above kLogStdMax
};

void PrintTo(const Shape& shape, std::ostream* os) { *os << shape.name; }

TrainConfig config_of(const Shape& shape, UpdateKernels kernels, int threads) {
  TrainConfig config;
  config.hidden_sizes = {16, 12};
  config.shared_actor = shape.shared_actor;
  config.actor_agent_index = shape.agent_index;
  config.critic_view = shape.view;
  config.batch_size = kBatch;
  config.threads = threads;
  config.update_kernels = kernels;
  return config;
}

// A MASAC agent of `shape` whose networks start from torch seed 11 (the same for every
// kernel choice and thread count).
std::unique_ptr<Masac> make_agent(const Shape& shape, UpdateKernels kernels, int threads = 1) {
  torch::manual_seed(11);
  auto agent =
      std::make_unique<Masac>(config_of(shape, kernels, threads), kAgents, kObs, shape.heads, 21);
  if (shape.clamped_log_std) {
    torch::NoGradGuard no_grad;
    for (const Mlp& network : agent->actor()->networks()) {
      network->layers().back()->bias[1].fill_(5.0);  // the log-std head
    }
    // A checkpoint round trip refreshes the LibTorch update's read-only copies of the actor.
    std::stringstream buffer;
    torch::serialize::OutputArchive out;
    agent->save(out);
    out.save_to(buffer);
    torch::serialize::InputArchive in;
    in.load_from(buffer);
    agent->load(in);
  }
  return agent;
}

class FusedMasacTest : public ::testing::TestWithParam<Shape> {};

TEST_P(FusedMasacTest, GradientsOfAnUpdateMatchAutograd) {
  const Shape& shape = GetParam();
  const ReplayBuffer replay = filled_replay(shape.heads);
  Rng rng(8);
  const ReplayBatch batch = replay.sample(kBatch, rng);
  auto reference = make_agent(shape, UpdateKernels::kLibTorch);
  auto fused = make_agent(shape, UpdateKernels::kFused);
  const Masac::State before = fused->state();
  ASSERT_TRUE(torch::equal(before.actor, reference->state().actor));
  const UpdateStats reference_stats = reference->update(batch);
  const UpdateStats fused_stats = fused->update(batch);
  const Masac::State r = reference->state(), f = fused->state();

  const int hidden_out = shape.view == CriticView::kJoint ? shape.heads : 1;
  std::vector<std::int64_t> critic_sizes =
      mlp_parameter_sizes(kAgents * (kObs + 1), {16, 12}, hidden_out);
  const std::vector<std::int64_t> one_critic = critic_sizes;
  critic_sizes.insert(critic_sizes.end(), one_critic.begin(), one_critic.end());
  std::vector<std::int64_t> actor_sizes;
  const int actor_in = kObs + (shape.shared_actor && shape.agent_index ? kAgents : 0);
  for (int n = 0; n < (shape.shared_actor ? 1 : kAgents); ++n) {
    const auto sizes = mlp_parameter_sizes(actor_in, {16, 12}, 2);
    actor_sizes.insert(actor_sizes.end(), sizes.begin(), sizes.end());
  }
  fused_test::expect_tensors_match(f.critic_gradient, r.critic_gradient, critic_sizes, kTolerance,
                                   "critic gradient");
  fused_test::expect_tensors_match(f.actor_gradient, r.actor_gradient, actor_sizes, kTolerance,
                                   "actor gradient");
  EXPECT_LT(relative_error(f.log_alpha_gradient, r.log_alpha_gradient), kTolerance);
  for (const auto& [name, value] : reference_stats) {
    ASSERT_EQ(fused_stats.count(name), 1u) << name;
    EXPECT_NEAR(fused_stats.at(name), value, 1e-4 * (1.0 + std::abs(value))) << name;
  }
  if (shape.clamped_log_std) {
    // Every log-std is clamped: its head's weights get no gradient at all.
    EXPECT_TRUE(
        torch::all(
            f.actor_gradient.narrow(
                0, actor_sizes[0] + actor_sizes[1] + actor_sizes[2] + actor_sizes[3] + 12, 12) == 0)
            .item<bool>());
  }
}

TEST_P(FusedMasacTest, ParametersFollowTheLibTorchUpdateOverSteps) {
  const Shape& shape = GetParam();
  const ReplayBuffer replay = filled_replay(shape.heads);
  auto reference = make_agent(shape, UpdateKernels::kLibTorch);
  auto fused = make_agent(shape, UpdateKernels::kFused);
  Rng rng_reference(9), rng_fused(9);
  for (int step = 0; step < 5; ++step) {
    reference->update(replay.sample(kBatch, rng_reference));
    fused->update(replay.sample(kBatch, rng_fused));
  }
  const Masac::State r = reference->state(), f = fused->state();
  // Adam's first steps move every parameter by about the learning rate whatever the gradient's
  // size, so compare the displacement from the start, not the parameters alone.
  const Masac::State start = make_agent(shape, UpdateKernels::kLibTorch)->state();
  EXPECT_LT(relative_error(f.actor - start.actor, r.actor - start.actor), 1e-3);
  EXPECT_LT(relative_error(f.critics - start.critics, r.critics - start.critics), 1e-3);
  EXPECT_LT(relative_error(f.critic_targets - start.critic_targets,
                           r.critic_targets - start.critic_targets),
            1e-3);
  EXPECT_LT(relative_error(f.log_alpha - start.log_alpha, r.log_alpha - start.log_alpha), 1e-3);
  EXPECT_TRUE(torch::allclose(f.actor, r.actor, 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(f.critics, r.critics, 1e-4, 1e-5));
}

TEST_P(FusedMasacTest, SameSeedSameRunOnOneOrTwoThreads) {
  const Shape& shape = GetParam();
  const ReplayBuffer replay = filled_replay(shape.heads);
  auto one = make_agent(shape, UpdateKernels::kFused, 1);
  auto again = make_agent(shape, UpdateKernels::kFused, 1);
  auto two = make_agent(shape, UpdateKernels::kFused, 2);
  Rng rng_one(4), rng_again(4), rng_two(4);
  for (int step = 0; step < 4; ++step) {
    one->update(replay.sample(kBatch, rng_one));
    again->update(replay.sample(kBatch, rng_again));
    two->update(replay.sample(kBatch, rng_two));
  }
  const Masac::State a = one->state(), b = again->state(), c = two->state();
  for (const auto* other : {&b, &c}) {
    EXPECT_TRUE(torch::equal(a.actor, other->actor));
    EXPECT_TRUE(torch::equal(a.critics, other->critics));
    EXPECT_TRUE(torch::equal(a.critic_targets, other->critic_targets));
    EXPECT_TRUE(torch::equal(a.log_alpha, other->log_alpha));
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor observations = torch::randn({6, kAgents, kObs});
  EXPECT_TRUE(torch::equal(one->act(observations, Acting::kDeterministic),
                           two->act(observations, Acting::kDeterministic)));
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, FusedMasacTest,
    ::testing::Values(
        Shape{"tuned_centred_per_agent_heads", true, false, CriticView::kAgentCentred, kAgents},
        Shape{"centred_team_head", true, false, CriticView::kAgentCentred, 1},
        Shape{"indexed_joint_team_head", true, true, CriticView::kJoint, 1},
        Shape{"indexed_joint_per_agent_heads", true, true, CriticView::kJoint, kAgents},
        Shape{"per_agent_actors_joint", false, false, CriticView::kJoint, 1},
        Shape{"per_agent_actors_centred", false, false, CriticView::kAgentCentred, kAgents},
        Shape{"clamped_log_std", true, false, CriticView::kAgentCentred, kAgents, true}),
    [](const ::testing::TestParamInfo<Shape>& info) { return info.param.name; });

TEST(FusedMasacTest, BatchesOfOtherSizesMatchAutogradToo) {
  // The config's batch size is the usual one; a smaller or larger batch (or one row, which
  // leaves a shard empty) re-cuts the shards.
  const Shape shape{"tuned", true, false, CriticView::kAgentCentred, kAgents};
  const ReplayBuffer replay = filled_replay(kAgents);
  for (const int size : {1, 7, kBatch + 9}) {
    SCOPED_TRACE(size);
    auto reference = make_agent(shape, UpdateKernels::kLibTorch);
    auto fused = make_agent(shape, UpdateKernels::kFused);
    Rng rng_reference(2), rng_fused(2);
    reference->update(replay.sample(size, rng_reference));
    fused->update(replay.sample(size, rng_fused));
    const Masac::State r = reference->state(), f = fused->state();
    EXPECT_LT(relative_error(f.critic_gradient, r.critic_gradient), kTolerance);
    EXPECT_LT(relative_error(f.actor_gradient, r.actor_gradient), kTolerance);
    EXPECT_LT(relative_error(f.log_alpha_gradient, r.log_alpha_gradient), kTolerance);
  }
}

}  // namespace
}  // namespace auvtrack::rl
