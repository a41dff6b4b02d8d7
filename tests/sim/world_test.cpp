#include "sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace auvtrack {
namespace {

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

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

// An AUV at (−10, 0) heading east at 0.1 m/s and an obstacle of radius 0.5 m at (10, 0) moving
// west at 0.9 m/s close at 1 m/s: contact (distance < 0.5 + 0.05 m) when 20 − t < 0.55, i.e.
// t > 19.45 s, first seen at the end of the physics step ending at 19.5 s, in decision 19
// (t ∈ [19, 20] s). At the start of that decision they are 1 m apart, farther than the AUV
// alone can close in a decision: the broad phase must count the obstacle's motion.
TEST(WorldTest, MovingObstacleMeetsAnAuvOnACollisionCourse) {
  Scenario s;
  s.auv.starts_m = {{-10.0, 0.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.0;
  s.target.start_m = {0.0, -15.0};
  s.target.speed_mps = 0.0;
  s.current.vortices.clear();
  s.obstacles = {{{10.0, 0.0}, 0.5, {-0.9, 0.0}}};
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> rates{0.0};
  int first_contact = -1;
  for (int decision = 0; decision < 30 && first_contact < 0; ++decision) {
    step_world(model, state, rates);
    if (state.contacts[0].with_obstacle) first_contact = decision;
  }
  EXPECT_EQ(first_contact, 19);
  // At the end of decision 19 (t = 20 s): the AUV at −8, the obstacle at 10 − 18 = −8.
  EXPECT_NEAR(state.auvs[0].position_m.x, -8.0, 1e-9);
  EXPECT_NEAR(s.obstacles[0].centre_at(state.time_s).x, -8.0, 1e-12);

  // The same obstacle fixed: contact only when 20 − 0.1·t < 0.55, t > 194.5 s (decision 194).
  s.obstacles[0].velocity_mps = {};
  const WorldModel fixed(s);
  reset_world(fixed, 1, state);
  first_contact = -1;
  for (int decision = 0; decision < 300 && first_contact < 0; ++decision) {
    step_world(fixed, state, rates);
    if (state.contacts[0].with_obstacle) first_contact = decision;
  }
  EXPECT_EQ(first_contact, 194);
}

// An obstacle at (1.1, 10) moving south at 0.1 m/s and the AUV from (−10, 0) east at 0.1 m/s:
// their offset (0.1t − 11.1, 0.1t − 10) runs along x − y = −1.1, at least 1.1/√2 = 0.78 m
// (at t ≈ 105.5 s), more than the contact distance 0.55 m: no contact, even though both
// cross (1.1, 0) within 11 s of each other.
TEST(WorldTest, MovingObstacleThatPassesByDoesNotTouch) {
  Scenario s;
  s.auv.starts_m = {{-10.0, 0.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.0;
  s.target.start_m = {0.0, -15.0};
  s.target.speed_mps = 0.0;
  s.current.vortices.clear();
  s.obstacles = {{{1.1, 10.0}, 0.5, {0.0, -0.1}}};
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> rates{0.0};
  double closest = 1e9;
  for (int decision = 0; decision < 200; ++decision) {
    step_world(model, state, rates);
    ASSERT_FALSE(state.contacts[0].with_obstacle) << decision;
    closest =
        std::min(closest, norm(state.auvs[0].position_m - s.obstacles[0].centre_at(state.time_s)));
  }
  EXPECT_NEAR(closest, 1.1 / std::sqrt(2.0), 5e-3);  // sampled once a decision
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

TEST(WorldTest, WrapAngleIsRemainderBitForBit) {
  std::vector<double> angles = {0.0, -0.0, kPi, -kPi, 3.0 * kPi, -3.0 * kPi, 2.0 * kPi, 1e300};
  for (double a : {kPi, 3.0 * kPi, 5.0 * kPi}) {  // around the boundaries
    double up = a, down = a;
    for (int k = 0; k < 64; ++k) {
      up = std::nextafter(up, 100.0);
      down = std::nextafter(down, 0.0);
      angles.insert(angles.end(), {up, down, -up, -down});
    }
  }
  for (double a = -40.0; a <= 40.0; a += 1.1e-4) angles.push_back(a);
  for (double a : angles) {
    ASSERT_TRUE(same_bits(wrap_angle(a), std::remainder(a, 2.0 * kPi))) << a;
  }
}

// step_world() without its fast paths: every vehicle on its own with
// advance_vehicle(), every contact and arena test after every physics step, std::remainder
// for the headings. The target must move straight.
void reference_step(const WorldModel& model, WorldState& w, const std::vector<double>& rates) {
  const Scenario& s = model.scenario;
  const double dt = s.time.physics_dt_s;
  const std::size_t n = w.auvs.size();
  w.contacts.assign(n, AuvContacts{});
  w.left_arena = false;
  std::vector<ArcStepper> arcs;
  for (std::size_t i = 0; i < n; ++i) {
    arcs.emplace_back(w.auvs[i].heading_rad, s.auv.speed_mps, rates[i], dt);
  }
  ArcStepper target_arc(w.target.heading_rad, s.target.speed_mps, 0.0, dt);
  const double start_s = s.decision_dt_s() * w.decision_step;
  CurrentField::Snapshot current;
  if (model.current.is_steady()) model.current.update(current, start_s);
  const double r = s.auv.safety_radius_m;
  for (int sub = 0; sub < s.time.substeps_per_decision; ++sub) {
    if (!model.current.is_steady()) model.current.update(current, w.time_s + 0.5 * dt);
    advance_vehicle(model.current, current, dt, target_arc, w.target);
    for (std::size_t i = 0; i < n; ++i)
      advance_vehicle(model.current, current, dt, arcs[i], w.auvs[i]);
    w.time_s = start_s + dt * (sub + 1);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 p = w.auvs[i].position_m;
      for (std::size_t j = i + 1; j < n; ++j) {
        if (norm_squared(p - w.auvs[j].position_m) < 4.0 * r * r) {
          w.contacts[i].with_auv = w.contacts[j].with_auv = true;
        }
      }
      for (const Obstacle& o : s.obstacles) {
        const double reach = o.radius_m + r;
        if (norm_squared(p - o.centre_at(w.time_s)) < reach * reach) {
          w.contacts[i].with_obstacle = true;
        }
      }
      const double reach = r + s.target.safety_radius_m;
      if (norm_squared(p - w.target.position_m) < reach * reach) w.contacts[i].with_target = true;
      if (outside_arena(s, p)) w.left_arena = true;
    }
    if (outside_arena(s, w.target.position_m)) w.left_arena = true;
  }
  for (VehicleState& v : w.auvs) v.heading_rad = std::remainder(v.heading_rad, 2.0 * kPi);
  w.target.heading_rad = std::remainder(w.target.heading_rad, 2.0 * kPi);
  ++w.decision_step;
}

bool same_vehicle(const VehicleState& a, const VehicleState& b) {
  return same_bits(a.position_m.x, b.position_m.x) && same_bits(a.position_m.y, b.position_m.y) &&
         same_bits(a.heading_rad, b.heading_rad) &&
         same_bits(a.ground_velocity_mps.x, b.ground_velocity_mps.x) &&
         same_bits(a.ground_velocity_mps.y, b.ground_velocity_mps.y) &&
         same_bits(a.current_mps.x, b.current_mps.x) && same_bits(a.current_mps.y, b.current_mps.y);
}

// The broad phase of the contact tests, the batched current, the reused arcs and wrap_angle
// change no bit: crowded AUVs next to obstacles and the target, strong moving and growing
// vortices, both couplings, held and saturated commands, vehicles leaving a small arena.
TEST(WorldTest, StepWorldMatchesTheReferenceBitForBit) {
  for (CurrentCoupling coupling : {CurrentCoupling::kAdvection, CurrentCoupling::kDrag}) {
    for (bool steady : {true, false}) {
      Scenario s;
      s.arena_half_width_m = 4.0;
      s.auv.starts_m = {{0.3, 0.0}, {0.3, 0.12}, {0.42, 0.0}, {-0.2, 0.2}, {1.0, -1.0}};
      s.target.speed_mps = 0.03;
      s.obstacles = {{{1.0, 0.5}, 0.3}, {{-1.5, -1.0}, 0.6}};
      s.current.coupling = coupling;
      s.current.drag.gain_mps_per_n = 50.0;
      s.current.background_mps = {0.002, -0.001};
      s.current.vortices.push_back({{0.5, 0.5}, 0.6, 0.4, {}, 0.0});
      s.current.vortices.push_back({{-1.0, 1.0}, 0.3, -0.1, {}, 0.0});
      s.current.vortices.push_back({{2.0, -2.0}, 1.5, 1.0, {}, 0.0});
      if (!steady) {
        s.current.vortices[0].drift_mps = {-0.01, 0.003};
        s.current.vortices[2].viscosity_m2ps = 0.002;
        // An obstacle faster than the AUVs sweeps through them.
        s.obstacles.push_back({{-3.0, 0.1}, 0.4, {0.25, 0.02}});
      }
      const WorldModel model(s);
      WorldState fast, reference;
      Rng rng(5);
      int contacts = 0, exits = 0;
      for (int episode = 0; episode < 20; ++episode) {
        reset_world(model, 100 + episode, fast);
        reset_world(model, 100 + episode, reference);
        std::vector<double> rates(s.num_auvs(), 0.0);
        for (int decision = 0; decision < 60 && !fast.left_arena; ++decision) {
          for (double& rate : rates) {
            const double u = rng.uniform(0.0, 1.0);
            if (u < 0.3) continue;  // held
            rate = u < 0.5 ? s.auv.yaw_rate_max_radps : rng.uniform(-1.0, 1.0);
          }
          step_world(model, fast, rates);
          reference_step(model, reference, rates);
          ASSERT_TRUE(same_vehicle(fast.target, reference.target)) << decision;
          for (int i = 0; i < s.num_auvs(); ++i) {
            ASSERT_TRUE(same_vehicle(fast.auvs[i], reference.auvs[i])) << decision << " " << i;
            const AuvContacts& a = fast.contacts[i];
            const AuvContacts& b = reference.contacts[i];
            ASSERT_EQ(a.with_auv, b.with_auv) << decision << " " << i;
            ASSERT_EQ(a.with_obstacle, b.with_obstacle) << decision << " " << i;
            ASSERT_EQ(a.with_target, b.with_target) << decision << " " << i;
            contacts += a.any();
          }
          ASSERT_EQ(fast.left_arena, reference.left_arena) << decision;
          ASSERT_TRUE(same_bits(fast.time_s, reference.time_s));
        }
        exits += fast.left_arena;
      }
      EXPECT_GT(contacts, 50);  // the cases that matter did occur
      EXPECT_GT(exits, 5);
    }
  }
}

}  // namespace
}  // namespace auvtrack
