#include "rl/mappo.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/scenario_loader.h"
#include "eval/evaluate.h"
#include "rl/learned_policy.h"
#include "rl/rollout_buffer.h"
#include "rl/run_files.h"
#include "rl/trainer.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace auvtrack::rl::test;

torch::Tensor tensor3(const std::vector<float>& v, std::int64_t t, std::int64_t n, std::int64_t h) {
  return torch::tensor(v).reshape({t, n, h});
}

TEST(MappoTest, GaeMatchesAHandComputedExample) {
  // T = 4 decisions of N = 2 copies, one head, γ = 0.9, λ = 0.5 (γλ = 0.45).
  // Copy 0 is truncated after decision 1 and bootstrapped with V(final state) = 10;
  // copy 1 terminates after decision 2 (no bootstrap; the 99 at t = 0 is not an end: ignored).
  // Rows are [t][copy].
  const torch::Tensor rewards = tensor3({1, 1, 2, 1, 3, 1, 4, 1}, 4, 2, 1);
  const torch::Tensor values = tensor3({0.5, 1, 1, 2, 1.5, 3, 2, 4}, 4, 2, 1);
  const torch::Tensor dones =
      torch::tensor(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0}).reshape({4, 2});
  const torch::Tensor bootstrap = tensor3({0, 99, 10, 0, 0, 0, 0, 0}, 4, 2, 1);
  const torch::Tensor last = torch::tensor(std::vector<float>{3, 5}).reshape({2, 1});
  const GaeResult g = compute_gae(rewards, values, dones, bootstrap, last, 0.9, 0.5);
  // Copy 0: δ3 = 4 + 0.9·3 − 2 = 4.7; δ2 = 3 + 0.9·2 − 1.5 = 3.3, A2 = 3.3 + 0.45·4.7 = 5.415;
  // δ1 = 2 + 0.9·10 − 1 = 10 = A1 (episode end); δ0 = 1 + 0.9·1 − 0.5 = 1.4, A0 = 1.4 + 4.5.
  // Copy 1: δ3 = 1 + 0.9·5 − 4 = 1.5; A2 = δ2 = 1 + 0 − 3 = −2 (termination);
  // δ1 = 1 + 0.9·3 − 2 = 1.7, A1 = 1.7 − 0.9 = 0.8; δ0 = 1 + 0.9·2 − 1 = 1.8, A0 = 1.8 + 0.36.
  const std::vector<double> expected = {5.9, 2.16, 10.0, 0.8, 5.415, -2.0, 4.7, 1.5};
  const torch::Tensor a = g.advantages.reshape({-1});
  const torch::Tensor r = g.returns.reshape({-1});
  const torch::Tensor v = values.reshape({-1});
  ASSERT_EQ(a.numel(), 8);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(a[k].item<double>(), expected[k], 1e-5) << k;
    EXPECT_NEAR(r[k].item<double>(), expected[k] + v[k].item<double>(), 1e-5) << k;
  }
  // λ = 1, γ = 1 without ends: the return is the sum of the remaining rewards plus the last V.
  const GaeResult mc =
      compute_gae(rewards, values, torch::zeros({4, 2}), bootstrap, last, 1.0, 1.0);
  EXPECT_NEAR(mc.returns[0][0][0].item<double>(), 1 + 2 + 3 + 4 + 3, 1e-5);
  EXPECT_NEAR(mc.returns[1][1][0].item<double>(), 1 + 1 + 1 + 5, 1e-5);
}

TEST(MappoTest, ValueNormalizerTracksTheMomentsOfAllTargets) {
  ValueNormalizer norm(2);
  const torch::Tensor x = torch::tensor(std::vector<float>{1, 10, 3, 30}).reshape({2, 2});
  EXPECT_TRUE(torch::allclose(norm.normalize(x), x));  // identity before any update
  norm.update(x);
  norm.update(torch::tensor(std::vector<float>{5, 50}).reshape({1, 2}));
  // Head 0 saw 1, 3, 5 (mean 3, variance 8/3); head 1 saw 10, 30, 50 (mean 30, variance 800/3).
  const torch::Tensor n = norm.normalize(torch::tensor(std::vector<float>{5, 10}).reshape({1, 2}));
  EXPECT_NEAR(n[0][0].item<double>(), 2.0 / std::sqrt(8.0 / 3.0), 1e-5);
  EXPECT_NEAR(n[0][1].item<double>(), -20.0 / std::sqrt(800.0 / 3.0), 1e-5);
  EXPECT_TRUE(torch::allclose(norm.denormalize(norm.normalize(x)), x, 1e-5, 1e-5));
}

TEST(MappoTest, RatioIsOneOnTheFirstMinibatchAndTheUpdateMovesThePolicy) {
  for (int heads : {1, 2}) {
    TrainConfig config = tiny_run(Algorithm::kMappo).train;
    config.shared_actor = heads == 1;  // both actor layouts
    config.ppo_epochs = 3;
    config.minibatches = 4;
    config.ppo_lr = 1e-2;
    torch::manual_seed(1);
    Mappo agent(config, 2, 5, 7, heads, 3);
    const torch::Tensor obs = torch::randn({64, 2, 5});
    const torch::Tensor states = torch::randn({64, 7});
    const Mappo::Decision d = agent.act(obs, states);
    EXPECT_EQ(d.pre_squash.sizes().vec(), (std::vector<std::int64_t>{64, 2, 1}));
    EXPECT_EQ(d.raw_value.sizes().vec(), (std::vector<std::int64_t>{64, heads}));
    EXPECT_TRUE(torch::allclose(d.action, torch::tanh(d.pre_squash)));
    {
      torch::NoGradGuard no_grad;
      EXPECT_TRUE(torch::allclose(agent.log_prob(obs, d.pre_squash), d.log_prob, 0.0, 1e-5));
    }
    PpoBatch batch{obs,
                   states,
                   d.pre_squash,
                   d.log_prob,
                   d.raw_value,
                   torch::randn({64, heads}),
                   torch::randn({64, heads})};
    int steps = 0;
    const UpdateStats stats = agent.update(batch, [&](const UpdateStats&) { ++steps; });
    EXPECT_EQ(steps, 3 * 4);
    EXPECT_LT(stats.at("ratio_error_first"), 1e-5) << heads;
    EXPECT_GT(stats.at("approx_kl"), 0.0);
    EXPECT_GT(stats.at("critic_loss"), 0.0);
    torch::NoGradGuard no_grad;
    EXPECT_FALSE(torch::allclose(agent.log_prob(obs, d.pre_squash), d.log_prob, 0.0, 1e-3));
  }
}

TEST(MappoTest, WritesTheRunFilesAndEvalLoadsThePolicy) {
  const fs::path dir = fresh_dir("files");
  const TrainSummary s = train_new_run(tiny_run(Algorithm::kMappo), dir, quiet());
  EXPECT_EQ(s.episodes, 4);
  EXPECT_EQ(s.env_steps, 4 * 25);
  EXPECT_EQ(s.updates, (100 / 16) * 2 * 4);  // 6 full rollouts × epochs × minibatches
  for (const char* f : {kConfigFile, kMetricsFile, kCheckpointFile, kPolicyFile}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const auto rows = csv_rows(dir / kMetricsFile);
  ASSERT_EQ(rows.size(), 5u);
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < rows[0].size(); ++c) column[rows[0][c]] = c;
  std::ostringstream header;
  for (const auto& h : rows[0]) header << h << ",";
  EXPECT_THAT(header.str(), HasSubstr("episode,env_steps,updates,return,r_approach"));
  EXPECT_THAT(header.str(), HasSubstr("alpha,critic_loss,actor_loss,q_mean,entropy,steps_per_s"));
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), rows[0].size()) << r;
    EXPECT_EQ(rows[r][column["alpha"]], "");
    EXPECT_EQ(rows[r][column["q_mean"]], "");
    // Every episode ends after at least one update (the first at decision 16).
    EXPECT_NE(rows[r][column["critic_loss"]], "") << r;
    EXPECT_NE(rows[r][column["actor_loss"]], "") << r;
    EXPECT_NE(rows[r][column["entropy"]], "") << r;
  }
  EXPECT_EQ(rows[4][column["env_steps"]], "100");
  EXPECT_EQ(rows[4][column["updates"]], std::to_string(s.updates));
  const RunConfig back = read_run_config(dir);
  EXPECT_EQ(back.train.algorithm, Algorithm::kMappo);
  EXPECT_EQ(back.train.rollout_steps, 16);
  EXPECT_THROW(train_new_run(tiny_run(Algorithm::kMappo), dir, quiet()),
               std::runtime_error);  // occupied

  // eval: the deterministic mean action of the saved actor.
  expect_reproducible_policy(dir);
}

TEST(MappoTest, SameSeedSameMetrics) {
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b"), c = fresh_dir("det_c");
  train_new_run(tiny_run(Algorithm::kMappo), a, quiet());
  train_new_run(tiny_run(Algorithm::kMappo), b, quiet());
  EXPECT_EQ(metrics_without_timing(a), metrics_without_timing(b));
  RunConfig other = tiny_run(Algorithm::kMappo);
  other.seed = 6;
  train_new_run(other, c, quiet());
  EXPECT_NE(metrics_without_timing(a), metrics_without_timing(c));
}

TEST(MappoTest, ResumeContinuesExactly) {
  // Team reward and per-agent heads, value clipping on and off.
  for (int variant = 0; variant < 2; ++variant) {
    RunConfig run = tiny_run(Algorithm::kMappo);
    if (variant == 1) {
      run.train.reward_decomposition = RewardDecomposition::kPerAgent;
      run.train.value_clip = 0.0;
      run.train.shared_actor = false;
    }
    const fs::path straight = fresh_dir("straight"), split = fresh_dir("split");
    train_new_run(run, straight, quiet());
    train_new_run(run, split, TrainOptions{std::nullopt, 2, true});
    const TrainSummary s = resume_run(split, TrainOptions{std::nullopt, 4, true});
    EXPECT_EQ(s.episodes, 4);
    EXPECT_EQ(metrics_without_timing(straight), metrics_without_timing(split)) << variant;
    // The policies are identical too.
    auto p = LearnedPolicy::load(straight), q = LearnedPolicy::load(split);
    EXPECT_EQ(evaluate_policy(p->run().scenario, *p, 1, 4).returns,
              evaluate_policy(q->run().scenario, *q, 1, 4).returns);
  }
}

TEST(MappoTest, ResumeMidEpisodeRestartsTheEpisode) {
  // Stopped at decision 30, 5 decisions into episode 2, with 14 decisions in the rollout:
  // resume cuts them there and restarts episode 2 from its seed. Two copies as well.
  for (int envs : {1, 2}) {
    RunConfig run = tiny_run(Algorithm::kMappo);
    run.train.num_envs = envs;
    run.train.episodes = 100;
    const fs::path dir = fresh_dir("mid");
    train_new_run(run, dir, TrainOptions{30 * envs, std::nullopt, true});
    const TrainSummary s = resume_run(dir, TrainOptions{100 * envs, std::nullopt, true});
    EXPECT_EQ(s.env_steps, 100 * envs);
    // Episode 1 ends at 25; episode 2 restarts at 30 and ends at 55, episode 3 at 80.
    EXPECT_EQ(s.episodes, 3 * envs);
    EXPECT_EQ(csv_rows(dir / kMetricsFile).size(), 1u + 3 * envs);
  }
}

TEST(MappoTest, RefusesACheckpointOfAnotherAlgorithm) {
  const fs::path dir = fresh_dir("other_algo");
  train_new_run(tiny_run(Algorithm::kMappo), dir, quiet());
  RunConfig changed = read_run_config(dir);
  changed.train.algorithm = Algorithm::kMasac;
  { std::ofstream(dir / kConfigFile) << run_config_to_toml(changed); }
  try {
    resume_run(dir, TrainOptions{std::nullopt, 6, true});
    ADD_FAILURE() << "resumed a mappo checkpoint as masac";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("trained with mappo"));
  }
}

}  // namespace
}  // namespace auvtrack::rl
