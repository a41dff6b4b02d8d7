#include "sim/fossen_vehicle.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace auvtrack {

FossenVehicle::Params FossenVehicle::params(const Scenario& s, int auv, double yaw_rate_radps,
                                            double dt_s) {
  const DynamicsConfig& d = s.auv.dynamics;
  Params p;
  p.mass_surge = d.mass_kg + d.added_mass_surge_kg;
  p.mass_sway = d.mass_kg + d.added_mass_sway_kg;
  p.inertia_yaw = d.inertia_z_kgm2 + d.added_inertia_yaw_kgm2;
  p.inverse_mass_surge = 1.0 / p.mass_surge;
  p.inverse_mass_sway = 1.0 / p.mass_sway;
  p.inverse_inertia_yaw = 1.0 / p.inertia_yaw;
  p.du = d.damping_surge_linear;
  p.dv = d.damping_sway_linear;
  p.dr = d.damping_yaw_linear;
  p.duu = d.damping_surge_quadratic;
  p.dvv = d.damping_sway_quadratic;
  p.drr = d.damping_yaw_quadratic;
  // Thrusters 1 front-left (x, y), 2 front-right (x, −y), 3 rear-left (−x, y), 4 rear-right
  // (−x, −y), body axes x forward, y to port (headings count counter-clockwise); their axes at
  // ±α to the surge axis, the front pair pointing forward and the rear pair aft, so that T's
  // rows are orthogonal: T Tᵀ = diag(4c², 4s², 4a²) with a = x·sin α + y·cos α, the moment arm.
  const double c = std::cos(d.thruster_angle_rad);
  const double sn = std::sin(d.thruster_angle_rad);
  const double arm = d.thruster_x_m * sn + d.thruster_y_m * c;
  p.allocation = {{{c, c, -c, -c}, {-sn, sn, -sn, sn}, {-arm, arm, arm, -arm}}};
  const std::array<double, 3> row_norm{4.0 * c * c, 4.0 * sn * sn, 4.0 * arm * arm};
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) {
      // A layout without yaw authority (x = y = 0) allocates no moment rather than dividing by 0.
      p.pseudo_inverse[i][k] = row_norm[k] > 0.0 ? p.allocation[k][i] / row_norm[k] : 0.0;
    }
  }
  p.forward_max = d.thrust_forward_max_n;
  p.reverse_max = d.thrust_reverse_max_n;
  p.thruster_rate = 1.0 / d.thruster_time_constant_s;
  p.surge_rate = 1.0 / d.surge_time_constant_s;
  p.yaw_rate_gain = 1.0 / d.yaw_rate_time_constant_s;
  p.sway_rate = 1.0 / d.sway_time_constant_s;
  p.hold_sway = d.hold_sway;
  p.failed_thruster = d.failed_thruster_auv == auv + 1 ? d.failed_thruster - 1 : -1;
  p.surge_command_mps = s.auv.speed_mps;
  p.yaw_rate_command_radps = yaw_rate_radps;
  // The physics step in equal autopilot periods of at most autopilot_period_s (1e-9 relative
  // slack, so that 0.1 / 0.1 is 1 period and 0.5 / 0.1 is 5).
  p.dt_s = dt_s;
  p.periods = std::max(1, static_cast<int>(std::ceil(dt_s / d.autopilot_period_s * (1.0 - 1e-9))));
  p.period_s = dt_s / p.periods;
  p.steps = d.integration_steps;
  const double h = p.period_s / p.steps;
  p.step_decay = std::exp(-h * p.thruster_rate);
  p.half_step_decay = std::exp(-0.5 * h * p.thruster_rate);
  p.period_decay = std::exp(-p.period_s * p.thruster_rate);
  return p;
}

namespace {

[[gnu::always_inline]] inline std::array<double, 4> allocate_into_limits(
    const FossenVehicle::Params& p, const std::array<double, 3>& tau) {
  std::array<double, 4> f{};
  double scale = 1.0;
  for (int i = 0; i < 4; ++i) {
    f[i] = p.pseudo_inverse[i][0] * tau[0] + p.pseudo_inverse[i][1] * tau[1] +
           p.pseudo_inverse[i][2] * tau[2];
    if (f[i] > p.forward_max) scale = std::min(scale, p.forward_max / f[i]);
    if (f[i] < -p.reverse_max) scale = std::min(scale, -p.reverse_max / f[i]);
  }
  for (double& force : f) force *= scale;
  return f;
}

}  // namespace

std::array<double, 4> FossenVehicle::allocate(const Params& p, const std::array<double, 3>& tau) {
  return allocate_into_limits(p, tau);
}

namespace {

struct Forces {
  double surge, sway, yaw;  // C(ν)ν + D(ν)ν
};

[[gnu::always_inline]] inline Forces coriolis_and_damping(const FossenVehicle::Params& p, double u,
                                                          double v, double r) {
  return {-p.mass_sway * v * r + (p.du + p.duu * std::abs(u)) * u,
          p.mass_surge * u * r + (p.dv + p.dvv * std::abs(v)) * v,
          (p.mass_sway - p.mass_surge) * u * v + (p.dr + p.drr * std::abs(r)) * r};
}

}  // namespace

std::array<double, 4> FossenVehicle::command(const Params& p, const Motion& m) {
  const Forces hull = coriolis_and_damping(p, m.u, m.v, m.r);
  // The inner loop: τ_d = M a_d + C(ν)ν + D(ν)ν, the reference accelerations a_d first-order.
  const std::array<double, 3> tau_d{
      p.mass_surge * p.surge_rate * (p.surge_command_mps - m.u) + hull.surge,
      p.hold_sway ? p.mass_sway * p.sway_rate * (0.0 - m.v) + hull.sway : 0.0,
      p.inertia_yaw * p.yaw_rate_gain * (p.yaw_rate_command_radps - m.r) + hull.yaw};
  std::array<double, 4> f = allocate_into_limits(p, tau_d);
  if (p.failed_thruster >= 0) f[p.failed_thruster] = 0.0;
  return f;
}

namespace {

[[gnu::always_inline]] inline std::array<double, 3> hull_acceleration(
    const FossenVehicle::Params& p, double u, double v, double r,
    const std::array<double, 3>& tau) {
  const Forces hull = coriolis_and_damping(p, u, v, r);
  return {(tau[0] - hull.surge) * p.inverse_mass_surge, (tau[1] - hull.sway) * p.inverse_mass_sway,
          (tau[2] - hull.yaw) * p.inverse_inertia_yaw};
}

}  // namespace

std::array<double, 3> FossenVehicle::acceleration(const Params& p, double u, double v, double r,
                                                  const std::array<double, 3>& tau) {
  return hull_acceleration(p, u, v, r, tau);
}

void FossenVehicle::start(const Scenario& s, int auv, double yaw_rate_radps, double surge_mps,
                          double dt_s, double heading_rad, State& state) {
  // Everything but the command depends on the scenario and the physics step alone: derived once
  // per reset (the world empties the states) and again when a planner steps another clock.
  if (!state.initialized || state.params.dt_s != dt_s) {
    state.params = params(s, auv, yaw_rate_radps, dt_s);
  }
  state.params.yaw_rate_command_radps = yaw_rate_radps;
  state.params.surge_command_mps = surge_mps;
  Motion& m = state.motion;
  m.heading_rad = heading_rad;  // the world keeps the heading (and wraps it)
  m.heading_unit = {std::cos(heading_rad), std::sin(heading_rad)};
  if (!state.initialized) {
    const Params& p = state.params;
    m.u = s.auv.speed_mps;
    m.v = 0.0;
    m.r = 0.0;
    const Forces hull = coriolis_and_damping(p, m.u, m.v, m.r);
    m.force_n = allocate(p, {hull.surge, 0.0, 0.0});
    if (p.failed_thruster >= 0) m.force_n[p.failed_thruster] = 0.0;
    state.initialized = true;
  }
}

namespace {

// The unit vector `heading` turned by δ: (cos δ, sin δ) by their Taylor series, to δ⁶ and δ⁷
// for |δ| ≤ 0.06 (a Runge–Kutta stage's turn at the defaults: the remainder δ⁸/8! < 5·10⁻¹⁵)
// and to δ⁸ and δ⁹ for |δ| ≤ 0.25 (δ¹⁰/10! < 3·10⁻¹³), the library's otherwise.
[[gnu::always_inline]] inline Vec2 rotated_by(Vec2 heading, double delta) {
  double c, s;
  const double d2 = delta * delta;
  if (std::abs(delta) <= 0.06) {
    c = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0)));
    s = delta * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0))));
  } else if (std::abs(delta) <= 0.25) {
    c = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0))));
    s = delta * (1.0 + d2 * (-1.0 / 6.0 +
                             d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362880.0)))));
  } else {
    c = std::cos(delta);
    s = std::sin(delta);
  }
  return rotate(heading, c, s);
}

}  // namespace

Vec2 FossenVehicle::own_displacement(State& state) {
  const Params& p = state.params;
  Motion& m = state.motion;
  const double h = p.period_s / p.steps;
  Vec2 displacement{};
  auto generalised = [&](const std::array<double, 4>& f) {
    std::array<double, 3> tau{};
    for (int k = 0; k < 3; ++k) {
      tau[k] = p.allocation[k][0] * f[0] + p.allocation[k][1] * f[1] + p.allocation[k][2] * f[2] +
               p.allocation[k][3] * f[3];
    }
    return tau;
  };
  for (int period = 0; period < p.periods; ++period) {
    // The autopilot's sample: the commands held over the period. The forces approach them
    // exactly, f(t) = f_c + (f₀ − f_c)e^{−t/T_f}, and so does τ = T f (linear).
    const std::array<double, 4> target = command(p, m);
    const std::array<double, 3> tau_target = generalised(target);
    const std::array<double, 3> tau_now = generalised(m.force_n);
    std::array<double, 3> gap{};  // τ(t) − τ_c at the step's start
    for (int k = 0; k < 3; ++k) gap[k] = tau_now[k] - tau_target[k];
    auto tau_at = [&](double decay) {
      return std::array<double, 3>{tau_target[0] + decay * gap[0], tau_target[1] + decay * gap[1],
                                   tau_target[2] + decay * gap[2]};
    };
    for (int step = 0; step < p.steps; ++step) {
      // Runge–Kutta on (ψ, u, v, r) and the displacement; the stages' headings are the step's
      // rotated by their small offsets (rotated_by), and so is the next step's.
      const Vec2 h0 = m.heading_unit;
      const std::array<double, 3> tau_mid = tau_at(p.half_step_decay);
      const std::array<double, 3> tau_end = tau_at(p.step_decay);
      auto velocity = [](Vec2 heading, double u, double v) {
        return Vec2{u * heading.x - v * heading.y, u * heading.y + v * heading.x};
      };
      const std::array<double, 3> a1 = hull_acceleration(p, m.u, m.v, m.r, tau_at(1.0));
      const Vec2 w1 = velocity(h0, m.u, m.v);
      const double u2 = m.u + 0.5 * h * a1[0], v2 = m.v + 0.5 * h * a1[1],
                   r2 = m.r + 0.5 * h * a1[2];
      const Vec2 w2 = velocity(rotated_by(h0, 0.5 * h * m.r), u2, v2);
      const std::array<double, 3> a2 = hull_acceleration(p, u2, v2, r2, tau_mid);
      const double u3 = m.u + 0.5 * h * a2[0], v3 = m.v + 0.5 * h * a2[1],
                   r3 = m.r + 0.5 * h * a2[2];
      const Vec2 w3 = velocity(rotated_by(h0, 0.5 * h * r2), u3, v3);
      const std::array<double, 3> a3 = hull_acceleration(p, u3, v3, r3, tau_mid);
      const double u4 = m.u + h * a3[0], v4 = m.v + h * a3[1], r4 = m.r + h * a3[2];
      const Vec2 w4 = velocity(rotated_by(h0, h * r3), u4, v4);
      const std::array<double, 3> a4 = hull_acceleration(p, u4, v4, r4, tau_end);
      const double turn = h / 6.0 * (m.r + 2.0 * r2 + 2.0 * r3 + r4);
      m.heading_rad += turn;
      m.heading_unit = rotated_by(h0, turn);
      m.u += h / 6.0 * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0]);
      m.v += h / 6.0 * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1]);
      m.r += h / 6.0 * (a1[2] + 2.0 * a2[2] + 2.0 * a3[2] + a4[2]);
      displacement += (h / 6.0) * (w1 + 2.0 * w2 + 2.0 * w3 + w4);
      for (int k = 0; k < 3; ++k) gap[k] *= p.step_decay;
    }
    for (int i = 0; i < 4; ++i) {
      m.force_n[i] = target[i] + p.period_decay * (m.force_n[i] - target[i]);
    }
  }
  return displacement;
}

// ---------------------------------------------------------------------------------------------
// Four AUVs at a time: own_displacement() written over lanes of four doubles, operation for
// operation in the same order (no fused multiply-adds: the lanes give the scalar code's numbers
// bit for bit, which tests/sim/fossen_vehicle_test.cpp checks).

// The lane helpers are always inlined into lane_step: the ABI of 32-byte vector arguments, which
// GCC and clang warn about (GCC at the end of the file) when AVX is not the baseline, never
// applies.
#pragma GCC diagnostic ignored "-Wpsabi"  // GCC and clang
#if defined(__GNUC__) && !defined(__clang__)
#define AUVTRACK_LANE_CLONES [[gnu::target_clones("avx2", "default")]]
#else
#define AUVTRACK_LANE_CLONES  // clang: the baseline's SSE2 pairs
#endif

namespace {

using V4 = double __attribute__((vector_size(32)));
using M4 = long long __attribute__((vector_size(32)));  // lane masks (all bits set = true)

constexpr int kLanes = 4;

[[gnu::always_inline]] inline V4 splat(double x) { return V4{x, x, x, x}; }
[[gnu::always_inline]] inline V4 select(M4 mask, V4 a, V4 b) {
  return std::bit_cast<V4>((mask & std::bit_cast<M4>(a)) | (~mask & std::bit_cast<M4>(b)));
}
[[gnu::always_inline]] inline bool any(M4 mask) {
  return (mask[0] | mask[1] | mask[2] | mask[3]) != 0;
}
[[gnu::always_inline]] inline V4 absolute(V4 x) {
  constexpr long long kMagnitude = ~(1LL << 63);
  return std::bit_cast<V4>(std::bit_cast<M4>(x) &
                           M4{kMagnitude, kMagnitude, kMagnitude, kMagnitude});
}

// What differs between the lanes' Params: the commands and the failed thruster. Everything else
// comes from one scenario and physics step for every AUV of a world (own_displacements' caller)
// and is read from the group's first state.
struct LaneParams {
  const FossenVehicle::Params& shared;
  V4 surge_command, yaw_rate_command;
  std::array<M4, 4> failed;  // thruster i of the lane gives no force
};

struct LaneMotion {
  V4 heading, u, v, r, hx, hy;
  std::array<V4, 4> force;
};

struct LaneForces {
  V4 surge, sway, yaw;
};

[[gnu::always_inline]] inline LaneForces lane_coriolis_and_damping(const LaneParams& p, V4 u, V4 v,
                                                                   V4 r) {
  return {-splat(p.shared.mass_sway) * v * r +
              (splat(p.shared.du) + splat(p.shared.duu) * absolute(u)) * u,
          splat(p.shared.mass_surge) * u * r +
              (splat(p.shared.dv) + splat(p.shared.dvv) * absolute(v)) * v,
          (splat(p.shared.mass_sway) - splat(p.shared.mass_surge)) * u * v +
              (splat(p.shared.dr) + splat(p.shared.drr) * absolute(r)) * r};
}

[[gnu::always_inline]] inline std::array<V4, 3> lane_acceleration(const LaneParams& p, V4 u, V4 v,
                                                                  V4 r,
                                                                  const std::array<V4, 3>& tau) {
  const LaneForces hull = lane_coriolis_and_damping(p, u, v, r);
  return {(tau[0] - hull.surge) * splat(p.shared.inverse_mass_surge),
          (tau[1] - hull.sway) * splat(p.shared.inverse_mass_sway),
          (tau[2] - hull.yaw) * splat(p.shared.inverse_inertia_yaw)};
}

// The autopilot's thruster commands (FossenVehicle::command).
[[gnu::always_inline]] inline std::array<V4, 4> lane_command(const LaneParams& p,
                                                             const LaneMotion& m) {
  const LaneForces hull = lane_coriolis_and_damping(p, m.u, m.v, m.r);
  const std::array<V4, 3> tau{
      splat(p.shared.mass_surge) * splat(p.shared.surge_rate) * (p.surge_command - m.u) +
          hull.surge,
      p.shared.hold_sway
          ? splat(p.shared.mass_sway) * splat(p.shared.sway_rate) * (splat(0.0) - m.v) + hull.sway
          : splat(0.0),
      splat(p.shared.inertia_yaw) * splat(p.shared.yaw_rate_gain) * (p.yaw_rate_command - m.r) +
          hull.yaw};
  std::array<V4, 4> f{};
  const V4 forward_max = splat(p.shared.forward_max), reverse_max = splat(p.shared.reverse_max);
  M4 saturated{};
  for (int i = 0; i < 4; ++i) {
    f[i] = splat(p.shared.pseudo_inverse[i][0]) * tau[0] +
           splat(p.shared.pseudo_inverse[i][1]) * tau[1] +
           splat(p.shared.pseudo_inverse[i][2]) * tau[2];
    saturated |= (f[i] > forward_max) | (f[i] < -reverse_max);
  }
  // The scale is 1 unless a force exceeds its limit; the divisions only then.
  if (any(saturated)) {
    V4 scale = splat(1.0);
    for (int i = 0; i < 4; ++i) {
      const V4 forward = forward_max / f[i];
      const V4 reverse = -reverse_max / f[i];
      scale = select((f[i] > forward_max) & (forward < scale), forward, scale);
      scale = select((f[i] < -reverse_max) & (reverse < scale), reverse, scale);
    }
    for (int i = 0; i < 4; ++i) f[i] = f[i] * scale;
  }  // else f × 1, which is f
  for (int i = 0; i < 4; ++i) f[i] = select(p.failed[i], splat(0.0), f[i]);
  return f;
}

[[gnu::always_inline]] inline std::array<V4, 3> lane_generalised(const LaneParams& p,
                                                                 const std::array<V4, 4>& f) {
  std::array<V4, 3> tau{};
  for (int k = 0; k < 3; ++k) {
    tau[k] = splat(p.shared.allocation[k][0]) * f[0] + splat(p.shared.allocation[k][1]) * f[1] +
             splat(p.shared.allocation[k][2]) * f[2] + splat(p.shared.allocation[k][3]) * f[3];
  }
  return tau;
}

// rotated_by() over lanes, for turns of at most 0.25 rad (the caller discards other lanes).
[[gnu::always_inline]] inline void lane_rotated_by(V4 hx, V4 hy, V4 delta, V4& out_x, V4& out_y) {
  const V4 d2 = delta * delta;
  const V4 c_short = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0)));
  const V4 s_short = delta * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0))));
  const V4 c_long =
      1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0))));
  const V4 s_long =
      delta *
      (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362880.0)))));
  const M4 short_turn = absolute(delta) <= 0.06;
  const V4 c = select(short_turn, c_short, c_long);
  const V4 s = select(short_turn, s_short, s_long);
  out_x = c * hx - s * hy;
  out_y = s * hx + c * hy;
}

[[gnu::always_inline]] inline M4 long_turn(V4 delta) { return absolute(delta) > 0.25; }

// One physics step of four lanes; false (and nothing changed) when a stage turns more than
// 0.25 rad in some lane, which the caller then steps one at a time.
AUVTRACK_LANE_CLONES bool lane_step(const LaneParams& p, LaneMotion& m_out, V4& dx, V4& dy) {
  const FossenVehicle::Params& shared = p.shared;
  const double h = shared.period_s / shared.steps;
  const double sixth = h / 6.0;
  LaneMotion m = m_out;
  dx = splat(0.0);
  dy = splat(0.0);
  for (int period = 0; period < shared.periods; ++period) {
    const std::array<V4, 4> target = lane_command(p, m);
    const std::array<V4, 3> tau_target = lane_generalised(p, target);
    const std::array<V4, 3> tau_now = lane_generalised(p, m.force);
    std::array<V4, 3> gap{};
    for (int k = 0; k < 3; ++k) gap[k] = tau_now[k] - tau_target[k];
    auto tau_at = [&](V4 decay) {
      return std::array<V4, 3>{tau_target[0] + decay * gap[0], tau_target[1] + decay * gap[1],
                               tau_target[2] + decay * gap[2]};
    };
    for (int step = 0; step < shared.steps; ++step) {
      const V4 h0x = m.hx, h0y = m.hy;
      const std::array<V4, 3> tau_mid = tau_at(splat(p.shared.half_step_decay));
      const std::array<V4, 3> tau_end = tau_at(splat(p.shared.step_decay));
      const std::array<V4, 3> a1 = lane_acceleration(p, m.u, m.v, m.r, tau_at(splat(1.0)));
      const V4 w1x = m.u * h0x - m.v * h0y, w1y = m.u * h0y + m.v * h0x;
      const V4 u2 = m.u + 0.5 * h * a1[0], v2 = m.v + 0.5 * h * a1[1], r2 = m.r + 0.5 * h * a1[2];
      const V4 delta2 = 0.5 * h * m.r;
      V4 g2x, g2y;
      lane_rotated_by(h0x, h0y, delta2, g2x, g2y);
      const V4 w2x = u2 * g2x - v2 * g2y, w2y = u2 * g2y + v2 * g2x;
      const std::array<V4, 3> a2 = lane_acceleration(p, u2, v2, r2, tau_mid);
      const V4 u3 = m.u + 0.5 * h * a2[0], v3 = m.v + 0.5 * h * a2[1], r3 = m.r + 0.5 * h * a2[2];
      const V4 delta3 = 0.5 * h * r2;
      V4 g3x, g3y;
      lane_rotated_by(h0x, h0y, delta3, g3x, g3y);
      const V4 w3x = u3 * g3x - v3 * g3y, w3y = u3 * g3y + v3 * g3x;
      const std::array<V4, 3> a3 = lane_acceleration(p, u3, v3, r3, tau_mid);
      const V4 u4 = m.u + h * a3[0], v4 = m.v + h * a3[1], r4 = m.r + h * a3[2];
      const V4 delta4 = h * r3;
      V4 g4x, g4y;
      lane_rotated_by(h0x, h0y, delta4, g4x, g4y);
      const V4 w4x = u4 * g4x - v4 * g4y, w4y = u4 * g4y + v4 * g4x;
      const std::array<V4, 3> a4 = lane_acceleration(p, u4, v4, r4, tau_end);
      const V4 turn = sixth * (m.r + 2.0 * r2 + 2.0 * r3 + r4);
      // A stage that turned more than 0.25 rad needed the library's sin/cos: the lanes' numbers
      // are discarded and the group is stepped one at a time.
      if (any(long_turn(delta2) | long_turn(delta3) | long_turn(delta4) | long_turn(turn))) {
        return false;
      }
      m.heading = m.heading + turn;
      lane_rotated_by(h0x, h0y, turn, m.hx, m.hy);
      m.u = m.u + sixth * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0]);
      m.v = m.v + sixth * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1]);
      m.r = m.r + sixth * (a1[2] + 2.0 * a2[2] + 2.0 * a3[2] + a4[2]);
      dx = dx + sixth * (w1x + 2.0 * w2x + 2.0 * w3x + w4x);
      dy = dy + sixth * (w1y + 2.0 * w2y + 2.0 * w3y + w4y);
      for (int k = 0; k < 3; ++k) gap[k] = gap[k] * splat(p.shared.step_decay);
    }
    for (int i = 0; i < 4; ++i)
      m.force[i] = target[i] + splat(p.shared.period_decay) * (m.force[i] - target[i]);
  }
  m_out = m;
  return true;
}

}  // namespace

void FossenVehicle::own_displacements(std::span<State> states, std::span<Vec2> out) {
  const std::size_t n = states.size();
  for (std::size_t first = 0; first < n; first += kLanes) {
    const std::size_t count = std::min<std::size_t>(kLanes, n - first);
    auto one_at_a_time = [&] {
      for (std::size_t k = 0; k < count; ++k) out[first + k] = own_displacement(states[first + k]);
    };
    // The periods and steps follow from the physics step and the (shared) scenario.
    const Params& p0 = states[first].params;
    bool same_clock = true;
    for (std::size_t k = 1; k < count; ++k) same_clock &= states[first + k].params.dt_s == p0.dt_s;
    if (count == 1 || !same_clock) {
      one_at_a_time();
      continue;
    }
    LaneParams lp{p0, {}, {}, {}};
    LaneMotion lm;
    for (int k = 0; k < kLanes; ++k) {
      const State& st = states[first + (static_cast<std::size_t>(k) < count ? k : 0)];
      const Params& p = st.params;
      const Motion& m = st.motion;
      lp.surge_command[k] = p.surge_command_mps;
      lp.yaw_rate_command[k] = p.yaw_rate_command_radps;
      for (int i = 0; i < 4; ++i) lp.failed[i][k] = p.failed_thruster == i ? -1 : 0;
      lm.heading[k] = m.heading_rad;
      lm.u[k] = m.u;
      lm.v[k] = m.v;
      lm.r[k] = m.r;
      lm.hx[k] = m.heading_unit.x;
      lm.hy[k] = m.heading_unit.y;
      for (int i = 0; i < 4; ++i) lm.force[i][k] = m.force_n[i];
    }
    V4 dx, dy;
    if (!lane_step(lp, lm, dx, dy)) {
      one_at_a_time();
      continue;
    }
    for (std::size_t k = 0; k < count; ++k) {
      Motion& m = states[first + k].motion;
      m.heading_rad = lm.heading[k];
      m.u = lm.u[k];
      m.v = lm.v[k];
      m.r = lm.r[k];
      m.heading_unit = {lm.hx[k], lm.hy[k]};
      for (int i = 0; i < 4; ++i) m.force_n[i] = lm.force[i][k];
      out[first + k] = {dx[k], dy[k]};
    }
  }
}

}  // namespace auvtrack
