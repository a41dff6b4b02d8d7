// The physics rules of a distribution's draws (sim/instance_feasibility.h):
// random.current_weaker_than_auv redraws an instance whose drift is nowhere along the target's
// path weaker than the AUVs, counts the redraws, and is a clear error when nothing is feasible.
#include "sim/instance_feasibility.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "config/config_error.h"
#include "config/scenario_loader.h"
#include "env/tracking_env.h"

namespace auvtrack {
namespace {

using ::testing::HasSubstr;

// A uniform current of a random strength across the target's path: half the draws are
// stronger than the AUVs' 0.1 m/s everywhere.
constexpr std::string_view kRandomCurrent = R"(
[auv]
starts_m = [[16.0, 16.0], [16.0, 15.0]]
[current]
background_mps = [{ uniform = [0.0, 0.2] }, 0.0]
[random]
current_weaker_than_auv = true
)";

TEST(InstanceFeasibility, AUniformCurrentStrongerThanTheAuvsIsInfeasible) {
  Scenario s = load_scenario("paper");
  s.current.vortices.clear();
  s.current.background_mps = {0.0, 0.12};
  EXPECT_THAT(current_infeasibility(s), HasSubstr("at least 0.12 m/s everywhere"));
  s.current.background_mps = {0.0, 0.099};
  EXPECT_EQ(current_infeasibility(s), "");
}

TEST(InstanceFeasibility, AStrongVortexOnPartOfThePathLeavesItFeasible) {
  // Fig. 2's vortex of core 4 m and peak ~0.2 m/s around the target's start: the straight path
  // leaves it, so somewhere the current is weaker than the AUVs.
  Scenario s = load_scenario("paper");
  s.current.vortices = {Vortex{.centre_m = {0.0, 4.5}, .core_radius_m = 4.0, .strength_m2ps = 8.0}};
  s.target.speed_mps = 0.02;
  EXPECT_EQ(current_infeasibility(s), "");
  // A target that stays at its start (not straight): only the start counts, where the vortex is
  // stronger than the AUVs.
  s.target.start_m = {4.5, 4.5};
  s.target.motion = TargetMotion::kRandomTurn;
  EXPECT_THAT(current_infeasibility(s), HasSubstr("along the target's start"));
}

TEST(InstanceFeasibility, InfeasibleCurrentsAreRedrawnAndCounted) {
  const Scenario d = parse_scenario(kRandomCurrent, "cfg.toml");
  long long attempts = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const InstanceDraw draw = draw_checked_instance(d, InstanceSplit::kTest, seed);
    EXPECT_LT(std::abs(draw.scenario.current.background_mps.x), 0.1) << seed;
    attempts += draw.attempts;
  }
  // P(feasible) = 1/2 per draw: two draws per instance.
  EXPECT_GT(attempts, 300 * 1.7);
  EXPECT_LT(attempts, 300 * 2.4);
  EXPECT_THAT(distribution_summary(d), HasSubstr("random.current_weaker_than_auv"));
}

TEST(InstanceFeasibility, TheEnvDrawsTheCheckedInstance) {
  const Scenario d = parse_scenario(kRandomCurrent, "cfg.toml");
  TrackingEnv env(d, InstanceSplit::kTest);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env.reset(seed);
    const InstanceDraw draw = draw_checked_instance(d, InstanceSplit::kTest, seed);
    EXPECT_EQ(env.scenario().current.background_mps.x, draw.scenario.current.background_mps.x);
    EXPECT_EQ(env.instance_attempts(), draw.attempts);
  }
}

TEST(InstanceFeasibility, ADrawWithoutTheCheckIsRefused) {
  const Scenario d = parse_scenario(kRandomCurrent, "cfg.toml");
  EXPECT_TRUE(needs_instance_check(d));
  EXPECT_THROW(draw_instance(d, InstanceSplit::kTest, 1), std::logic_error);
  EXPECT_FALSE(needs_instance_check(load_scenario("paper-random")));
}

TEST(InstanceFeasibility, ACurrentAlwaysStrongerIsAClearError) {
  const Scenario d = parse_scenario(R"(
[auv]
starts_m = [[16.0, 16.0], [16.0, 15.0]]
[current]
background_mps = [{ uniform = [0.15, 0.2] }, 0.0]
[random]
max_attempts = 10
current_weaker_than_auv = true
)",
                                    "cfg.toml");
  EXPECT_THAT([&] { draw_checked_instance(d, InstanceSplit::kTest, 3); },
              testing::ThrowsMessage<ConfigError>(
                  testing::AllOf(HasSubstr("cfg.toml: no feasible instance in 10 draws"),
                                 HasSubstr("random.current_weaker_than_auv"))));
}

TEST(InstanceFeasibility, TheKeyIsABoolean) {
  EXPECT_THAT([] { parse_scenario("[random]\ncurrent_weaker_than_auv = 1\n", "cfg.toml"); },
              testing::ThrowsMessage<ConfigError>(HasSubstr("random.current_weaker_than_auv")));
}

}  // namespace
}  // namespace auvtrack
