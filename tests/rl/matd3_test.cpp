// MATD3: target-policy smoothing, delayed actor and target updates, the twin critics' min,
// checkpoints, and a tiny training run that resumes exactly.
#include "rl/matd3.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/rng.h"
#include "rl/replay_buffer.h"
#include "rl/trainer.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

namespace fs = std::filesystem;
using namespace auvtrack::rl::test;

constexpr int kAgents = 2;
constexpr int kObs = 17;

// 20 transitions with varied observations, actions and rewards.
ReplayBuffer filled_replay() {
  ReplayBuffer replay(100, kAgents, kObs, 1, 1);
  Rng rng(3);
  for (int k = 0; k < 20; ++k) {
    std::vector<float> obs(kAgents * kObs), next(kAgents * kObs), act(kAgents), rew(1), term(1);
    for (float& x : obs) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& x : next) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& x : act) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    rew[0] = static_cast<float>(rng.uniform(-1.0, 0.0));
    term[0] = k % 7 == 0 ? 1.0f : 0.0f;
    replay.add(1, obs.data(), act.data(), rew.data(), next.data(), term.data());
  }
  return replay;
}

std::vector<torch::Tensor> snapshot(const torch::nn::Module& module) {
  std::vector<torch::Tensor> out;
  for (const auto& p : module.parameters()) out.push_back(p.detach().clone());
  return out;
}

bool same(const std::vector<torch::Tensor>& a, const torch::nn::Module& module) {
  const auto b = module.parameters();
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!torch::equal(a[k], b[k])) return false;
  }
  return true;
}

TEST(Matd3Test, SmoothingNoiseIsClippedThenTheActionToItsRange) {
  const torch::Tensor action = torch::tensor({0.0f, 0.5f, 0.9f, -0.9f, 0.0f, 0.3f});
  const torch::Tensor noise = torch::tensor({1e6f, -1e6f, 1e6f, -1e6f, 1.0f, -1.0f});
  const torch::Tensor smoothed = smoothed_target_action(action, noise, 0.2, 0.5);
  // ±1e6 σ is clipped to ±noise_clip; the sum to [−1, 1]; small noise passes as σ·ε.
  const std::vector<float> expected = {0.5f, 0.0f, 1.0f, -1.0f, 0.2f, 0.3f - 0.2f};
  for (int k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(smoothed[k].item<float>(), expected[k]) << k;
  // No noise at all with policy_noise 0, whatever ε is.
  EXPECT_TRUE(torch::equal(smoothed_target_action(action, noise, 0.0, 0.5), action));
}

TEST(Matd3Test, ActorAndTargetsMoveEveryPolicyDelayCriticUpdates) {
  TrainConfig config = tiny_run(Algorithm::kMatd3).train;
  config.policy_delay = 3;
  torch::manual_seed(1);
  Matd3 agent(config, kAgents, kObs, 1, 7);
  ReplayBuffer replay = filled_replay();
  Rng rng(2);
  for (int step = 1; step <= 9; ++step) {
    SCOPED_TRACE(step);
    const auto actor = snapshot(*agent.actor()), actor_target = snapshot(*agent.actor_target());
    const auto q1 = snapshot(*agent.q1()), q2 = snapshot(*agent.q2());
    const auto q1_target = snapshot(*agent.q1_target()), q2_target = snapshot(*agent.q2_target());
    const UpdateStats stats = agent.update(replay.sample(8, rng));
    const bool delayed_step = step % 3 == 0;
    EXPECT_EQ(agent.critic_updates(), step);
    EXPECT_FALSE(same(q1, *agent.q1()));
    EXPECT_FALSE(same(q2, *agent.q2()));
    EXPECT_EQ(same(actor, *agent.actor()), !delayed_step);
    EXPECT_EQ(same(actor_target, *agent.actor_target()), !delayed_step);
    EXPECT_EQ(same(q1_target, *agent.q1_target()), !delayed_step);
    EXPECT_EQ(same(q2_target, *agent.q2_target()), !delayed_step);
    EXPECT_EQ(stats.count("actor_loss"), delayed_step ? 1u : 0u);
    EXPECT_EQ(stats.count("critic_loss"), 1u);
  }
}

TEST(Matd3Test, TwinCriticsDifferAndTheTargetTakesTheirMin) {
  const TrainConfig config = tiny_run(Algorithm::kMatd3).train;
  torch::manual_seed(2);
  Matd3 agent(config, kAgents, kObs, 1, 7);
  EXPECT_FALSE(same(snapshot(*agent.q1()), *agent.q2()));
  ReplayBuffer replay = filled_replay();
  Rng rng(5);
  const ReplayBatch batch = replay.sample(16, rng);
  const torch::Tensor noise = torch::randn({16, kAgents, 1});
  const torch::Tensor y = agent.critic_target(batch, noise);

  torch::NoGradGuard no_grad;
  const torch::Tensor next_action =
      smoothed_target_action(agent.actor_target()->mean_action(batch.next_observations), noise,
                             config.policy_noise, config.noise_clip);
  const torch::Tensor t1 = agent.q1_target()->forward(batch.next_observations, next_action);
  const torch::Tensor t2 = agent.q2_target()->forward(batch.next_observations, next_action);
  const torch::Tensor bootstrap = config.gamma * (1.0 - batch.terminals);
  EXPECT_TRUE(torch::allclose(y, batch.rewards + bootstrap * torch::min(t1, t2)));
  // The critics differ on this batch, so the min is neither one alone everywhere.
  EXPECT_FALSE(torch::equal(t1, t2));
  EXPECT_FALSE(torch::allclose(y, batch.rewards + bootstrap * t1) &&
               torch::allclose(y, batch.rewards + bootstrap * t2));
  EXPECT_TRUE((y <= batch.rewards + bootstrap * torch::max(t1, t2) + 1e-6).all().item<bool>());
}

TEST(Matd3Test, CheckpointRoundTripContinuesIdentically) {
  TrainConfig config = tiny_run(Algorithm::kMatd3).train;
  config.policy_delay = 2;
  torch::manual_seed(3);
  Matd3 agent(config, kAgents, kObs, 1, 11);
  ReplayBuffer replay = filled_replay();
  Rng rng(1);
  for (int k = 0; k < 3; ++k) agent.update(replay.sample(8, rng));  // odd: mid-delay
  agent.on_env_steps(500);
  const fs::path file = fresh_dir("roundtrip.pt");
  {
    torch::serialize::OutputArchive archive;
    agent.save(archive);
    archive.save_to(file.string());
  }
  torch::manual_seed(99);
  Matd3 restored(config, kAgents, kObs, 1, 12);
  torch::serialize::InputArchive in;
  in.load_from(file.string());
  restored.load(in);
  EXPECT_EQ(restored.critic_updates(), 3);
  EXPECT_EQ(restored.noise_std(), agent.noise_std());
  const torch::Tensor o = torch::randn({5, kAgents, kObs});
  EXPECT_TRUE(
      torch::equal(agent.act(o, Acting::kDeterministic), restored.act(o, Acting::kDeterministic)));
  EXPECT_TRUE(torch::equal(agent.act(o, Acting::kExplore), restored.act(o, Acting::kExplore)));
  // The 4th update is a delayed one in both; it matches, actor included.
  Rng rng_a(4), rng_b(4);
  const auto u1 = agent.update(replay.sample(8, rng_a));
  const auto u2 = restored.update(replay.sample(8, rng_b));
  EXPECT_EQ(u1.at("critic_loss"), u2.at("critic_loss"));
  EXPECT_EQ(u1.at("actor_loss"), u2.at("actor_loss"));
  EXPECT_TRUE(
      torch::equal(agent.act(o, Acting::kDeterministic), restored.act(o, Acting::kDeterministic)));
}

TEST(Matd3Test, TinyRunTrainsAndResumesExactly) {
  const fs::path straight = fresh_dir("straight"), split = fresh_dir("split");
  const TrainSummary full = train_new_run(tiny_run(Algorithm::kMatd3), straight, quiet());
  EXPECT_EQ(full.episodes, 4);
  EXPECT_GT(full.updates, 0);
  train_new_run(tiny_run(Algorithm::kMatd3), split, TrainOptions{std::nullopt, 2, true});
  EXPECT_EQ(resume_run(split, TrainOptions{std::nullopt, 4, true}).episodes, 4);
  EXPECT_EQ(metrics_without_timing(straight), metrics_without_timing(split));
  EXPECT_EQ(read_checkpoint_header(straight / kPolicyFile).algorithm, "matd3");
  expect_reproducible_policy(straight);
  // The actor loss column is the mean over the delayed updates alone: never empty once the
  // actor has moved.
  const auto rows = csv_rows(straight / kMetricsFile);
  const auto& header = rows[0];
  const auto column =
      std::find(header.begin(), header.end(), std::string("actor_loss")) - header.begin();
  EXPECT_FALSE(rows.back()[column].empty());
}

}  // namespace
}  // namespace auvtrack::rl
