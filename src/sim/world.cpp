#include "sim/world.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <variant>

namespace auvtrack {

WorldModel::WorldModel(Scenario s) : scenario(std::move(s)), current(scenario) {}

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
  state.arcs_started = false;
  std::visit([](auto& models) { models.clear(); }, state.auv_models);
}

namespace {

// One physics step of one vehicle in two halves around the current evaluation, shared by
// advance_vehicle() and step_world() so that both compute the same numbers.
// First half: the own displacement (the arc's chord) and the step's midpoint, predicted
// with the previous step's current.
struct StepStart {
  Vec2 own_displacement;
  Vec2 predicted_mid;
};

inline StepStart start_step(const CurrentField& field, double dt_s, Vec2 own_displacement,
                            const VehicleState& v) {
  return {own_displacement,
          v.position_m + 0.5 * own_displacement + (0.5 * dt_s) * field.drift(v.current_mps)};
}

// Second half: moves the vehicle with the current sampled at the midpoint; the caller then lets
// the vehicle's model advance its own state (heading, arc). The ground velocity is only
// observed after the last step of a decision, so step_world() asks for it there alone.
inline void finish_step(const CurrentField& field, double dt_s, const StepStart& start,
                        Vec2 current_mid, bool set_ground_velocity, VehicleState& v) {
  v.current_mps = current_mid;
  const Vec2 drift = field.drift(current_mid);
  v.position_m += start.own_displacement + dt_s * drift;
  if (set_ground_velocity) v.ground_velocity_mps = (1.0 / dt_s) * start.own_displacement + drift;
}

}  // namespace

void advance_vehicle(const CurrentField& field, const CurrentField::Snapshot& current_mid,
                     double dt_s, ArcStepper& arc, VehicleState& v) {
  const StepStart start = start_step(field, dt_s, arc.displacement(), v);
  finish_step(field, dt_s, start, current_mid.velocity(start.predicted_mid), true, v);
  arc.advance(v.heading_rad);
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

// Broad phase, once per decision: keeps only the contact and arena tests that some physics
// step of the decision could fail. A vehicle moves at most its own speed plus the largest
// drift per unit time (CurrentField::max_drift_mps), so over the decision it stays within
// reach = decision time × (speed + max drift) of where it started; a test whose distance at
// the start exceeds the contact distance plus both reaches cannot fail in any step, and
// skipping it leaves the result unchanged. A moving obstacle's centre moves |velocity| ×
// decision time, which adds to the AUV's reach. The slack covers rounding: 1e-6 relative (the
// bound and the distances are computed to ~1e-15) plus far more than the positions' rounding
// over the decision (~1e-16 of their magnitude per step).
void plan_contact_checks(const WorldModel& model, WorldState& state) {
  const Scenario& s = model.scenario;
  const int n = static_cast<int>(state.auvs.size());
  const int steps = s.time.substeps_per_decision;
  const double duration = steps * s.time.physics_dt_s;
  const double drift = model.current.max_drift_mps();
  // Only the kinematic model's water speed is bounded in advance (by the fastest it is asked
  // for); a dynamic model's varies (a turning BlueROV2 slips sideways), so its AUVs keep every
  // test (a handful per physics step).
  const double auv_speed = s.auv.model == VehicleModel::kKinematic
                               ? s.auv.max_commanded_speed_mps()
                               : std::numeric_limits<double>::infinity();
  const double auv_reach = duration * (auv_speed + drift);
  const double target_reach = duration * (std::abs(s.target.speed_mps) + drift);
  double extent =
      std::max(std::abs(state.target.position_m.x), std::abs(state.target.position_m.y));
  for (const VehicleState& auv : state.auvs) {
    extent = std::max({extent, std::abs(auv.position_m.x), std::abs(auv.position_m.y)});
  }
  for (const Obstacle& o : s.obstacles) {
    if (o.velocity_mps.x == 0.0 && o.velocity_mps.y == 0.0) continue;  // a fixed centre is exact
    const Vec2 centre = o.centre_at(state.time_s);
    extent = std::max({extent, std::abs(centre.x), std::abs(centre.y)});
  }
  double rounding = 1e-12 * steps * (1.0 + extent + auv_reach + target_reach);
  if (!(rounding < std::numeric_limits<double>::infinity())) {
    rounding = std::numeric_limits<double>::infinity();  // no bound (or NaN): test everything
  }
  // Could two points that start `distance` apart and move up to `reach` in all come closer
  // than `contact`? (The squares compare the same way as the distances; both are ≥ 0.)
  auto possible = [rounding](double distance_squared, double contact, double reach) {
    const double limit = (contact + reach) * (1.0 + 1e-6) + rounding;
    return distance_squared < limit * limit;
  };

  const double r = s.auv.safety_radius_m;
  state.contact_checks.clear();
  state.arena_checks.clear();
  for (int i = 0; i < n; ++i) {
    const Vec2 p = state.auvs[i].position_m;
    for (int j = i + 1; j < n; ++j) {
      if (possible(norm_squared(p - state.auvs[j].position_m), 2.0 * r, 2.0 * auv_reach)) {
        state.contact_checks.push_back({ContactCheck::Kind::kAuv, i, j, 4.0 * r * r});
      }
    }
    for (int b = 0; b < static_cast<int>(s.obstacles.size()); ++b) {
      const Obstacle& o = s.obstacles[b];
      const double reach = o.radius_m + r;
      // A moving obstacle closes in by up to |velocity|·duration as well.
      const double relative_reach = auv_reach + duration * norm(o.velocity_mps);
      if (possible(norm_squared(p - o.centre_at(state.time_s)), reach, relative_reach)) {
        state.contact_checks.push_back({ContactCheck::Kind::kObstacle, i, b, reach * reach});
      }
    }
    if (const GriddedCurrent* grid = model.current.grid()) {
      const std::vector<Vec2>& land = grid->land_nodes();
      const double land_reach = grid->land_radius_m() + r;
      for (int b = 0; b < static_cast<int>(land.size()); ++b) {
        if (possible(norm_squared(p - land[b]), land_reach, auv_reach)) {
          state.contact_checks.push_back(
              {ContactCheck::Kind::kLand, i, b, land_reach * land_reach});
        }
      }
    }
    const double reach = r + s.target.safety_radius_m;
    if (possible(norm_squared(p - state.target.position_m), reach, auv_reach + target_reach)) {
      state.contact_checks.push_back({ContactCheck::Kind::kTarget, i, 0, reach * reach});
    }
  }
  // |x| > h in some step needs |x| > h − reach at the start.
  auto may_leave = [&](Vec2 p, double reach) {
    const double limit = s.arena_half_width_m - reach * (1.0 + 1e-6) - rounding;
    return std::abs(p.x) >= limit || std::abs(p.y) >= limit;
  };
  for (int i = 0; i < n; ++i) {
    if (may_leave(state.auvs[i].position_m, auv_reach)) state.arena_checks.push_back(i);
  }
  if (may_leave(state.target.position_m, target_reach)) state.arena_checks.push_back(-1);
}

// The narrow phase, after every physics step: the tests the broad phase kept.
void record_contacts(const WorldModel& model, WorldState& state) {
  const Scenario& s = model.scenario;
  for (const ContactCheck& c : state.contact_checks) {
    const Vec2 p = state.auvs[c.auv].position_m;
    switch (c.kind) {
      case ContactCheck::Kind::kAuv:
        if (norm_squared(p - state.auvs[c.other].position_m) < c.reach_squared_m2) {
          state.contacts[c.auv].with_auv = true;
          state.contacts[c.other].with_auv = true;
        }
        break;
      case ContactCheck::Kind::kObstacle:
        // Positions and obstacle centres at the end of the step (state.time_s).
        if (norm_squared(p - s.obstacles[c.other].centre_at(state.time_s)) < c.reach_squared_m2) {
          state.contacts[c.auv].with_obstacle = true;
        }
        break;
      case ContactCheck::Kind::kLand:
        if (norm_squared(p - model.current.grid()->land_nodes()[c.other]) < c.reach_squared_m2) {
          state.contacts[c.auv].with_obstacle = true;
        }
        break;
      case ContactCheck::Kind::kTarget:
        if (norm_squared(p - state.target.position_m) < c.reach_squared_m2) {
          state.contacts[c.auv].with_target = true;
        }
        break;
    }
  }
  for (int i : state.arena_checks) {
    const Vec2 p = i < 0 ? state.target.position_m : state.auvs[i].position_m;
    if (outside_arena(s, p)) state.left_arena = true;
  }
}

}  // namespace

double wrap_angle(double heading_rad) {
  // remainder(φ, 2π) = φ − n·2π with n the integer nearest φ/2π (exact quotient, ties to
  // even). For |φ| ≤ π, n = 0 and the result is φ; for π < |φ| < 3π, n = ±1 and φ ∓ 2π is
  // computed exactly (Sterbenz: 2π/2 ≤ |φ| ≤ 2·2π). Here 2π is the double 2·kPi, so its half
  // is kPi exactly. After one decision a heading is usually in one of these two ranges.
  constexpr double kTwoPi = 2.0 * kPi;
  const double a = std::abs(heading_rad);
  if (a <= kPi) return heading_rad;
  if (a < 3.0 * kPi) return heading_rad > 0.0 ? heading_rad - kTwoPi : heading_rad + kTwoPi;
  return std::remainder(heading_rad, kTwoPi);
}

namespace {

// One decision with the AUVs moved by vehicle model M (sim/vehicle_model.h); the target is
// always kinematic.
template <VehicleModelType M>
void step_world_with(const WorldModel& model, WorldState& state,
                     std::span<const double> yaw_rates_radps, std::span<const double> surge_mps) {
  const Scenario& s = model.scenario;
  const CurrentField& field = model.current;
  const double dt = s.time.physics_dt_s;
  state.contacts.assign(state.auvs.size(), AuvContacts{});
  state.left_arena = false;
  const std::size_t n = state.auvs.size();
  using States = std::vector<typename M::State>;
  if (!std::holds_alternative<States>(state.auv_models)) {
    state.auv_models.template emplace<States>();
    state.arcs_started = false;
  }
  States& auv_states = std::get<States>(state.auv_models);
  auv_states.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double surge = surge_mps.empty() ? s.auv.speed_mps : surge_mps[i];
    M::start_decision(s, static_cast<int>(i), yaw_rates_radps[i], surge, dt, state.arcs_started,
                      state.auvs[i], auv_states[i]);
  }
  state.target_arc.start(state.target.heading_rad, s.target.speed_mps, target_yaw_rate(s, state),
                         dt, state.arcs_started);
  state.arcs_started = true;
  plan_contact_checks(model, state);
  const double decision_start_s = s.decision_dt_s() * state.decision_step;
  const bool steady = field.is_steady();
  if (steady) field.update(state.current, decision_start_s);
  const int steps = s.time.substeps_per_decision;
  for (int sub = 0; sub < steps; ++sub) {
    if (sub > 0 && s.target.motion != TargetMotion::kStraight) {
      const double rate = target_yaw_rate(s, state);
      if (rate != state.target_arc.yaw_rate_radps) {
        state.target_arc = ArcStepper(state.target.heading_rad, s.target.speed_mps, rate, dt);
      }
    }
    if (!steady) field.update(state.current, state.time_s + 0.5 * dt);
    // A model that steps all its vehicles at once (SIMD lanes) does so first: the own
    // displacement does not depend on where the vehicle is.
    constexpr bool kBatched = requires(std::span<typename M::State> states, std::span<Vec2> out) {
      M::own_displacements(states, out);
    };
    if constexpr (kBatched) {
      state.own_displacements.resize(n);
      M::own_displacements(std::span<typename M::State>(auv_states), state.own_displacements);
    }
    auto own_of = [&](std::size_t auv) {
      if constexpr (kBatched) {
        return state.own_displacements[auv];
      } else {
        return M::own_displacement(auv_states[auv]);
      }
    };
    // The vehicles two by two (the target first, then the AUVs), each pair's midpoint
    // currents in one vectorized evaluation; a last odd vehicle is paired with itself.
    const bool last = sub + 1 == steps;
    for (std::size_t k = 0; k <= n; k += 2) {
      VehicleState& a = k == 0 ? state.target : state.auvs[k - 1];
      const bool pair = k + 1 <= n;
      VehicleState& b = pair ? state.auvs[k] : a;
      const Vec2 own_a = k == 0 ? state.target_arc.displacement() : own_of(k - 1);
      const Vec2 own_b = pair ? own_of(k) : own_a;
      const StepStart start_a = start_step(field, dt, own_a, a);
      const StepStart start_b = start_step(field, dt, own_b, b);
      Vec2 current_a, current_b;
      state.current.velocity_pair(start_a.predicted_mid, start_b.predicted_mid, current_a,
                                  current_b);
      finish_step(field, dt, start_a, current_a, last, a);
      if (k == 0) {
        state.target_arc.advance(a.heading_rad);
      } else {
        M::finish_step(auv_states[k - 1], a);
      }
      if (pair) {
        finish_step(field, dt, start_b, current_b, last, b);
        M::finish_step(auv_states[k], b);
      }
    }
    state.time_s = decision_start_s + dt * (sub + 1);  // no accumulated rounding
    record_contacts(model, state);
  }
  for (VehicleState& v : state.auvs) v.heading_rad = wrap_angle(v.heading_rad);
  state.target.heading_rad = wrap_angle(state.target.heading_rad);
  ++state.decision_step;
}

}  // namespace

void step_world(const WorldModel& model, WorldState& state, std::span<const double> yaw_rates_radps,
                std::span<const double> surge_mps) {
  if (yaw_rates_radps.size() != state.auvs.size() ||
      (!surge_mps.empty() && surge_mps.size() != state.auvs.size())) {
    throw std::invalid_argument(
        fmt::format("step_world: {} yaw rates and {} surge speeds for {} AUVs",
                    yaw_rates_radps.size(), surge_mps.size(), state.auvs.size()));
  }
  switch (model.scenario.auv.model) {
    case VehicleModel::kKinematic:
      return step_world_with<KinematicVehicle>(model, state, yaw_rates_radps, surge_mps);
    case VehicleModel::kFossen3Dof:
      return step_world_with<FossenVehicle>(model, state, yaw_rates_radps, surge_mps);
  }
  throw std::invalid_argument("step_world: unknown vehicle model");
}

}  // namespace auvtrack
