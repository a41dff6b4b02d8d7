#include "sim/fossen_vehicle.h"

#include <algorithm>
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

}  // namespace auvtrack
