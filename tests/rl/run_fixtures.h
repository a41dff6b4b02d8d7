// Fixtures shared by the training tests: a tiny run of each learner, a fresh folder per test,
// and readers of metrics.csv.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/train_config_loader.h"
#include "eval/evaluate.h"
#include "rl/learned_policy.h"
#include "rl/run_files.h"
#include "rl/training_run.h"

namespace auvtrack::rl::test {

namespace fs = std::filesystem;

// Two AUVs, an obstacle and a vortex, 25-decision episodes; 4 episodes with a checkpoint
// every 2, 16-wide networks, one thread. Off-policy: 30 warm-up decisions, batches of 16.
// MAPPO: 16 decisions per rollout, so the checkpoint after episode 2 (decision 50) holds 2.
inline RunConfig tiny_run(Algorithm algorithm = Algorithm::kMasac) {
  RunConfig run;
  run.scenario.name = "tiny";
  run.scenario.auv.starts_m = {{4.0, 4.0}, {4.0, 3.0}};
  run.scenario.obstacles.push_back({{-5.0, 5.0}, 1.0});
  run.scenario.current.vortices.push_back({{2.0, -2.0}, 1.0, 0.05, {}, 0.0});
  run.scenario.time.max_decisions = 25;
  run.train.algorithm = algorithm;
  run.train.hidden_sizes = {16, 16};
  run.train.episodes = 4;
  run.train.checkpoint_every = 2;
  run.train.threads = 1;
  run.train.reward_scale = 0.01;
  if (algorithm == Algorithm::kMappo) {
    run.train.rollout_steps = 16;
    run.train.ppo_epochs = 2;
    run.train.minibatches = 4;
    run.train.entropy_coef = 0.01;
  } else {
    run.train.batch_size = 16;
    run.train.buffer_size = 2000;
    run.train.warmup_steps = 30;
  }
  run.seed = 5;
  return run;
}

// An empty path under the temp folder, named after the running test and `name`.
inline fs::path fresh_dir(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir =
      fs::temp_directory_path() /
      fmt::format("auvtrack_rl_{}_{}_{}_{}", test->test_suite_name(), test->name(), name,
                  ::getpid());  // concurrent test runs never share a folder
  fs::remove_all(dir);
  return dir;
}

// metrics.csv without the timing columns (steps_per_s, wall_s), which differ run to run.
inline std::string metrics_without_timing(const fs::path& dir) {
  std::ifstream in(dir / kMetricsFile);
  std::string line, out;
  while (std::getline(in, line)) {
    for (int k = 0; k < 2; ++k) line.resize(line.rfind(','));
    out += line + "\n";
  }
  return out;
}

inline std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

inline std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

// Loads the run's policy twice and checks that both act alike, within the action range, on the
// run's own scenario (with its learner-side observation elements); returns the first.
inline std::unique_ptr<LearnedPolicy> expect_reproducible_policy(const fs::path& dir) {
  auto policy = LearnedPolicy::load(dir);
  auto again = LearnedPolicy::load(dir);
  TrackingEnv env(policy->run().scenario);
  env.reset(3);
  std::vector<double> a(env.num_agents()), b(env.num_agents());
  policy->act(env, a);
  again->act(env, b);
  EXPECT_EQ(a, b);
  for (double w : a) {
    EXPECT_GE(w, env.action_low());
    EXPECT_LE(w, env.action_high());
  }
  EXPECT_EQ(evaluate_policy(env.scenario(), *policy, 2, 9).returns,
            evaluate_policy(env.scenario(), *again, 2, 9).returns);
  return policy;
}

inline TrainOptions quiet() { return TrainOptions{std::nullopt, std::nullopt, true}; }

}  // namespace auvtrack::rl::test
