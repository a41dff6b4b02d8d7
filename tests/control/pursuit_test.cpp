#include "control/pursuit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "config/scenario_loader.h"
#include "env/tracking_env.h"

namespace auvtrack {
namespace {

// The paper's geometry without current: pursuit brings every AUV to the standoff circle and
// keeps it near there (it has no orbit direction, so it hovers about the circle).
TEST(PursuitPolicyTest, ReachesTheStandoffCircleWithoutCurrent) {
  Scenario s = load_scenario("paper");
  s.current.vortices.clear();
  s.obstacles.clear();
  s.time.max_decisions = 600;
  TrackingEnv env(s);
  env.reset(3);
  PursuitPolicy policy;
  policy.reset(env, 3);
  std::vector<double> w(env.num_agents());
  std::vector<double> late(env.num_agents(), 0.0);
  int late_steps = 0;
  while (!env.done()) {
    policy.act(env, w);
    for (double rate : w) {
      EXPECT_GE(rate, s.auv.yaw_rate_min_radps);
      EXPECT_LE(rate, s.auv.yaw_rate_max_radps);
    }
    env.step(std::span<const double>(w));
    if (env.world().decision_step > 400) {
      for (int i = 0; i < env.num_agents(); ++i) late[i] += env.distances_to_target()[i];
      ++late_steps;
    }
  }
  ASSERT_GT(late_steps, 0);
  for (int i = 0; i < env.num_agents(); ++i) {
    EXPECT_NEAR(late[i] / late_steps, s.reward.standoff_radius_m, 0.5) << "AUV " << i;
  }
}

// Heading straight at the circle: no turn; the circle on its left: the fastest left turn.
TEST(PursuitPolicyTest, TurnsTowardTheCircleSaturated) {
  Scenario s = load_scenario("paper");
  s.auv.starts_m = {{10.0, 0.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = kPi;  // facing the target at the origin
  TrackingEnv env(s);
  env.reset(1);
  PursuitPolicy policy;
  std::vector<double> w(1);
  policy.act(env, w);
  EXPECT_NEAR(w[0], 0.0, 1e-9);
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.5 * kPi;  // the target on its left
  TrackingEnv side(s);
  side.reset(1);
  policy.act(side, w);
  EXPECT_DOUBLE_EQ(w[0], s.auv.yaw_rate_max_radps);  // turn left as fast as allowed
}

}  // namespace
}  // namespace auvtrack
