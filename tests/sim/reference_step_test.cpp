// A plain reference implementation of one decision of the world, written from the model's
// equations (docs/model.md) rather than from step_world()'s code: no broad phase, no batched
// current, no cached arcs, no rotation recurrence, the Lamb–Oseen field evaluated from the
// vortex list at every use. step_world() is checked against it from many random states.
//
// Exact equality is impossible in general, because the fast path reassociates arithmetic:
// its mid-step direction is rotated by ωΔt from step to step instead of recomputed from the
// heading, its chord is v·Δt·sinc(ωΔt/2) instead of 2(v/ω)·sin(ωΔt/2), and the drag drift
// multiplies a precomputed gain. Each costs a few ulps per physics step; the continuous
// quantities are compared to 1e-12 relative to their size or natural scale (Closeness), more
// than 40 times the largest difference seen (2.3e-14). What involves no rounding difference is
// compared bit for bit: AUV headings (φ += ωΔt with the same ωΔt), the target's too unless it
// evades (its rate then depends on positions), the clock, the decision count, the target's
// turn schedule and random stream, contacts and arena exits.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/world.h"

namespace auvtrack {
namespace {

// Eq. 3–4 summed over the vortices at time t, plus the background: each vortex moves with its
// drift (q_v(t) = q_v + t·drift) and its core grows by viscosity (r_v(t)² = r_v² + 4νt).
Vec2 lamb_oseen_velocity(const CurrentConfig& c, Vec2 q, double t) {
  Vec2 u = c.background_mps;
  for (const Vortex& v : c.vortices) {
    const double xv = v.centre_m.x + t * v.drift_mps.x;
    const double yv = v.centre_m.y + t * v.drift_mps.y;
    const double dx = q.x - xv;
    const double dy = q.y - yv;
    const double rho2 = dx * dx + dy * dy;
    if (rho2 == 0.0) continue;  // the centre of a vortex is at rest
    const double rv2 = v.core_radius_m * v.core_radius_m + 4.0 * v.viscosity_m2ps * t;
    // (1 − e^{−ρ²/r_v²}) written with expm1, which keeps it exact near the centre.
    const double core = -std::expm1(-rho2 / rv2);
    const double k = v.strength_m2ps / (2.0 * kPi) * core / rho2;
    u.x -= k * dy;  // Eq. 3
    u.y += k * dx;  // Eq. 4
  }
  return u;
}

// The ground velocity a vehicle gets from the current u: u itself (advection), or the Eq. 6–7
// drag coupling: drag force F = ½ρ C_d A ‖u‖² along û, A = π r², and a velocity σ0·F.
Vec2 current_drift(const CurrentConfig& c, Vec2 u) {
  if (c.coupling == CurrentCoupling::kAdvection) return u;
  const double speed = std::sqrt(u.x * u.x + u.y * u.y);
  if (speed == 0.0) return {0.0, 0.0};
  const DragCouplingConfig& d = c.drag;
  const double area = kPi * d.reference_radius_m * d.reference_radius_m;
  const double force = 0.5 * d.water_density_kgpm3 * d.drag_coefficient * area * speed * speed;
  return {d.gain_mps_per_n * force * u.x / speed, d.gain_mps_per_n * force * u.y / speed};
}

// The target's yaw rate for the coming physics step (the model's rule, docs/model.md).
double reference_target_yaw_rate(const Scenario& s, WorldState& w) {
  const TargetConfig& t = s.target;
  switch (t.motion) {
    case TargetMotion::kStraight:
      return 0.0;
    case TargetMotion::kRandomTurn:
      // A new rate uniform in [−max, max] every turn_interval, the first at t = 0.
      if (w.time_s >= w.target_next_turn_s) {
        w.target_yaw_rate_radps = w.rng.uniform(-t.max_turn_rate_radps, t.max_turn_rate_radps);
        w.target_next_turn_s += t.turn_interval_s;
      }
      return w.target_yaw_rate_radps;
    case TargetMotion::kEvasive: {
      // Away from the nearest AUV closer than the evasive range, without overshooting.
      const VehicleState* threat = nullptr;
      double nearest2 = t.evasive_range_m * t.evasive_range_m;
      for (const VehicleState& auv : w.auvs) {
        const double dx = auv.position_m.x - w.target.position_m.x;
        const double dy = auv.position_m.y - w.target.position_m.y;
        if (dx * dx + dy * dy < nearest2) {
          nearest2 = dx * dx + dy * dy;
          threat = &auv;
        }
      }
      if (threat == nullptr) return 0.0;
      const double away = std::atan2(w.target.position_m.y - threat->position_m.y,
                                     w.target.position_m.x - threat->position_m.x);
      const double error = std::remainder(away - w.target.heading_rad, 2.0 * kPi);
      return std::clamp(error / s.time.physics_dt_s, -t.max_turn_rate_radps, t.max_turn_rate_radps);
    }
  }
  return 0.0;
}

// One physics step of one vehicle at constant speed v and yaw rate ω: the exact arc chord
// 2(v/ω)·sin(ωΔt/2) along the mid-step heading φ + ωΔt/2, plus the drift of the current at
// the step's midpoint, predicted with the current of the previous step's midpoint.
void reference_vehicle_step(const CurrentConfig& c, double speed, double omega, double dt,
                            double t_mid, bool last, VehicleState& v) {
  const double chord = omega == 0.0 ? speed * dt : 2.0 * (speed / omega) * std::sin(omega * dt / 2);
  const double mid_heading = v.heading_rad + omega * dt / 2;
  const Vec2 own{chord * std::cos(mid_heading), chord * std::sin(mid_heading)};
  const Vec2 previous_drift = current_drift(c, v.current_mps);
  const Vec2 predicted_mid{v.position_m.x + own.x / 2 + dt / 2 * previous_drift.x,
                           v.position_m.y + own.y / 2 + dt / 2 * previous_drift.y};
  const Vec2 u_mid = lamb_oseen_velocity(c, predicted_mid, t_mid);
  const Vec2 drift = current_drift(c, u_mid);
  v.current_mps = u_mid;
  v.position_m = {v.position_m.x + own.x + dt * drift.x, v.position_m.y + own.y + dt * drift.y};
  v.heading_rad += omega * dt;
  if (last) v.ground_velocity_mps = {own.x / dt + drift.x, own.y / dt + drift.y};
}

bool outside(const Scenario& s, Vec2 p) {
  return std::abs(p.x) > s.arena_half_width_m || std::abs(p.y) > s.arena_half_width_m;
}

double distance_squared(Vec2 a, Vec2 b) {
  return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
}

// One decision: substeps_per_decision physics steps with every AUV's yaw rate held, the
// target's re-evaluated before each, then every contact and arena test; headings wrapped
// into [−π, π] at the end.
// surge: each AUV's water speed for the decision (commanded surge); empty = auv.speed_mps.
void reference_world_step(const Scenario& s, WorldState& w, const std::vector<double>& rates,
                          const std::vector<double>& surge = {}) {
  const double dt = s.time.physics_dt_s;
  const double r = s.auv.safety_radius_m;
  const std::size_t n = w.auvs.size();
  const double start_s = s.decision_dt_s() * w.decision_step;
  w.contacts.assign(n, AuvContacts{});
  w.left_arena = false;
  for (int sub = 0; sub < s.time.substeps_per_decision; ++sub) {
    const bool last = sub + 1 == s.time.substeps_per_decision;
    const double t_mid = w.time_s + dt / 2;
    const double target_rate = reference_target_yaw_rate(s, w);
    reference_vehicle_step(s.current, s.target.speed_mps, target_rate, dt, t_mid, last, w.target);
    for (std::size_t i = 0; i < n; ++i) {
      const double speed = surge.empty() ? s.auv.speed_mps : surge[i];
      reference_vehicle_step(s.current, speed, rates[i], dt, t_mid, last, w.auvs[i]);
    }
    w.time_s = start_s + dt * (sub + 1);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 q = w.auvs[i].position_m;
      for (std::size_t j = i + 1; j < n; ++j) {
        if (distance_squared(q, w.auvs[j].position_m) < (2 * r) * (2 * r)) {
          w.contacts[i].with_auv = w.contacts[j].with_auv = true;
        }
      }
      for (const Obstacle& b : s.obstacles) {
        if (distance_squared(q, b.centre_m) < (b.radius_m + r) * (b.radius_m + r)) {
          w.contacts[i].with_obstacle = true;
        }
      }
      const double reach = r + s.target.safety_radius_m;
      if (distance_squared(q, w.target.position_m) < reach * reach)
        w.contacts[i].with_target = true;
      if (outside(s, q)) w.left_arena = true;
    }
    if (outside(s, w.target.position_m)) w.left_arena = true;
  }
  for (VehicleState& v : w.auvs) v.heading_rad = std::remainder(v.heading_rad, 2.0 * kPi);
  w.target.heading_rad = std::remainder(w.target.heading_rad, 2.0 * kPi);
  ++w.decision_step;
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

constexpr double kRelativeTolerance = 1e-12;

// The largest |a − b| / (kRelativeTolerance·max(|b|, scale)) seen (≤ 1 passes), and of what.
// The scale is the quantity's natural size (1 m, the AUV speed, 1 rad): a sum of nearly
// cancelling terms (an AUV heading into the current) carries rounding errors of its terms'
// size, not of the sum's.
struct Closeness {
  double speed_scale = 0.1;
  double worst = 0.0;
  std::string worst_what = "nothing";
  void add(double a, double b, double scale, const char* what) {
    const double ratio = std::abs(a - b) / (kRelativeTolerance * std::max(std::abs(b), scale));
    if (ratio > worst) {
      worst = ratio;
      worst_what = what;
    }
  }
  void add(Vec2 a, Vec2 b, double scale, const char* what) {
    add(a.x, b.x, scale, what);
    add(a.y, b.y, scale, what);
  }
  void add(const VehicleState& a, const VehicleState& b, const char* vehicle) {
    add(a.position_m, b.position_m, 1.0, vehicle);
    add(a.ground_velocity_mps, b.ground_velocity_mps, speed_scale, "ground velocity");
    add(a.current_mps, b.current_mps, speed_scale, "current");
  }
};

struct Case {
  CurrentCoupling coupling;
  bool steady;
  TargetMotion motion;
};

Scenario scenario_of(const Case& c) {
  Scenario s;
  s.arena_half_width_m = 4.0;
  s.auv.starts_m = {{0.3, 0.0}, {0.3, 0.12}, {0.42, 0.0}, {-0.2, 0.2}, {1.0, -1.0}};
  s.target.speed_mps = 0.03;
  s.target.motion = c.motion;
  s.target.turn_interval_s = 0.35;  // several new rates within one decision
  s.target.max_turn_rate_radps = 0.8;
  s.target.evasive_range_m = 1.5;
  s.obstacles = {{{1.0, 0.5}, 0.3}, {{-1.5, -1.0}, 0.6}};
  s.current.coupling = c.coupling;
  s.current.drag.gain_mps_per_n = 50.0;
  s.current.background_mps = {0.002, -0.001};
  s.current.vortices.push_back({{0.5, 0.5}, 0.6, 0.4, {}, 0.0});
  s.current.vortices.push_back({{-1.0, 1.0}, 0.3, -0.1, {}, 0.0});
  s.current.vortices.push_back({{2.0, -2.0}, 1.5, 1.0, {}, 0.0});
  if (!c.steady) {
    s.current.vortices[0].drift_mps = {-0.01, 0.003};
    s.current.vortices[2].viscosity_m2ps = 0.002;
  }
  return s;
}

// A random state: vehicles anywhere in (and a little beyond) the arena, many of them crowded
// around the origin where the obstacles, vortex cores and contacts are; random headings,
// previous-step currents, clock and target turn schedule.
void randomize(const WorldModel& model, Rng& rng, std::uint64_t seed, WorldState& w) {
  const Scenario& s = model.scenario;
  reset_world(model, seed, w);
  auto point = [&] {
    const double spread = rng.uniform() < 0.6 ? 1.2 : 1.05 * s.arena_half_width_m;
    return Vec2{rng.uniform(-spread, spread), rng.uniform(-spread, spread)};
  };
  auto randomize_vehicle = [&](VehicleState& v) {
    v.position_m = point();
    v.heading_rad = rng.uniform(-kPi, kPi);
    v.current_mps = {rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)};
  };
  for (VehicleState& auv : w.auvs) randomize_vehicle(auv);
  randomize_vehicle(w.target);
  if (rng.uniform() < 0.3) w.target.position_m = w.auvs[0].position_m + Vec2{0.05, 0.04};
  w.decision_step = static_cast<int>(rng.uniform(0.0, 500.0));
  w.time_s = s.decision_dt_s() * w.decision_step;
  w.target_yaw_rate_radps = rng.uniform(-0.8, 0.8);
  w.target_next_turn_s = w.time_s + rng.uniform(-0.5, 1.0);
}

TEST(ReferenceStepTest, StepWorldMatchesThePlainReferenceFromRandomStates) {
  int contacts = 0, exits = 0, decisions = 0;
  for (CurrentCoupling coupling : {CurrentCoupling::kAdvection, CurrentCoupling::kDrag}) {
    for (bool steady : {true, false}) {
      for (TargetMotion motion :
           {TargetMotion::kStraight, TargetMotion::kRandomTurn, TargetMotion::kEvasive}) {
        const Scenario s = scenario_of({coupling, steady, motion});
        const WorldModel model(s);
        Rng rng(11);
        Closeness closeness{s.auv.speed_mps};
        WorldState fast;
        for (int state = 0; state < 150; ++state) {
          randomize(model, rng, 1000 + state, fast);
          std::vector<double> rates(s.num_auvs(), 0.0);
          // Several decisions from each state, so that held and saturated commands reuse the
          // arcs of the decision before, as in an episode.
          for (int decision = 0; decision < 6; ++decision) {
            for (double& rate : rates) {
              const double u = rng.uniform();
              if (u < 0.25) continue;  // held
              rate = u < 0.4    ? s.auv.yaw_rate_max_radps
                     : u < 0.5  ? s.auv.yaw_rate_min_radps
                     : u < 0.55 ? 0.0
                     : u < 0.6  ? 1e-7  // the small-angle branch of the chord
                                : rng.uniform(s.auv.yaw_rate_min_radps, s.auv.yaw_rate_max_radps);
            }
            WorldState reference = fast;
            step_world(model, fast, rates);
            reference_world_step(s, reference, rates);
            ++decisions;
            const std::string where =
                "state " + std::to_string(state) + ", decision " + std::to_string(decision);
            closeness.add(fast.target, reference.target, "target position");
            if (motion == TargetMotion::kEvasive) {
              // Its rate is computed from positions that differ in the last bits.
              closeness.add(fast.target.heading_rad, reference.target.heading_rad, 1.0,
                            "target heading");
            } else {
              ASSERT_TRUE(same_bits(fast.target.heading_rad, reference.target.heading_rad))
                  << where;
            }
            for (int i = 0; i < s.num_auvs(); ++i) {
              closeness.add(fast.auvs[i], reference.auvs[i], "AUV position");
              ASSERT_TRUE(same_bits(fast.auvs[i].heading_rad, reference.auvs[i].heading_rad))
                  << where << ", AUV " << i;
              const AuvContacts& a = fast.contacts[i];
              const AuvContacts& b = reference.contacts[i];
              ASSERT_EQ(a.with_auv, b.with_auv) << where << ", AUV " << i;
              ASSERT_EQ(a.with_obstacle, b.with_obstacle) << where << ", AUV " << i;
              ASSERT_EQ(a.with_target, b.with_target) << where << ", AUV " << i;
              contacts += a.any();
            }
            ASSERT_EQ(fast.left_arena, reference.left_arena) << where;
            exits += fast.left_arena;
            ASSERT_TRUE(same_bits(fast.time_s, reference.time_s)) << where;
            ASSERT_EQ(fast.decision_step, reference.decision_step);
            ASSERT_TRUE(same_bits(fast.target_next_turn_s, reference.target_next_turn_s)) << where;
            ASSERT_TRUE(same_bits(fast.target_yaw_rate_radps, reference.target_yaw_rate_radps))
                << where;
            ASSERT_EQ(fast.rng.state(), reference.rng.state()) << where;
          }
        }
        EXPECT_LE(closeness.worst, 1.0)
            << closeness.worst_what << ", coupling " << static_cast<int>(coupling) << ", steady "
            << steady << ", motion " << static_cast<int>(motion);
      }
    }
  }
  EXPECT_GT(contacts, 1000);  // the cases that matter did occur
  EXPECT_GT(exits, 500);
  EXPECT_EQ(decisions, 12 * 150 * 6);
}

TEST(ReferenceStepTest, CommandedSurgeMatchesThePlainReference) {
  // Each AUV at its own commanded water speed, changed or held from decision to decision, up to
  // 5× the nominal one: positions as close as with held surge, and the broad phase (bounded by
  // the fastest commanded speed) finds every contact and exit the reference finds.
  int contacts = 0, exits = 0;
  for (CurrentCoupling coupling : {CurrentCoupling::kAdvection, CurrentCoupling::kDrag}) {
    Scenario s = scenario_of({coupling, false, TargetMotion::kRandomTurn});
    s.auv.surge = SurgeControl::kCommanded;
    s.auv.surge_min_mps = 0.0;
    s.auv.surge_max_mps = 0.5;
    const WorldModel model(s);
    Rng rng(23);
    Closeness closeness{s.auv.surge_max_mps};
    WorldState fast;
    for (int state = 0; state < 150; ++state) {
      randomize(model, rng, 5000 + state, fast);
      std::vector<double> rates(s.num_auvs(), 0.0), surge(s.num_auvs(), s.auv.speed_mps);
      for (int decision = 0; decision < 6; ++decision) {
        for (int i = 0; i < s.num_auvs(); ++i) {
          if (rng.uniform() < 0.5) rates[i] = rng.uniform(-1.0, 1.0);
          const double u = rng.uniform();
          if (u < 0.3) continue;  // held
          surge[i] = u < 0.4 ? s.auv.surge_max_mps : u < 0.5 ? 0.0 : rng.uniform(0.0, 0.5);
        }
        WorldState reference = fast;
        step_world(model, fast, rates, surge);
        reference_world_step(s, reference, rates, surge);
        const std::string where =
            "state " + std::to_string(state) + ", decision " + std::to_string(decision);
        closeness.add(fast.target, reference.target, "target position");
        for (int i = 0; i < s.num_auvs(); ++i) {
          closeness.add(fast.auvs[i], reference.auvs[i], "AUV position");
          ASSERT_TRUE(same_bits(fast.auvs[i].heading_rad, reference.auvs[i].heading_rad)) << where;
          ASSERT_EQ(fast.contacts[i].with_auv, reference.contacts[i].with_auv) << where;
          ASSERT_EQ(fast.contacts[i].with_obstacle, reference.contacts[i].with_obstacle) << where;
          ASSERT_EQ(fast.contacts[i].with_target, reference.contacts[i].with_target) << where;
          contacts += fast.contacts[i].any();
        }
        ASSERT_EQ(fast.left_arena, reference.left_arena) << where;
        exits += fast.left_arena;
      }
    }
    EXPECT_LE(closeness.worst, 1.0)
        << closeness.worst_what << ", coupling " << static_cast<int>(coupling);
  }
  EXPECT_GT(contacts, 200);
  EXPECT_GT(exits, 100);
}

TEST(ReferenceStepTest, StepWorldRefusesWrongCommandCounts) {
  const Scenario s = scenario_of({CurrentCoupling::kAdvection, true, TargetMotion::kStraight});
  const WorldModel model(s);
  WorldState w;
  reset_world(model, 1, w);
  const std::vector<double> rates(s.num_auvs(), 0.0), short_rates(2, 0.0), surge(3, 0.1);
  EXPECT_THROW(step_world(model, w, short_rates), std::invalid_argument);
  EXPECT_THROW(step_world(model, w, rates, surge), std::invalid_argument);
}

}  // namespace
}  // namespace auvtrack
