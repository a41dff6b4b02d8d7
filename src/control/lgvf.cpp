#include "control/lgvf.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace auvtrack {
namespace lgvf {

Vec2 guidance_field(Vec2 relative_m, double radius_m, double direction) {
  return lyapunov_guidance_field(relative_m, radius_m, direction);
}

std::optional<double> speed_along(Vec2 base, Vec2 dir, double speed) {
  // |base + α·dir|² = speed² with |dir| = 1: α² + 2pα + q = 0.
  const double p = dot(base, dir);
  const double q = norm_squared(base) - speed * speed;
  const double disc = p * p - q;
  if (disc < 0.0) return std::nullopt;
  const double root = -p + std::sqrt(disc);
  if (root < 0.0) return std::nullopt;
  return root;
}

std::optional<Vec2> exact_water_velocity(Vec2 drift, Vec2 dir, double speed) {
  const std::optional<double> sigma = speed_along(-1.0 * drift, dir, speed);
  if (!sigma) return std::nullopt;
  return *sigma * dir - drift;
}

Vec2 water_velocity_toward(Vec2 drift, Vec2 dir, double speed) {
  if (const std::optional<Vec2> exact = exact_water_velocity(drift, dir, speed)) return *exact;
  const double along = dot(drift, dir);
  if (speed + along <= 0.0) return speed * dir;  // no heading makes way along dir
  // Here |e| > speed (else a solution would exist) and e⊥ > 0 (with e⊥ = 0 and
  // speed + e∥ > 0, σ = speed + e∥ solves it).
  const Vec2 across = drift - along * dir;
  const double e_perp = norm(across);
  const Vec2 n = (1.0 / e_perp) * across;
  const double e = norm(drift);
  const double angle = std::atan2(e_perp, along) - std::asin(speed / e);
  const Vec2 ground =
      std::sqrt(e * e - speed * speed) * (std::cos(angle) * dir + std::sin(angle) * n);
  return ground - drift;
}

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [−π, π]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace lgvf

namespace {

double positive_mod_2pi(double a) {
  double m = std::fmod(a, 2.0 * kPi);
  if (m < 0.0) m += 2.0 * kPi;
  return m >= 2.0 * kPi ? 0.0 : m;
}

}  // namespace

LgvfPolicy::LgvfPolicy(const Scenario& scenario, LgvfGains gains) : gains_(gains) {
  if (gains_.orbit_direction != 1.0 && gains_.orbit_direction != -1.0) {
    throw std::invalid_argument(
        fmt::format("lgvf: orbit_direction must be +1 or -1 (got {})", gains_.orbit_direction));
  }
  const auto require_non_negative = [](double value, const char* name) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(
          fmt::format("lgvf: {} must be finite and >= 0 (got {})", name, value));
    }
  };
  require_non_negative(gains_.spread_gain_m_per_rad, "spread_gain_m_per_rad");
  require_non_negative(gains_.radius_modulation_m, "radius_modulation_m");
  require_non_negative(gains_.band_margin_m, "band_margin_m");
  require_non_negative(gains_.approach_widening, "approach_widening");
  if (gains_.approach_widening >= 1.0) {
    throw std::invalid_argument("lgvf: approach_widening must be < 1");
  }
  require_non_negative(gains_.obstacle_influence_m, "obstacle_influence_m");
  require_non_negative(gains_.obstacle_margin_m, "obstacle_margin_m");
  require_non_negative(gains_.obstacle_push, "obstacle_push");
  require_non_negative(gains_.auv_repulsion_distance_m, "auv_repulsion_distance_m");
  require_non_negative(gains_.auv_repulsion_gain, "auv_repulsion_gain");
  require_non_negative(gains_.wall_influence_m, "wall_influence_m");
  require_non_negative(gains_.wall_margin_m, "wall_margin_m");
  require_non_negative(gains_.wall_reverse_distance_m, "wall_reverse_distance_m");
  if (!std::isfinite(gains_.heading_feedforward)) {
    throw std::invalid_argument("lgvf: heading_feedforward must be finite");
  }
  if (!std::isfinite(gains_.heading_gain_per_s)) {
    throw std::invalid_argument("lgvf: heading_gain_per_s must be finite");
  }
  if (!std::isfinite(gains_.wall_lane_offset_m)) {
    throw std::invalid_argument("lgvf: wall_lane_offset_m must be finite");
  }
  read_scenario(scenario);
}

void LgvfPolicy::read_scenario(const Scenario& scenario) {
  standoff_ = scenario.reward.standoff_radius_m;
  band_outer_ = scenario.success.band_outer_m;
  heading_gain_ =
      gains_.heading_gain_per_s > 0.0 ? gains_.heading_gain_per_s : 1.0 / scenario.decision_dt_s();
  radius_low_ = std::max(standoff_ - gains_.radius_modulation_m,
                         scenario.success.band_inner_m + gains_.band_margin_m);
  radius_high_ = std::min(standoff_ + gains_.radius_modulation_m,
                          scenario.success.band_outer_m - gains_.band_margin_m);
  if (radius_low_ > standoff_ || radius_high_ < standoff_) {
    // r0 outside the (shrunk) band: no room for modulation inside it.
    radius_low_ = radius_high_ = standoff_;
  }
  lane_offset_ = gains_.wall_lane_offset_m > 0.0
                     ? gains_.wall_lane_offset_m
                     : scenario.auv.speed_mps / std::max(std::abs(scenario.auv.yaw_rate_min_radps),
                                                         std::abs(scenario.auv.yaw_rate_max_radps));
}

void LgvfPolicy::reset(const TrackingEnv& env, std::uint64_t) {
  // The episode's instance: a distribution may draw r0, the band, the speed or the yaw limits.
  read_scenario(env.scenario());
  radii_.clear();
  resize(env.num_agents());
}

void LgvfPolicy::compute_radii(const WorldState& w, Vec2 target_m, bool lanes) {
  const int n = static_cast<int>(w.auvs.size());
  if (lanes) {
    radii_.assign(n, std::clamp(standoff_ + direction_ * lane_offset_, radius_low_, radius_high_));
    return;
  }
  radii_.assign(n, standoff_);
  if (n < 2) return;
  const double s = direction_;
  phase_.resize(n);
  order_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Vec2 rel = w.auvs[i].position_m - target_m;
    // Phase measured along the orbit direction, in [0, 2π).
    phase_[i] = positive_mod_2pi(s * std::atan2(rel.y, rel.x));
  }
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return phase_[a] < phase_[b] || (phase_[a] == phase_[b] && a < b);
  });
  // gap_ahead of the k-th AUV in order; the gaps are ≥ 0 and add up to 2π.
  const auto gap_ahead = [&](int k) {
    const int i = order_[k];
    const int j = order_[(k + 1) % n];
    return k + 1 < n ? phase_[j] - phase_[i] : phase_[j] + 2.0 * kPi - phase_[i];
  };
  for (int k = 0; k < n; ++k) {
    const double ahead = gap_ahead(k);
    const double behind = gap_ahead((k + n - 1) % n);
    const double r = standoff_ - gains_.spread_gain_m_per_rad * 0.5 * (ahead - behind);
    // Outside the band the interval widens (never below r0/2): the spread starts on the
    // approach, where it is free (success counts from first contact).
    const int i = order_[k];
    const double outside = std::max(0.0, norm(w.auvs[i].position_m - target_m) - band_outer_);
    const double widen = gains_.approach_widening * outside;
    radii_[i] = std::clamp(r, std::max(0.5 * standoff_, radius_low_ - widen), radius_high_ + widen);
  }
}

namespace {

// The LGVF part of the command at one target-relative position.
struct FieldCommand {
  Vec2 field;              // unit field f
  Vec2 water;              // w, the AUV's own velocity [m/s]
  Vec2 relative_velocity;  // g − v_T [m/s]
  bool outrun = false;     // no non-negative α: w = v·f
};

// `best_effort`: lgvf-current's fallback (lgvf::water_velocity_toward) instead of w = v·f.
FieldCommand field_command(Vec2 relative_m, double radius_m, double direction, Vec2 b, double speed,
                           bool best_effort) {
  FieldCommand cmd;
  cmd.field = lgvf::guidance_field(relative_m, radius_m, direction);
  if (const std::optional<double> alpha = lgvf::speed_along(b, cmd.field, speed)) {
    cmd.water = b + *alpha * cmd.field;
  } else {
    // In the target's frame the drift is c − v_T = −b.
    cmd.water =
        best_effort ? lgvf::water_velocity_toward(-1.0 * b, cmd.field, speed) : speed * cmd.field;
    cmd.outrun = true;
  }
  cmd.relative_velocity = cmd.water - b;  // w + c − v_T
  return cmd;
}

double heading_of(Vec2 a) { return std::atan2(a.y, a.x); }

}  // namespace

bool LgvfPolicy::target_near_wall(Vec2 target_m, double half_width) const {
  if (gains_.wall_reverse_distance_m <= 0.0) return false;
  const double reach = standoff_ + kOrbitNeighbourhoodM + gains_.wall_reverse_distance_m;
  for (const ArenaEdge& edge : arena_edges(half_width, target_m)) {
    if (edge.clearance_m < reach) return true;
  }
  return false;
}

void LgvfPolicy::act(const TrackingEnv& env, std::span<double> yaw_rates_radps) {
  const WorldState& w = env.sensed_world();
  const CurrentField& field = env.model().current;
  // The field at the decision's start and midpoint (lgvf-current's prediction, a): one
  // snapshot each, evaluated at every AUV.
  const double now = w.time_s;
  const CurrentField::Snapshot snapshot = field.at(now);
  const CurrentField::Snapshot midpoint = gains_.current_aware
                                              ? field.at(now + 0.5 * env.scenario().decision_dt_s())
                                              : CurrentField::Snapshot{};
  GuidanceInputs in;
  in.scenario = &env.scenario();
  in.world = &w;
  // The target as the team knows it (the truth with perfect sensing, docs/model.md#sensing).
  in.target_m = env.target_estimate().position_m;
  in.target_velocity_mps = env.target_estimate().velocity_mps;
  in.land = field.grid();
  in.drift = [&](int, Vec2 q, double t) {
    return field.drift(t == now ? snapshot.velocity(q) : midpoint.velocity(q));
  };
  act_on(in, yaw_rates_radps);
}

// A new team size (or a reset) starts from a clean state.
void LgvfPolicy::resize(int n) {
  if (static_cast<int>(radii_.size()) == n) return;
  direction_ = gains_.orbit_direction;
  reversals_ = 0;
  radii_.assign(n, standoff_);
  water_velocity_.assign(n, Vec2{});
  current_.assign(n, Vec2{});
  desired_heading_.assign(n, 0.0);
  outrun_.assign(n, 0);
  phase_.assign(n, 0.0);
  order_.assign(n, 0);
}

void LgvfPolicy::act_on(const GuidanceInputs& in, std::span<double> yaw_rates_radps) {
  const WorldState& w = *in.world;
  const Vec2 target_m = in.target_m;
  const Scenario& sc = *in.scenario;
  const int n = static_cast<int>(w.auvs.size());
  resize(n);

  // Team orbit reversal at the arena edge.
  const double h = sc.arena_half_width_m;
  const double direction = orbit_direction_at_edge(w.auvs, target_m, h, standoff_,
                                                   gains_.wall_reverse_distance_m, direction_);
  if (direction != direction_) {
    direction_ = direction;
    ++reversals_;
  }
  compute_radii(w, target_m, target_near_wall(target_m, h));

  const double v = sc.auv.speed_mps;
  const double s = direction_;
  const double dt = sc.decision_dt_s();
  const bool aware = gains_.current_aware;
  const Vec2 target_velocity = in.target_velocity_mps;
  const double auv_contact = 2.0 * sc.auv.safety_radius_m;

  for (int i = 0; i < n; ++i) {
    const VehicleState& auv = w.auvs[i];
    const Vec2 q = auv.position_m;
    const Vec2 rel = q - target_m;
    Vec2 c = in.drift(i, q, w.time_s);
    if (aware) {
      // lgvf-current: the current at the decision's midpoint (a).
      const FieldCommand now = field_command(rel, radii_[i], s, target_velocity - c, v, true);
      c = in.drift(i, q + (0.5 * dt) * (now.water + c), w.time_s + 0.5 * dt);
    }

    // 1–2. The field and g = v_T + α·f with |g − c| = v; b = v_T − c.
    const Vec2 b = target_velocity - c;
    const FieldCommand cmd = field_command(rel, radii_[i], s, b, v, aware);
    Vec2 water = cmd.water;
    bool outrun = cmd.outrun;

    // 3. Avoidance, on the ground direction.
    Vec2 d = normalized_or(water + c, cmd.field);
    const SurfaceAvoidance avoidance{.obstacle_influence_m = gains_.obstacle_influence_m,
                                     .obstacle_margin_m = gains_.obstacle_margin_m,
                                     .edge_influence_m = gains_.wall_influence_m,
                                     .edge_margin_m = gains_.wall_margin_m,
                                     .push = gains_.obstacle_push};
    bool modified = bend_around_obstacles_and_edges(avoidance, sc.obstacles, w.time_s, in.land,
                                                    sc.auv.safety_radius_m, h, q, s, d);
    if (gains_.auv_repulsion_gain > 0.0) {
      modified |= repel_from_auvs(w.auvs, i, auv_contact, gains_.auv_repulsion_distance_m,
                                  gains_.auv_repulsion_gain, d);
    }
    if (modified) {
      // Ground speed σ along d with |σ·d − c| = v.
      if (const std::optional<Vec2> exact = lgvf::exact_water_velocity(c, d, v)) {
        water = *exact;
      } else {
        water = aware ? lgvf::water_velocity_toward(c, d, v) : v * d;
        outrun = true;
      }
    }

    // 4. Heading control with the feed-forward of the field's rotation over the decision
    // (midpoint prediction of the relative motion, current and v_T held).
    double feedforward = 0.0;
    if (gains_.heading_feedforward != 0.0) {
      const Vec2 mid = rel + (0.5 * dt) * cmd.relative_velocity;
      const FieldCommand at_mid = field_command(mid, radii_[i], s, b, v, aware);
      const FieldCommand at_end =
          field_command(rel + dt * at_mid.relative_velocity, radii_[i], s, b, v, aware);
      feedforward = gains_.heading_feedforward *
                    lgvf::wrap_angle(heading_of(at_end.water) - heading_of(cmd.water)) / dt;
    }
    const double psi = heading_of(water);
    double error = lgvf::wrap_angle(psi - auv.heading_rad);
    if (std::abs(error) > kPi - kUturnWindowRad) {
      // A U-turn (e.g. a reversal) moves the AUV 2·v/ω sideways: turn toward r_i's side.
      const double r = norm(rel);
      const Vec2 left{-std::sin(auv.heading_rad), std::cos(auv.heading_rad)};
      const bool left_is_out = dot(left, rel) > 0.0;
      const bool turn_left = (r < radii_[i]) == left_is_out;
      error = turn_left ? std::abs(error) : -std::abs(error);
    }
    const double omega = heading_gain_ * error + feedforward;
    yaw_rates_radps[i] = std::clamp(omega, sc.auv.yaw_rate_min_radps, sc.auv.yaw_rate_max_radps);
    water_velocity_[i] = water;
    current_[i] = c;
    desired_heading_[i] = psi;
    outrun_[i] = outrun ? 1 : 0;
  }
}

}  // namespace auvtrack
