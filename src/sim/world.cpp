#include "sim/world.h"

#include <algorithm>
#include <cmath>

namespace auvtrack {

WorldModel::WorldModel(Scenario s) : scenario(std::move(s)), current(scenario.current) {}

void reset_world(const WorldModel& model, std::uint64_t seed, WorldState& state) {
  const Scenario& s = model.scenario;
  state.time_s = 0.0;
  state.decision_step = 0;
  state.rng.reseed(seed);
  state.current = model.current.at(0.0);

  state.auvs.resize(s.auv.starts_m.size());
  for (std::size_t i = 0; i < state.auvs.size(); ++i) {
    VehicleState& auv = state.auvs[i];
    auv.position_m = s.auv.starts_m[i];
    auv.heading_rad = state.rng.uniform(s.auv.heading_min_rad, s.auv.heading_max_rad);
    auv.current_mps = state.current.velocity(auv.position_m);
    const Vec2 own{s.auv.speed_mps * std::cos(auv.heading_rad),
                   s.auv.speed_mps * std::sin(auv.heading_rad)};
    auv.ground_velocity_mps = own + model.current.drift(auv.current_mps);
  }
  VehicleState& target = state.target;
  target.position_m = s.target.start_m;
  target.heading_rad = s.target.heading_rad;
  target.current_mps = state.current.velocity(target.position_m);
  target.ground_velocity_mps = Vec2{s.target.speed_mps * std::cos(target.heading_rad),
                                    s.target.speed_mps * std::sin(target.heading_rad)} +
                               model.current.drift(target.current_mps);
  state.target_yaw_rate_radps = 0.0;
  state.target_next_turn_s = 0.0;
  state.contacts.assign(state.auvs.size(), AuvContacts{});
  state.left_arena = false;
}

ArcStepper::ArcStepper(double heading_rad, double speed_mps, double yaw, double dt_s)
    : yaw_rate_radps(yaw) {
  const double half_turn = 0.5 * yaw * dt_s;
  const double sinc = std::abs(half_turn) > 1e-6 ? std::sin(half_turn) / half_turn
                                                 : 1.0 - half_turn * half_turn / 6.0;
  chord_m = speed_mps * dt_s * sinc;
  turn_rad = 2.0 * half_turn;
  turn = {std::cos(turn_rad), std::sin(turn_rad)};
  mid_direction = {std::cos(heading_rad + half_turn), std::sin(heading_rad + half_turn)};
}

void advance_vehicle(const CurrentField& field, const CurrentField::Snapshot& current_mid,
                     double dt_s, ArcStepper& arc, VehicleState& v) {
  const Vec2 own_displacement = arc.chord_m * arc.mid_direction;
  // Current at the step's midpoint, predicted with the previous step's current.
  const Vec2 predicted_mid =
      v.position_m + 0.5 * own_displacement + (0.5 * dt_s) * field.drift(v.current_mps);
  v.current_mps = current_mid.velocity(predicted_mid);
  const Vec2 drift = field.drift(v.current_mps);

  v.position_m += own_displacement + dt_s * drift;
  v.heading_rad += arc.turn_rad;
  v.ground_velocity_mps = (1.0 / dt_s) * own_displacement + drift;
  arc.mid_direction = rotate(arc.mid_direction, arc.turn.x, arc.turn.y);
}

namespace {

double target_yaw_rate(const Scenario& s, WorldState& state) {
  const TargetConfig& t = s.target;
  switch (t.motion) {
    case TargetMotion::kStraight:
      return 0.0;
    case TargetMotion::kRandomTurn:
      if (state.time_s >= state.target_next_turn_s) {
        state.target_yaw_rate_radps =
            state.rng.uniform(-t.max_turn_rate_radps, t.max_turn_rate_radps);
        state.target_next_turn_s += t.turn_interval_s;
      }
      return state.target_yaw_rate_radps;
    case TargetMotion::kEvasive: {
      // Turn toward the direction pointing away from the nearest AUV within range.
      double nearest2 = t.evasive_range_m * t.evasive_range_m;
      const VehicleState* threat = nullptr;
      for (const VehicleState& auv : state.auvs) {
        const double d2 = norm_squared(auv.position_m - state.target.position_m);
        if (d2 < nearest2) {
          nearest2 = d2;
          threat = &auv;
        }
      }
      if (threat == nullptr) return 0.0;
      const Vec2 away = state.target.position_m - threat->position_m;
      const double error =
          std::remainder(std::atan2(away.y, away.x) - state.target.heading_rad, 2.0 * kPi);
      const double dt = s.time.physics_dt_s;
      // Saturated proportional turn that does not overshoot within one step.
      return std::clamp(error / dt, -t.max_turn_rate_radps, t.max_turn_rate_radps);
    }
  }
  return 0.0;
}

void record_contacts(const Scenario& s, WorldState& state) {
  const double r = s.auv.safety_radius_m;
  const std::size_t n = state.auvs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = state.auvs[i].position_m;
    AuvContacts& c = state.contacts[i];
    for (std::size_t j = i + 1; j < n; ++j) {
      if (norm_squared(p - state.auvs[j].position_m) < 4.0 * r * r) {
        c.with_auv = true;
        state.contacts[j].with_auv = true;
      }
    }
    for (const Obstacle& o : s.obstacles) {
      const double reach = o.radius_m + r;
      if (norm_squared(p - o.centre_m) < reach * reach) c.with_obstacle = true;
    }
    const double reach = r + s.target.safety_radius_m;
    if (norm_squared(p - state.target.position_m) < reach * reach) c.with_target = true;
    if (outside_arena(s, p)) state.left_arena = true;
  }
  if (outside_arena(s, state.target.position_m)) state.left_arena = true;
}

}  // namespace

void step_world(const WorldModel& model, WorldState& state,
                std::span<const double> yaw_rates_radps) {
  const Scenario& s = model.scenario;
  const double dt = s.time.physics_dt_s;
  state.contacts.assign(state.auvs.size(), AuvContacts{});
  state.left_arena = false;
  const std::size_t n = state.auvs.size();
  state.auv_arcs.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    state.auv_arcs[i] =
        ArcStepper(state.auvs[i].heading_rad, s.auv.speed_mps, yaw_rates_radps[i], dt);
  }
  state.target_arc =
      ArcStepper(state.target.heading_rad, s.target.speed_mps, target_yaw_rate(s, state), dt);
  const double decision_start_s = s.decision_dt_s() * state.decision_step;
  const bool steady = model.current.is_steady();
  if (steady) model.current.update(state.current, decision_start_s);
  for (int sub = 0; sub < s.time.substeps_per_decision; ++sub) {
    if (sub > 0 && s.target.motion != TargetMotion::kStraight) {
      const double rate = target_yaw_rate(s, state);
      if (rate != state.target_arc.yaw_rate_radps) {
        state.target_arc = ArcStepper(state.target.heading_rad, s.target.speed_mps, rate, dt);
      }
    }
    if (!steady) model.current.update(state.current, state.time_s + 0.5 * dt);
    advance_vehicle(model.current, state.current, dt, state.target_arc, state.target);
    for (std::size_t i = 0; i < n; ++i) {
      advance_vehicle(model.current, state.current, dt, state.auv_arcs[i], state.auvs[i]);
    }
    state.time_s = decision_start_s + dt * (sub + 1);  // no accumulated rounding
    record_contacts(s, state);
  }
  for (VehicleState& v : state.auvs) v.heading_rad = std::remainder(v.heading_rad, 2.0 * kPi);
  state.target.heading_rad = std::remainder(state.target.heading_rad, 2.0 * kPi);
  ++state.decision_step;
}

}  // namespace auvtrack
