// Commanded surge (auv.surge = "commanded", docs/model.md#commanded-surge): the keys and their
// errors, the kinematic model obeying the commanded water speed exactly, the fossen-3dof inner
// loop tracking it, the env's two-number actions (layout, clipping, errors), and the built-in
// policies' actions (held speed by default, a random one within bounds).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "../error_message.h"
#include "config/config_error.h"
#include "config/scenario_loader.h"
#include "control/policy.h"
#include "control/rollout.h"
#include "env/tracking_env.h"
#include "sim/world.h"

namespace auvtrack {
namespace {

using testing_support::error_of;

Scenario commanded(Scenario s) {
  s.auv.surge = SurgeControl::kCommanded;
  s.auv.surge_min_mps = 0.0;
  s.auv.surge_max_mps = 0.2;
  return s;
}

Scenario open_water() {
  Scenario s;
  s.auv.starts_m = {{0.0, 0.0}, {5.0, 0.0}};
  s.obstacles.clear();
  s.current.vortices.clear();
  s.current.background_mps = {};
  s.arena_half_width_m = 1000.0;
  s.target.start_m = {-50.0, -50.0};
  s.target.speed_mps = 0.0;
  return s;
}

std::string config_error(const std::string& text) {
  try {
    parse_scenario(text, "test.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CommandedSurge, KeysAreParsedAndChecked) {
  const std::string base = "[auv]\nstarts_m = [[1.0, 1.0], [2.0, 1.0]]\n";
  const Scenario held = parse_scenario(base, "t");
  EXPECT_EQ(held.auv.surge, SurgeControl::kHeld);
  EXPECT_EQ(held.auv.action_size(), 1);
  const Scenario s = parse_scenario(
      base + "surge = \"commanded\"\nsurge_min_mps = 0.05\nsurge_max_mps = 0.3\n", "t");
  EXPECT_EQ(s.auv.surge, SurgeControl::kCommanded);
  EXPECT_EQ(s.auv.action_size(), 2);
  EXPECT_EQ(s.auv.action_low(1), 0.05);
  EXPECT_EQ(s.auv.action_high(1), 0.3);
  // Written and read back the same.
  EXPECT_EQ(scenario_to_toml(parse_scenario(scenario_to_toml(s), "t")), scenario_to_toml(s));

  EXPECT_NE(config_error(base + "surge = \"free\"\n").find("commanded"), std::string::npos);
  EXPECT_NE(config_error(base + "surge = \"commanded\"\nsurge_min_mps = 0.2\nsurge_max_mps = 0.2\n")
                .find("auv.surge_min_mps"),
            std::string::npos);
  EXPECT_NE(config_error(base + "surge = \"commanded\"\nsurge_min_mps = -0.1\n")
                .find("auv.surge_min_mps"),
            std::string::npos);
  const std::string outside = config_error(base + "surge = \"commanded\"\nsurge_max_mps = 0.08\n");
  EXPECT_NE(outside.find("auv.speed_mps"), std::string::npos) << outside;
  EXPECT_NE(outside.find("[0, 0.08]"), std::string::npos) << outside;
  // The BlueROV2's thrusters cannot push it at 1.5 m/s against its damping.
  const std::string thrust = config_error(base +
                                          "model = \"fossen-3dof\"\nsurge = \"commanded\"\n"
                                          "surge_max_mps = 1.5\n");
  EXPECT_NE(thrust.find("auv.surge_max_mps"), std::string::npos) << thrust;
  EXPECT_NE(thrust.find("surge thrust"), std::string::npos) << thrust;
  // With held surge the bounds are not used, and not related to speed_mps.
  EXPECT_NO_THROW(parse_scenario(base + "surge_max_mps = 0.05\n", "t"));
}

TEST(CommandedSurge, KinematicAuvMovesAtTheCommandedSpeed) {
  const Scenario s = commanded(open_water());
  const WorldModel model(s);
  WorldState w;
  reset_world(model, 3, w);
  const Vec2 start0 = w.auvs[0].position_m, start1 = w.auvs[1].position_m;
  const double heading0 = w.auvs[0].heading_rad, heading1 = w.auvs[1].heading_rad;
  // AUV 0 straight at 0.17 m/s, AUV 1 on a circle of radius u/ω at 0.05 m/s.
  const double omega = 0.4, u0 = 0.17, u1 = 0.05;
  const std::vector<double> rates{0.0, omega}, surge{u0, u1};
  const int decisions = 7;
  for (int k = 0; k < decisions; ++k) step_world(model, w, rates, surge);
  const double t = decisions * s.decision_dt_s();
  EXPECT_NEAR(w.auvs[0].position_m.x, start0.x + u0 * t * std::cos(heading0), 1e-12);
  EXPECT_NEAR(w.auvs[0].position_m.y, start0.y + u0 * t * std::sin(heading0), 1e-12);
  const double radius = u1 / omega;
  const Vec2 centre{start1.x - radius * std::sin(heading1), start1.y + radius * std::cos(heading1)};
  const double phase = heading1 + omega * t;
  EXPECT_NEAR(w.auvs[1].position_m.x, centre.x + radius * std::sin(phase), 1e-12);
  EXPECT_NEAR(w.auvs[1].position_m.y, centre.y - radius * std::cos(phase), 1e-12);
}

TEST(CommandedSurge, CommandingTheHeldSpeedIsANoOp) {
  // The same episode bit for bit whether the speed is held or commanded at speed_mps.
  Scenario held = load_scenario("paper");
  const Scenario cmd = commanded(held);
  TrackingEnv a(held), b(cmd);
  a.reset(11);
  b.reset(11);
  const int n = a.num_agents();
  std::vector<double> ya(n), yb(2 * n);
  for (int step = 0; step < 300 && !a.done(); ++step) {
    for (int i = 0; i < n; ++i) {
      ya[i] = std::sin(0.01 * step + i);
      yb[2 * i] = ya[i];
      yb[2 * i + 1] = held.auv.speed_mps;
    }
    a.step(std::span<const double>(ya));
    b.step(std::span<const double>(yb));
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(a.world().auvs[i].position_m.x, b.world().auvs[i].position_m.x) << step;
      ASSERT_EQ(a.world().auvs[i].position_m.y, b.world().auvs[i].position_m.y) << step;
      ASSERT_EQ(a.rewards()[i], b.rewards()[i]) << step;
    }
  }
}

TEST(CommandedSurge, FossenInnerLoopTracksTheCommandedSurge) {
  Scenario s = commanded(open_water());
  s.auv.model = VehicleModel::kFossen3Dof;
  s.current.coupling = CurrentCoupling::kAdvection;
  s.auv.surge_max_mps = 0.3;
  validate_scenario(s);
  const WorldModel model(s);
  WorldState w;
  reset_world(model, 5, w);
  const std::vector<double> rates{0.0, 0.0}, surge{0.25, 0.02};
  auto surge_of = [&](int i) {
    return std::get<std::vector<FossenVehicle::State>>(w.auv_models)[i].motion.u;
  };
  step_world(model, w, rates, surge);
  // After one decision (1 s = one surge time constant) neither has arrived yet...
  EXPECT_GT(surge_of(0), s.auv.speed_mps + 0.3 * (0.25 - s.auv.speed_mps));
  EXPECT_LT(surge_of(0), 0.25 - 0.01);
  EXPECT_LT(surge_of(1), s.auv.speed_mps - 0.3 * (s.auv.speed_mps - 0.02));
  // ...and after 20 s both hold their commands.
  for (int k = 0; k < 19; ++k) step_world(model, w, rates, surge);
  EXPECT_NEAR(surge_of(0), 0.25, 1e-6);
  EXPECT_NEAR(surge_of(1), 0.02, 1e-6);
}

TEST(CommandedSurge, EnvTakesTwoNumbersPerAgentAndClipsBoth) {
  const Scenario s = commanded(load_scenario("paper"));
  TrackingEnv env(s);
  ASSERT_EQ(env.action_size(), 2);
  EXPECT_EQ(env.action_low(1), 0.0);
  EXPECT_EQ(env.action_high(1), 0.2);
  env.reset(1);
  const int n = env.num_agents();
  for (int i = 0; i < n; ++i) EXPECT_EQ(env.surge_commands()[i], s.auv.speed_mps);
  std::vector<double> actions(2 * n, 0.0);
  actions[1] = 5.0;    // agent 0: far above surge_max
  actions[3] = -1.0;   // agent 1: below surge_min
  actions[5] = 0.123;  // agent 2: inside
  env.step(std::span<const double>(actions));
  EXPECT_EQ(env.surge_commands()[0], 0.2);
  EXPECT_EQ(env.surge_commands()[1], 0.0);
  EXPECT_EQ(env.surge_commands()[2], 0.123);

  const std::vector<double> yaw_only(n, 0.0);
  const std::string count = error_of([&] { env.step(std::span<const double>(yaw_only)); });
  EXPECT_NE(count.find("yaw rate, surge speed"), std::string::npos) << count;
  actions[3] = std::nan("");
  const std::string nan = error_of([&] { env.step(std::span<const double>(actions)); });
  EXPECT_NE(nan.find("surge speed of agent 1"), std::string::npos) << nan;
  // A reset puts every command back at speed_mps.
  env.reset(2);
  for (int i = 0; i < n; ++i) EXPECT_EQ(env.surge_commands()[i], s.auv.speed_mps);
}

class SteerLeft final : public Policy {
 public:
  void reset(const TrackingEnv&, std::uint64_t) override {}
  void act(const TrackingEnv&, std::span<double> yaw_rates) override {
    for (double& w : yaw_rates) w = 0.3;
  }
};

TEST(CommandedSurge, PoliciesHoldTheSpeedUnlessTheyCommandIt) {
  const Scenario s = commanded(load_scenario("paper"));
  TrackingEnv env(s);
  env.reset(4);
  SteerLeft steer;
  PolicyActions actions;
  const std::span<const double> a = actions(steer, env);
  ASSERT_EQ(a.size(), 2u * env.num_agents());
  for (int i = 0; i < env.num_agents(); ++i) {
    EXPECT_EQ(a[2 * i], 0.3);
    EXPECT_EQ(a[2 * i + 1], s.auv.speed_mps);
  }
  RandomPolicy random;
  random.reset(env, 4);
  for (int k = 0; k < 50; ++k) {
    const std::span<const double> r = actions(random, env);
    for (int i = 0; i < env.num_agents(); ++i) {
      EXPECT_GE(r[2 * i + 1], 0.0);
      EXPECT_LE(r[2 * i + 1], 0.2);
    }
  }
  // Held surge: only the yaw rates.
  TrackingEnv held(load_scenario("paper"));
  held.reset(4);
  EXPECT_EQ(actions(steer, held).size(), static_cast<std::size_t>(held.num_agents()));
  // Every built-in controller and planner runs an episode with commanded surge.
  Scenario short_episode = s;
  short_episode.time.max_decisions = 30;
  for (const std::string& name : builtin_policy_names()) {
    auto policy = make_builtin_policy(name, short_episode);
    const EvaluationResult r = evaluate_policy(short_episode, *policy, 1, 9);
    EXPECT_EQ(r.episodes.size(), 1u) << name;
  }
}

}  // namespace
}  // namespace auvtrack
