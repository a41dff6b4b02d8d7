#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>

namespace auvtrack {
namespace {

Scenario small_scenario() {
  Scenario s;
  s.auv.starts_m = {{5.0, 5.0}, {5.0, 4.0}};
  s.current.vortices.push_back({{3.0, 3.0}, 1.0, 0.5, {}, 0.0});
  return s;
}

// Reference: forward Euler on q' = v(cos φ, sin φ) + u(q, t), φ' = ω with a tiny step.
VehicleState euler_reference(const CurrentField& field, VehicleState v, double speed,
                             double yaw_rate, double duration, double t0) {
  const int n = 200000;
  const double h = duration / n;
  double t = t0;
  for (int k = 0; k < n; ++k) {
    const Vec2 u = field.drift(field.velocity(v.position_m, t));
    v.position_m +=
        h * (Vec2{speed * std::cos(v.heading_rad), speed * std::sin(v.heading_rad)} + u);
    v.heading_rad += h * yaw_rate;
    t += h;
  }
  return v;
}

TEST(WorldTest, ArcWithoutCurrentIsExact) {
  const CurrentField field(CurrentConfig{});
  VehicleState v;
  v.position_m = {1.0, 2.0};
  v.heading_rad = 0.3;
  const double speed = 0.1, w = 0.7, dt = 0.1;
  const double phi0 = v.heading_rad;
  ArcStepper arc(v.heading_rad, speed, w, dt);
  for (int k = 0; k < 30; ++k) advance_vehicle(field, field.at(0.0), dt, arc, v);
  const double phi = phi0 + w * dt * 30;
  const Vec2 expected{1.0 + speed / w * (std::sin(phi) - std::sin(phi0)),
                      2.0 - speed / w * (std::cos(phi) - std::cos(phi0))};
  EXPECT_NEAR(v.position_m.x, expected.x, 1e-13);
  EXPECT_NEAR(v.position_m.y, expected.y, 1e-13);
  EXPECT_NEAR(std::remainder(v.heading_rad - phi, 2 * kPi), 0.0, 1e-13);
}

TEST(WorldTest, ZeroYawRateIsAStraightLine) {
  const CurrentField field(CurrentConfig{});
  VehicleState v;
  v.heading_rad = kPi / 4;
  ArcStepper arc(v.heading_rad, 0.2, 0.0, 0.5);
  for (int k = 0; k < 10; ++k) advance_vehicle(field, field.at(0.0), 0.5, arc, v);
  EXPECT_NEAR(v.position_m.x, std::sqrt(0.5), 1e-14);
  EXPECT_NEAR(v.position_m.y, std::sqrt(0.5), 1e-14);
}

TEST(WorldTest, ArcWithCurrentMatchesFineEuler) {
  for (CurrentCoupling coupling : {CurrentCoupling::kAdvection, CurrentCoupling::kDrag}) {
    CurrentConfig c;
    c.coupling = coupling;
    c.drag.gain_mps_per_n = 2.0;
    c.vortices.push_back({{2.0, 1.0}, 1.5, 1.2, {0.01, 0.0}, 0.002});  // strong, moving, growing
    const CurrentField field(c);
    VehicleState v;
    v.position_m = {0.5, 0.0};
    v.heading_rad = 1.0;
    v.current_mps = field.velocity(v.position_m, 0.0);
    const double speed = 0.1, w = 0.5, dt = 0.1;
    const VehicleState reference = euler_reference(field, v, speed, w, 20.0, 0.0);
    CurrentField::Snapshot snapshot;
    ArcStepper arc(v.heading_rad, speed, w, dt);
    for (int k = 0; k < 200; ++k) {
      field.update(snapshot, (k + 0.5) * dt);
      advance_vehicle(field, snapshot, dt, arc, v);
    }
    EXPECT_NEAR(v.position_m.x, reference.position_m.x, 2e-4);
    EXPECT_NEAR(v.position_m.y, reference.position_m.y, 2e-4);
    // The current did matter: it moved the vehicle far more than the tolerance.
    VehicleState still = {};
    still.position_m = {0.5, 0.0};
    still.heading_rad = 1.0;
    const VehicleState no_current =
        euler_reference(CurrentField(CurrentConfig{}), still, speed, w, 20.0, 0.0);
    EXPECT_GT(norm(no_current.position_m - reference.position_m), 0.05);
  }
}

TEST(WorldTest, ResetDrawsHeadingsInRangeAndIsSeeded) {
  const WorldModel model(small_scenario());
  WorldState a, b, c;
  reset_world(model, 7, a);
  reset_world(model, 7, b);
  reset_world(model, 8, c);
  for (std::size_t i = 0; i < a.auvs.size(); ++i) {
    EXPECT_GE(a.auvs[i].heading_rad, kPi);
    EXPECT_LE(a.auvs[i].heading_rad, 1.5 * kPi);
    EXPECT_EQ(a.auvs[i].heading_rad, b.auvs[i].heading_rad);
  }
  EXPECT_NE(a.auvs[0].heading_rad, c.auvs[0].heading_rad);
  EXPECT_EQ(a.target.position_m.x, 0.0);
}

TEST(WorldTest, DecisionHoldsTheActionForAllSubsteps) {
  Scenario s = small_scenario();
  s.current.vortices.clear();
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const double phi0 = state.auvs[0].heading_rad;
  const std::vector<double> rates = {0.5, -0.5};
  step_world(model, state, rates);
  EXPECT_NEAR(std::remainder(state.auvs[0].heading_rad - (phi0 + 0.5 * 1.0), 2 * kPi), 0, 1e-12);
  EXPECT_DOUBLE_EQ(state.time_s, 1.0);
  EXPECT_EQ(state.decision_step, 1);
}

TEST(WorldTest, TargetDriftsWithTheCurrent) {
  Scenario s = small_scenario();
  s.current.vortices.clear();
  s.current.background_mps = {0.0, 0.005};
  s.target.heading_rad = 0.0;
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> rates = {0.0, 0.0};
  for (int k = 0; k < 10; ++k) step_world(model, state, rates);
  EXPECT_NEAR(state.target.position_m.x, 0.1, 1e-12);   // 0.01 m/s × 10 s
  EXPECT_NEAR(state.target.position_m.y, 0.05, 1e-12);  // drift 0.005 m/s × 10 s
}

TEST(WorldTest, ContactsAreDetected) {
  Scenario s;
  s.auv.starts_m = {{3.0, 0.0}, {3.05, 0.0}, {-5.0, 0.0}, {0.0, 0.07}};
  s.auv.speed_mps = 1e-6;
  s.obstacles.push_back({{-6.0, 0.0}, 1.0});
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> rates(4, 0.0);
  step_world(model, state, rates);
  EXPECT_TRUE(state.contacts[0].with_auv);
  EXPECT_TRUE(state.contacts[1].with_auv);
  EXPECT_FALSE(state.contacts[2].with_auv);
  EXPECT_TRUE(state.contacts[2].with_obstacle);
  EXPECT_TRUE(state.contacts[3].with_target);
  EXPECT_FALSE(state.contacts[0].with_obstacle);
  EXPECT_FALSE(state.left_arena);
}

TEST(WorldTest, LeavingTheArenaIsFlagged) {
  Scenario s;
  s.auv.starts_m = {{19.95, 0.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.0;
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> rates = {0.0};
  step_world(model, state, rates);
  EXPECT_TRUE(state.left_arena);
}

TEST(WorldTest, RandomTurnTargetChangesYawRateOnSchedule) {
  Scenario s = small_scenario();
  s.target.motion = TargetMotion::kRandomTurn;
  s.target.turn_interval_s = 5.0;
  s.target.max_turn_rate_radps = 0.1;
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 3, state);
  const std::vector<double> rates = {0.0, 0.0};
  std::vector<double> seen;
  for (int k = 0; k < 20; ++k) {
    step_world(model, state, rates);
    seen.push_back(state.target_yaw_rate_radps);
    EXPECT_LE(std::abs(state.target_yaw_rate_radps), 0.1);
  }
  EXPECT_EQ(seen[0], seen[4]);  // held for 5 s
  EXPECT_NE(seen[4], seen[5]);  // redrawn at t = 5 s
}

TEST(WorldTest, EvasiveTargetTurnsAwayFromANearbyAuv) {
  Scenario s;
  s.auv.starts_m = {{1.0, 0.0}};  // east of the target
  s.auv.speed_mps = 1e-6;
  s.target.heading_rad = 0.0;  // heading straight at the AUV
  s.target.motion = TargetMotion::kEvasive;
  s.target.max_turn_rate_radps = 0.2;
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> rates = {0.0};
  for (int k = 0; k < 40; ++k) step_world(model, state, rates);
  // After turning for long enough it heads away from the AUV.
  const Vec2 away = state.target.position_m - state.auvs[0].position_m;
  EXPECT_GT(std::cos(state.target.heading_rad - std::atan2(away.y, away.x)), 0.999);
}

}  // namespace
}  // namespace auvtrack
