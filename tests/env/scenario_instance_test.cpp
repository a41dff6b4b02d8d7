// Episodes of a scenario distribution: each reset draws its instance from the episode seed, the
// same in TrackingEnv, VectorEnv and evaluation; an instance written as a fixed scenario replays
// its episode bit for bit; the K-nearest obstacle observation keeps one layout for any number of
// obstacles.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"
#include "control/policy.h"
#include "control/rollout.h"
#include "env/observation_layout.h"
#include "env/tracking_env.h"
#include "env/vector_env.h"

namespace auvtrack {
namespace {

// Positions and headings of every vehicle after each decision, as bits.
std::vector<std::uint64_t> Rollout(const Scenario& scenario, std::uint64_t seed, int decisions,
                                   InstanceSplit split = InstanceSplit::kTest) {
  TrackingEnv env(scenario, split);
  env.reset(seed);
  std::unique_ptr<Policy> policy = make_builtin_policy("lgvf", env.scenario());
  policy->reset(env, seed);
  std::vector<double> actions(env.num_agents());
  std::vector<std::uint64_t> bits;
  for (int k = 0; k < decisions && !env.done(); ++k) {
    policy->act(env, actions);
    env.step(std::span<const double>(actions));
    for (const VehicleState& v : env.world().auvs) {
      bits.push_back(std::bit_cast<std::uint64_t>(v.position_m.x));
      bits.push_back(std::bit_cast<std::uint64_t>(v.position_m.y));
      bits.push_back(std::bit_cast<std::uint64_t>(v.heading_rad));
    }
    bits.push_back(std::bit_cast<std::uint64_t>(env.world().target.position_m.x));
  }
  return bits;
}

TEST(ScenarioInstance, EachResetDrawsTheInstanceOfItsSeed) {
  const Scenario s = load_scenario("paper-random");
  TrackingEnv env(s, InstanceSplit::kTest);
  env.reset(17);
  const std::string first = scenario_to_toml(env.scenario());
  EXPECT_EQ(first, scenario_to_toml(draw_instance(s, InstanceSplit::kTest, 17).scenario));
  env.reset(18);
  EXPECT_NE(scenario_to_toml(env.scenario()), first);
  env.reset(17);
  EXPECT_EQ(scenario_to_toml(env.scenario()), first);
  EXPECT_EQ(scenario_to_toml(env.source_scenario()), scenario_to_toml(s));
}

TEST(ScenarioInstance, TheInstanceFileReplaysItsEpisodeBitForBit) {
  const Scenario s = load_scenario("paper-random");
  for (std::uint64_t seed : {3, 1234567}) {
    const Scenario instance = parse_scenario(
        scenario_to_toml(draw_instance(s, InstanceSplit::kTest, seed).scenario), "instance.toml");
    EXPECT_EQ(Rollout(s, seed, 300), Rollout(instance, seed, 300));
  }
}

TEST(ScenarioInstance, VectorEnvCopiesDrawTheInstanceOfTheirEpisodeSeed) {
  const Scenario s = load_scenario("paper-random");
  VectorEnv envs(s, 3, 99, 2);
  OwnedVectorEnvBuffers buffers = envs.allocate_buffers();
  envs.bind(buffers.view());
  envs.reset();
  for (int k = 0; k < 3; ++k) {
    const Scenario expected =
        draw_instance(s, InstanceSplit::kTrain, envs.episode_seed(k)).scenario;
    EXPECT_EQ(scenario_to_toml(envs.env(k).scenario()), scenario_to_toml(expected)) << k;
  }
}

TEST(ScenarioInstance, EvaluationRunsOneHeldOutInstancePerEpisode) {
  const Scenario s = load_scenario("paper-random");
  TrackingEnv probe(s);
  std::unique_ptr<Policy> policy = make_builtin_policy("straight", probe.scenario());
  const EvaluationResult test =
      evaluate_policy(s, *policy, 4, 5, nullptr, 0, {}, InstanceSplit::kTest);
  EXPECT_EQ(test.split, InstanceSplit::kTest);
  EXPECT_EQ(test.distinct_instances, 4);
  EXPECT_GE(test.instance_draws, 4);
  const EvaluationResult fixed =
      evaluate_policy(load_scenario("paper"), *policy, 3, 5, nullptr, 0, {}, InstanceSplit::kTest);
  EXPECT_EQ(fixed.distinct_instances, 1);
  EXPECT_EQ(fixed.instance_draws, 3);
}

Scenario WithObstacles(int count, int nearest) {
  Scenario s;
  s.auv.starts_m = {{0.0, 0.0}, {1.0, 0.0}};
  s.target.start_m = {-10.0, -10.0};
  s.observation.nearest_obstacles = nearest;
  for (int b = 0; b < count; ++b) {
    s.obstacles.push_back({{3.0 + 2.5 * b, 5.0}, 0.5, {}});
  }
  return s;
}

TEST(ScenarioInstance, NearestObstaclesKeepsOneLayoutForAnyNumberOfObstacles) {
  const ObservationLayout one(WithObstacles(1, 2)), four(WithObstacles(4, 2));
  EXPECT_EQ(one.size(), four.size());
  EXPECT_EQ(observation_layout_difference(WithObstacles(1, 2), WithObstacles(4, 2)), "");
  EXPECT_NE(observation_layout_difference(WithObstacles(1, 0), WithObstacles(4, 0)), "");

  // Four obstacles: AUV 0 at the origin sees the two nearest, nearest first; one obstacle: the
  // second slot is absent (at the AUV, clearance 1).
  TrackingEnv env4(WithObstacles(4, 2)), env1(WithObstacles(1, 2));
  env4.reset(1);
  env1.reset(1);
  const int offset = env4.observation_layout().offset_of("obstacle");
  ASSERT_GE(offset, 0);
  std::vector<float> o4(env4.num_agents() * env4.observation_size());
  std::vector<float> o1(env1.num_agents() * env1.observation_size());
  env4.write_observations(o4.data());
  env1.write_observations(o1.data());
  // With frame = body the vectors are rotated; the clearances are not.
  const double r0 = 2.0, safety = 0.05;
  EXPECT_FLOAT_EQ(o4[offset + 2],
                  static_cast<float>(std::tanh((std::hypot(3.0, 5.0) - 0.5 - safety) / r0)));
  EXPECT_FLOAT_EQ(o4[offset + 5],
                  static_cast<float>(std::tanh((std::hypot(5.5, 5.0) - 0.5 - safety) / r0)));
  EXPECT_EQ(o1[offset + 2], o4[offset + 2]);
  EXPECT_EQ(o1[offset + 3], 0.0F);
  EXPECT_EQ(o1[offset + 4], 0.0F);
  EXPECT_EQ(o1[offset + 5], 1.0F);
  // AUV 1 at x = 1 is nearer the second obstacle's side: the order is by its own clearance.
  const int stride = env4.observation_size();
  EXPECT_FLOAT_EQ(o4[stride + offset + 2],
                  static_cast<float>(std::tanh((std::hypot(2.0, 5.0) - 0.5 - safety) / r0)));
}

TEST(ScenarioInstance, WithOneObstacleTheNearestLayoutEqualsThePapers) {
  // nearest_obstacles = 1 on the paper's one obstacle writes exactly the paper's observation.
  Scenario paper = load_scenario("paper");
  Scenario nearest = paper;
  nearest.observation.nearest_obstacles = 1;
  TrackingEnv a(paper), b(nearest);
  a.reset(4);
  b.reset(4);
  std::vector<float> oa(a.num_agents() * a.observation_size()), ob(oa.size());
  ASSERT_EQ(a.observation_size(), b.observation_size());
  a.write_observations(oa.data());
  b.write_observations(ob.data());
  EXPECT_EQ(oa, ob);
}

}  // namespace
}  // namespace auvtrack
