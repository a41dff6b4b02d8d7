#include "env/vector_env.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "env_fixtures.h"

namespace auvtrack {
namespace {

Scenario short_scenario() {
  Scenario s = test::three_auvs_near_the_obstacle();
  s.current.vortices.push_back({{-5.9, -5.3}, 1.0, 0.05, {}, 0.0});
  s.time.max_decisions = 37;  // several auto-resets within the run
  return s;
}

struct Recording {
  std::vector<float> observations, rewards, dones, final_observations;
  std::vector<double> success;
};

Recording run(int num_threads, int num_envs, int steps) {
  VectorEnv venv(short_scenario(), num_envs, 42, num_threads);
  OwnedVectorEnvBuffers buffers = venv.allocate_buffers();
  venv.bind(buffers.view());
  venv.reset();
  Recording rec;
  std::vector<float> actions(num_envs * venv.num_agents());
  Rng rng(3);
  for (int t = 0; t < steps; ++t) {
    for (float& a : actions) a = static_cast<float>(rng.uniform(-1.0, 1.0));
    venv.step(actions.data());
    rec.observations.insert(rec.observations.end(), buffers.observations.begin(),
                            buffers.observations.end());
    rec.rewards.insert(rec.rewards.end(), buffers.rewards.begin(), buffers.rewards.end());
    for (int k = 0; k < num_envs; ++k) {
      rec.dones.push_back(buffers.terminations[k] + buffers.truncations[k]);
      if (venv.finished_episode(k)) {
        rec.success.push_back(venv.finished_episode(k)->per_auv_success[0]);
        rec.final_observations.insert(
            rec.final_observations.end(),
            buffers.final_observations.begin() + k * venv.num_agents() * venv.observation_size(),
            buffers.final_observations.begin() +
                (k + 1) * venv.num_agents() * venv.observation_size());
      }
    }
  }
  return rec;
}

TEST(VectorEnvTest, ResultsDoNotDependOnThreads) {
  const Recording one = run(1, 7, 100);
  const Recording two = run(2, 7, 100);
  EXPECT_EQ(one.observations, two.observations);
  EXPECT_EQ(one.rewards, two.rewards);
  EXPECT_EQ(one.dones, two.dones);
  EXPECT_EQ(one.final_observations, two.final_observations);
  EXPECT_EQ(one.success, two.success);
  EXPECT_EQ(one.success.size(), 7u * 2u);  // 100 steps / 37 = 2 episodes per copy
}

TEST(VectorEnvTest, CopyMatchesASingleEnvWithItsEpisodeSeed) {
  const Scenario s = short_scenario();
  VectorEnv venv(s, 3, 9, 2);
  OwnedVectorEnvBuffers b = venv.allocate_buffers();
  venv.bind(b.view());
  venv.reset();
  TrackingEnv single(s);
  single.reset(venv.episode_seed(2));
  std::vector<float> obs(single.num_agents() * single.observation_size());
  single.write_observations(obs.data());
  const std::size_t offset = 2 * obs.size();
  for (std::size_t k = 0; k < obs.size(); ++k) EXPECT_EQ(obs[k], b.observations[offset + k]);

  std::vector<float> actions(3 * 3, 0.25f);
  std::vector<float> mine(3, 0.25f);
  for (int t = 0; t < 10; ++t) {
    venv.step(actions.data());
    single.step(std::span<const float>(mine));
  }
  single.write_observations(obs.data());
  for (std::size_t k = 0; k < obs.size(); ++k) EXPECT_EQ(obs[k], b.observations[offset + k]);
  EXPECT_EQ(static_cast<float>(single.rewards()[1]), b.rewards[2 * 3 + 1]);
}

TEST(VectorEnvTest, AutoResetsAndReportsTheFinishedEpisode) {
  VectorEnv venv(short_scenario(), 2, 1, 1);
  OwnedVectorEnvBuffers b = venv.allocate_buffers();
  venv.bind(b.view());
  venv.reset();
  std::vector<float> actions(2 * 3, 0.0f);
  for (int t = 0; t < 36; ++t) {
    venv.step(actions.data());
    EXPECT_FALSE(venv.finished_episode(0).has_value());
  }
  const std::uint64_t first_seed = venv.episode_seed(0);
  venv.step(actions.data());
  EXPECT_EQ(b.truncations[0], 1.0f);
  ASSERT_TRUE(venv.finished_episode(0).has_value());
  EXPECT_EQ(venv.finished_episode(0)->num_decisions, 37);
  EXPECT_NE(venv.episode_seed(0), first_seed);
  EXPECT_EQ(venv.env(0).world().decision_step, 0);  // already reset
}

TEST(VectorEnvTest, RejectsBadArguments) {
  EXPECT_THROW(VectorEnv(short_scenario(), 0, 1, 1), std::invalid_argument);
  EXPECT_THROW(VectorEnv(short_scenario(), 2, 1, 0), std::invalid_argument);
  auto error_of = [](int num_envs, int num_threads) {
    try {
      VectorEnv(short_scenario(), num_envs, 1, num_threads);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error_of(VectorEnv::kMaxEnvs + 1, 1),
            "VectorEnv: num_envs must be in [1, 1048576] (got 1048577)");
  EXPECT_EQ(error_of(2, VectorEnv::kMaxThreads + 1),
            "VectorEnv: num_threads must be in [1, 256] (got 257)");
  EXPECT_EQ(error_of(2, 0), "VectorEnv: num_threads must be in [1, 256] (got 0)");
  VectorEnv most_threads(short_scenario(), 2, 1, VectorEnv::kMaxThreads);  // the bound is allowed
  VectorEnv venv(short_scenario(), 2, 1, 1);
  EXPECT_THROW(venv.reset(), std::logic_error);
  EXPECT_THROW(venv.bind(VectorEnvBuffers{}), std::invalid_argument);
}

}  // namespace
}  // namespace auvtrack
