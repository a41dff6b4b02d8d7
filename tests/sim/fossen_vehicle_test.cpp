// The fossen-3dof vehicle against what its equations must give: the damping law of a coasting
// hull, the analytic steady turn, a passive hull carried by the current, the kinematic model in
// the limit of instant, unlimited actuation, the stated yaw-rate lag, the thrusters' limits, a
// failed thruster, and the integration's convergence.
#include "sim/fossen_vehicle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "config/config_error.h"
#include "config/scenario_loader.h"
#include "core/rng.h"
#include "sim/world.h"

namespace auvtrack {
namespace {

Scenario fossen_scenario() {
  Scenario s;
  s.auv.model = VehicleModel::kFossen3Dof;
  s.auv.starts_m = {{0.0, 0.0}};
  s.time.max_decisions = 100000;
  s.arena_half_width_m = 1000.0;
  return s;
}

// A state put directly in a motion, with the thrusters' limits set to 0 (a passive hull) when
// `passive`.
FossenVehicle::State motion_state(const Scenario& s, FossenVehicle::Motion motion, bool passive,
                                  double yaw_rate = 0.0) {
  FossenVehicle::State state;
  state.params = FossenVehicle::params(s, 0, yaw_rate, s.time.physics_dt_s);
  if (passive) {
    state.params.forward_max = 0.0;
    state.params.reverse_max = 0.0;
  }
  state.motion = motion;
  state.motion.heading_unit = {std::cos(motion.heading_rad), std::sin(motion.heading_rad)};
  state.initialized = true;
  return state;
}

TEST(FossenVehicle, CoastingHullSlowsByTheDampingLaw) {
  // τ = 0, v = r = 0: (m − X_u̇) u̇ = −(D_u + D_uu u) u, whose solution is
  // u(t) = a u0 e^{−at/M} / (a + b u0 (1 − e^{−at/M})) and whose distance is
  // x(t) = (M/b) ln((a + b u0)/(a + b u(t))).
  const Scenario s = fossen_scenario();
  const DynamicsConfig& d = s.auv.dynamics;
  const double a = d.damping_surge_linear, b = d.damping_surge_quadratic;
  const double mass = d.mass_kg + d.added_mass_surge_kg;
  const double u0 = 0.3;
  FossenVehicle::State state = motion_state(s, {0.0, u0, 0.0, 0.0, {}}, true);
  Vec2 travelled{};
  const double dt = s.time.physics_dt_s;
  for (int k = 0; k < 100; ++k) travelled += FossenVehicle::own_displacement(state);
  const double t = 100 * dt;
  const double e = std::exp(-a * t / mass);
  const double u = a * u0 * e / (a + b * u0 * (1.0 - e));
  EXPECT_NEAR(state.motion.u, u, 1e-7 * u0);
  EXPECT_NEAR(travelled.x, mass / b * std::log((a + b * u0) / (a + b * u)), 1e-6);
  EXPECT_NEAR(travelled.y, 0.0, 1e-15);
  EXPECT_LT(state.motion.u, 0.2 * u0);
  for (double f : state.motion.force_n) EXPECT_EQ(f, 0.0);
}

TEST(FossenVehicle, SteadyTurnMatchesTheAnalyticSteadyState) {
  // With free sway the steady turn at surge u and yaw rate r has a sideslip v solving
  // (m − X_u̇) u r + (D_v + D_vv|v|) v = 0, and the hull turns on a circle of radius √(u² + v²)/r,
  // wider than the kinematic v_AUV/ω.
  Scenario s = fossen_scenario();
  s.auv.dynamics.hold_sway = false;
  const double omega = 0.8;
  const DynamicsConfig& d = s.auv.dynamics;
  const double u = s.auv.speed_mps;
  const double side_force = (d.mass_kg + d.added_mass_surge_kg) * u * omega;
  // D_vv v² + D_v v − side_force = 0 for v < 0 (outward, to starboard for a left turn).
  const double bq = d.damping_sway_quadratic, bl = d.damping_sway_linear;
  const double v = -(-bl + std::sqrt(bl * bl + 4.0 * bq * side_force)) / (2.0 * bq);
  const WorldModel model(s);
  WorldState w;
  reset_world(model, 1, w);
  const std::vector<double> command{omega};
  for (int k = 0; k < 120; ++k) step_world(model, w, command);
  const auto& states = std::get<std::vector<FossenVehicle::State>>(w.auv_models);
  const FossenVehicle::Motion& m = states[0].motion;
  EXPECT_NEAR(m.u, u, 1e-9);
  EXPECT_NEAR(m.r, omega, 1e-9);
  EXPECT_NEAR(m.v, v, 1e-9);
  // The circle: the ground speed is √(u² + v²) and the turn ω. The world's ground velocity is
  // the last step's chord over Δt: the arc's speed × sin(ωΔt/2)/(ωΔt/2).
  const double radius = std::hypot(u, v) / omega;
  const double half_turn = 0.5 * omega * s.time.physics_dt_s;
  EXPECT_NEAR(norm(w.auvs[0].ground_velocity_mps), omega * radius * std::sin(half_turn) / half_turn,
              1e-9);
  EXPECT_GT(radius, 1.2 * u / omega);
}

TEST(FossenVehicle, PassiveHullIsCarriedAtTheCurrentsSpeed) {
  // A hull at rest over the ground in a current c along its axis moves at −c through the water;
  // without thrust the damping brings the relative velocity to 0: it ends moving with the
  // current. (The world adds c to the motion through the water.)
  const Scenario s = fossen_scenario();
  const double c = 0.08;
  FossenVehicle::State state = motion_state(s, {0.0, -c, 0.0, 0.0, {}}, true);
  const double dt = s.time.physics_dt_s;
  Vec2 ground{};
  for (int k = 0; k < 400; ++k)
    ground = (1.0 / dt) * FossenVehicle::own_displacement(state) + Vec2{c, 0.0};
  EXPECT_NEAR(ground.x, c, 1e-9);
  EXPECT_NEAR(ground.y, 0.0, 1e-12);
}

TEST(FossenVehicle, UniformCurrentShiftsTheTrajectoryByItsDisplacement) {
  // The current enters through the relative velocity alone: in a uniform current c the
  // trajectory is the still-water one moved by c·t, every step.
  Scenario still = fossen_scenario();
  Scenario moving = still;
  moving.current.background_mps = {0.03, -0.02};
  const WorldModel a(still), b(moving);
  WorldState wa, wb;
  reset_world(a, 3, wa);
  reset_world(b, 3, wb);
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    const std::vector<double> command{rng.uniform(-1.0, 1.0)};
    step_world(a, wa, command);
    step_world(b, wb, command);
    const Vec2 shift = wa.time_s * moving.current.background_mps;
    ASSERT_NEAR(wb.auvs[0].position_m.x, wa.auvs[0].position_m.x + shift.x, 1e-11) << k;
    ASSERT_NEAR(wb.auvs[0].position_m.y, wa.auvs[0].position_m.y + shift.y, 1e-11) << k;
    ASSERT_NEAR(wb.auvs[0].heading_rad, wa.auvs[0].heading_rad, 1e-12) << k;
  }
}

// The AUVs' positions after `decisions` decisions of the same random yaw rates.
std::vector<Vec2> open_loop(const Scenario& s, int decisions, std::uint64_t seed) {
  const WorldModel model(s);
  WorldState w;
  reset_world(model, 5, w);
  Rng rng(seed);
  std::vector<double> command(s.auv.starts_m.size());
  std::vector<Vec2> path;
  for (int k = 0; k < decisions; ++k) {
    // Piecewise constant, often saturated commands.
    if (k % 7 == 0) {
      for (double& c : command) {
        c = std::clamp(rng.uniform(-1.6, 1.6), s.auv.yaw_rate_min_radps, s.auv.yaw_rate_max_radps);
      }
    }
    step_world(model, w, command);
    for (const VehicleState& v : w.auvs) path.push_back(v.position_m);
  }
  return path;
}

double largest_gap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double gap = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) gap = std::max(gap, norm(a[k] - b[k]));
  return gap;
}

TEST(FossenVehicle, InstantUnlimitedActuationIsTheKinematicModel) {
  // Time constants of 10⁻⁴ s, thrust 10⁶ N and sway held: the vehicle obeys its commands at once.
  // What remains is the lag τ·Δω of the heading at each command change (telescoping: at most
  // τ·(ω_max − ω_min) ≈ 2·10⁻⁴ rad), so over 200 decisions at 0.1 m/s the paths agree to within
  // a few millimetres.
  Scenario kinematic = load_scenario("paper");
  Scenario fast = kinematic;
  fast.auv.model = VehicleModel::kFossen3Dof;
  DynamicsConfig& d = fast.auv.dynamics;
  d.thruster_time_constant_s = 1e-4;
  d.yaw_rate_time_constant_s = 1e-4;
  d.surge_time_constant_s = 1e-4;
  d.sway_time_constant_s = 1e-4;
  d.thrust_forward_max_n = 1e6;
  d.thrust_reverse_max_n = 1e6;
  d.autopilot_period_s = 1e-5;  // a tenth of the loop's time constants
  validate_scenario(fast);
  const double gap = largest_gap(open_loop(kinematic, 200, 11), open_loop(fast, 200, 11));
  EXPECT_LT(gap, 5e-3);
  // The BlueROV2 itself is visibly a vehicle on the same commands, the more so with free sway.
  Scenario real = kinematic;
  real.auv.model = VehicleModel::kFossen3Dof;
  EXPECT_GT(largest_gap(open_loop(kinematic, 200, 11), open_loop(real, 200, 11)), 0.02);
  real.auv.dynamics.hold_sway = false;
  EXPECT_GT(largest_gap(open_loop(kinematic, 200, 11), open_loop(real, 200, 11)), 0.1);
}

TEST(FossenVehicle, HalvingTheIntegrationStepMovesATrajectoryByLessThanAMillimetre) {
  Scenario s = load_scenario("paper");
  s.auv.model = VehicleModel::kFossen3Dof;
  Scenario fine = s;
  fine.auv.dynamics.integration_steps = 2 * s.auv.dynamics.integration_steps;
  const double gap = largest_gap(open_loop(s, 2000, 13), open_loop(fine, 2000, 13));
  EXPECT_LT(gap, 1e-3);
}

TEST(FossenVehicle, LanesGiveTheOneAtATimeNumbersBitForBit) {
  // own_displacements() steps the AUVs in SIMD lanes; it must give own_displacement()'s numbers
  // exactly: groups of 4 and a last lone AUV, a failed thruster, free and held sway, saturated
  // thrusters, and turns fast enough (|δ| > 0.25 rad in a stage) to need the library's sin/cos.
  struct Case {
    bool hold_sway;
    double yaw_rate_max, thrust;
  };
  for (const Case& c :
       {Case{true, kPi / 3.0, 30.4}, Case{false, kPi / 3.0, 30.4}, Case{true, 12.0, 5000.0}}) {
    Scenario s = fossen_scenario();
    s.auv.starts_m = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}};
    s.auv.yaw_rate_min_radps = -c.yaw_rate_max;
    s.auv.yaw_rate_max_radps = c.yaw_rate_max;
    s.auv.dynamics.hold_sway = c.hold_sway;
    s.auv.dynamics.thrust_forward_max_n = c.thrust;
    s.auv.dynamics.thrust_reverse_max_n = c.thrust;
    s.auv.dynamics.yaw_rate_time_constant_s = 0.05;
    s.auv.dynamics.failed_thruster_auv = 2;
    s.auv.surge = SurgeControl::kCommanded;
    s.auv.surge_max_mps = 0.3;
    validate_scenario(s);
    std::vector<FossenVehicle::State> lanes(5), single(5);
    std::vector<Vec2> out(5);
    Rng rng(17);
    int long_turns = 0;
    for (int decision = 0; decision < 60; ++decision) {
      for (int i = 0; i < 5; ++i) {
        const double omega = rng.uniform(-c.yaw_rate_max, c.yaw_rate_max);
        const double surge = rng.uniform(0.0, 0.3);
        FossenVehicle::start(s, i, omega, surge, s.time.physics_dt_s, lanes[i].motion.heading_rad,
                             lanes[i]);
        FossenVehicle::start(s, i, omega, surge, s.time.physics_dt_s, single[i].motion.heading_rad,
                             single[i]);
      }
      for (int step = 0; step < 10; ++step) {
        FossenVehicle::own_displacements(lanes, out);
        for (int i = 0; i < 5; ++i) {
          const Vec2 expected = FossenVehicle::own_displacement(single[i]);
          const auto& a = lanes[i].motion;
          const auto& b = single[i].motion;
          ASSERT_EQ(out[i].x, expected.x) << decision << " " << step << " " << i;
          ASSERT_EQ(out[i].y, expected.y);
          ASSERT_EQ(a.heading_rad, b.heading_rad);
          ASSERT_EQ(a.u, b.u);
          ASSERT_EQ(a.v, b.v);
          ASSERT_EQ(a.r, b.r);
          ASSERT_EQ(a.heading_unit.x, b.heading_unit.x);
          ASSERT_EQ(a.heading_unit.y, b.heading_unit.y);
          for (int k = 0; k < 4; ++k) ASSERT_EQ(a.force_n[k], b.force_n[k]);
          long_turns += std::abs(b.r) * s.time.physics_dt_s / 2.0 > 0.25;
        }
      }
    }
    if (c.yaw_rate_max > 10.0) {
      EXPECT_GT(long_turns, 10);  // the fallback was exercised
    }
  }
}

TEST(FossenVehicle, YawRateStepShowsTheInnerLoopsLag) {
  // Thrusters almost instant: the yaw rate follows the first-order reference ω(1 − e^{−t/τ}).
  Scenario s = fossen_scenario();
  s.auv.dynamics.thruster_time_constant_s = 1e-4;
  s.auv.dynamics.autopilot_period_s = 1e-4;
  const double omega = 0.5, tau = s.auv.dynamics.yaw_rate_time_constant_s;
  FossenVehicle::State state;
  FossenVehicle::start(s, 0, omega, s.auv.speed_mps, s.time.physics_dt_s, 0.0, state);
  for (int k = 1; k <= 20; ++k) {
    FossenVehicle::own_displacement(state);
    const double t = k * s.time.physics_dt_s;
    EXPECT_NEAR(state.motion.r, omega * (1.0 - std::exp(-t / tau)), 2e-3 * omega) << t;
  }
  // With the BlueROV2's thruster lag the response is slower still, and it settles.
  Scenario real = fossen_scenario();
  FossenVehicle::State lagged;
  FossenVehicle::start(real, 0, omega, real.auv.speed_mps, real.time.physics_dt_s, 0.0, lagged);
  for (int k = 0; k < 5; ++k) FossenVehicle::own_displacement(lagged);  // 0.5 s = τ
  EXPECT_LT(lagged.motion.r, omega * (1.0 - std::exp(-1.0)));
  EXPECT_GT(lagged.motion.r, 0.3 * omega);
  for (int k = 0; k < 100; ++k) FossenVehicle::own_displacement(lagged);
  EXPECT_NEAR(lagged.motion.r, omega, 1e-6);
}

TEST(FossenVehicle, ThrustStaysWithinItsLimits) {
  Scenario s = fossen_scenario();
  s.auv.dynamics.thrust_forward_max_n = 6.0;
  s.auv.dynamics.thrust_reverse_max_n = 5.0;
  s.auv.dynamics.yaw_rate_time_constant_s = 0.05;  // asks for far more than the thrusters give
  validate_scenario(s);
  FossenVehicle::State state;
  Rng rng(3);
  bool saturated = false;
  for (int k = 0; k < 300; ++k) {
    FossenVehicle::start(s, 0, rng.uniform(-1.0, 1.0), s.auv.speed_mps, s.time.physics_dt_s,
                         state.motion.heading_rad, state);
    for (int step = 0; step < 10; ++step) {
      FossenVehicle::own_displacement(state);
      for (double f : state.motion.force_n) {
        ASSERT_LE(f, 6.0 + 1e-12);
        ASSERT_GE(f, -5.0 - 1e-12);
        saturated = saturated || f > 5.4 || f < -4.5;  // the lagged force near its limit
      }
    }
  }
  EXPECT_TRUE(saturated);
}

TEST(FossenVehicle, AllocationGivesTheAskedForceWithinTheLimits) {
  const Scenario s = fossen_scenario();
  const FossenVehicle::Params p = FossenVehicle::params(s, 0, 0.0, 0.1);
  const std::array<double, 3> tau{3.0, -1.5, 0.4};
  const std::array<double, 4> f = FossenVehicle::allocate(p, tau);
  for (int k = 0; k < 3; ++k) {
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += p.allocation[k][i] * f[i];
    EXPECT_NEAR(sum, tau[k], 1e-12) << k;
  }
  // Beyond the limits the direction is kept and the largest force sits at its limit.
  const std::array<double, 4> g = FossenVehicle::allocate(p, {1000.0, 0.0, 100.0});
  double largest = 0.0;
  for (double x : g) largest = std::max(largest, std::abs(x));
  EXPECT_NEAR(largest, s.auv.dynamics.thrust_forward_max_n, 1e-9);
  double surge = 0.0, yaw = 0.0;
  for (int i = 0; i < 4; ++i) {
    surge += p.allocation[0][i] * g[i];
    yaw += p.allocation[2][i] * g[i];
  }
  EXPECT_NEAR(yaw / surge, 0.1, 1e-12);
}

TEST(FossenVehicle, FailedThrusterGivesNoForceAndBendsThePath) {
  Scenario s = load_scenario("paper");
  s.auv.model = VehicleModel::kFossen3Dof;
  Scenario failed = s;
  failed.auv.dynamics.failed_thruster_auv = 2;
  failed.auv.dynamics.failed_thruster = 3;
  validate_scenario(failed);
  const WorldModel model(failed);
  WorldState w;
  reset_world(model, 1, w);
  const std::vector<double> command(3, 0.2);
  for (int k = 0; k < 50; ++k) step_world(model, w, command);
  const auto& states = std::get<std::vector<FossenVehicle::State>>(w.auv_models);
  EXPECT_EQ(states[1].motion.force_n[2], 0.0);
  EXPECT_NE(states[0].motion.force_n[2], 0.0);
  const std::vector<Vec2> healthy = open_loop(s, 100, 2), broken = open_loop(failed, 100, 2);
  EXPECT_EQ(healthy[0].x, broken[0].x);  // AUV 1 is untouched
  EXPECT_GT(norm(healthy[healthy.size() - 2] - broken[broken.size() - 2]), 0.05);  // AUV 2
}

TEST(FossenVehicle, ResetStartsTheDynamicsOver) {
  Scenario s = load_scenario("paper");
  s.auv.model = VehicleModel::kFossen3Dof;
  const WorldModel model(s);
  WorldState a, b;
  reset_world(model, 9, a);
  const std::vector<double> command(3, 0.7);
  for (int k = 0; k < 30; ++k) step_world(model, a, command);
  reset_world(model, 9, a);
  reset_world(model, 9, b);
  for (int k = 0; k < 30; ++k) {
    step_world(model, a, command);
    step_world(model, b, command);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.auvs[i].position_m.x, b.auvs[i].position_m.x);
    EXPECT_EQ(a.auvs[i].heading_rad, b.auvs[i].heading_rad);
  }
}

std::string with_fossen(const std::string& lines) {
  return "[auv]\nstarts_m = [[1.0, 1.0], [2.0, 1.0]]\nmodel = \"fossen-3dof\"\n" + lines;
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_scenario(text, "test.toml");
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(FossenVehicle, DynamicsKeysAreChecked) {
  EXPECT_EQ(parse_scenario(with_fossen(""), "t").auv.model, VehicleModel::kFossen3Dof);
  expect_error(with_fossen("[auv.dynamics]\nmass_kg = 0\n"), "auv.dynamics.mass_kg");
  expect_error(with_fossen("[auv.dynamics]\nvehicle = \"remus\"\n"), "bluerov2");
  expect_error(with_fossen("[auv.dynamics]\nwings = 2\n"), "auv.dynamics.wings");
  expect_error(with_fossen("[auv.dynamics]\nfailed_thruster = 5\n"),
               "auv.dynamics.failed_thruster");
  expect_error(with_fossen("[auv.dynamics]\nfailed_thruster_auv = 3\n"), "[1, 2]");
  expect_error(with_fossen("[auv.dynamics]\nthruster_angle_rad = 1.5707963267948966\n"),
               "auv.dynamics.thruster_angle_rad");
  expect_error(with_fossen("[auv.dynamics]\nautopilot_period_s = 0\n"),
               "auv.dynamics.autopilot_period_s");
  expect_error(with_fossen("[auv.dynamics]\nintegration_steps = 0\n"),
               "auv.dynamics.integration_steps");
  expect_error(with_fossen("[auv.dynamics]\nhold_sway = 1\n"), "auv.dynamics.hold_sway");
  expect_error(with_fossen("speed_mps = 1.5\n"), "surge thrust");
  expect_error(with_fossen("[auv.dynamics]\nthruster_x_m = 0\nthruster_y_m = 0\n"), "yaw moment");
  expect_error(with_fossen("[current]\ncoupling = \"drag\"\n"), "current.coupling");
  // The kinematic model ignores the table, but its values are still checked.
  expect_error("[auv]\nstarts_m = [[1.0, 1.0]]\n[auv.dynamics]\nmass_kg = -1\n",
               "auv.dynamics.mass_kg");
}

TEST(FossenVehicle, CurrentScaleMultipliesTheField) {
  Scenario s = load_scenario("strong-currents");
  const CurrentField base(s);
  s.current.scale = 2.0;
  const CurrentField doubled(s);
  for (const Vec2 p : {Vec2{1.0, 2.0}, Vec2{-3.0, 0.5}, Vec2{6.0, -4.0}}) {
    const Vec2 a = base.velocity(p, 10.0), b = doubled.velocity(p, 10.0);
    EXPECT_NEAR(b.x, 2.0 * a.x, 1e-15);
    EXPECT_NEAR(b.y, 2.0 * a.y, 1e-15);
  }
  EXPECT_NEAR(doubled.max_drift_mps(), 2.0 * base.max_drift_mps(), 1e-12);
}

}  // namespace
}  // namespace auvtrack
