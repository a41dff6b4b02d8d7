// A thruster-driven vehicle in surge, sway and yaw (Fossen's 3-DOF manoeuvring model): rigid-body
// and added mass, linear and quadratic damping, Coriolis and centripetal terms, written in the
// velocity relative to the water, ν_r = (u, v, r):
//   M ν̇_r + C(ν_r) ν_r + D(ν_r) ν_r = τ = T f,    ψ̇ = r,    ṗ = R(ψ) (u, v) + V_c
// with M = diag(m − X_u̇, m − Y_v̇, I_z − N_ṙ), C(ν)ν = (−M_v v r, M_u u r, (M_v − M_u) u v),
// D(ν)ν = ((D_u + D_uu|u|) u, (D_v + D_vv|v|) v, (D_r + D_rr|r|) r). The current V_c enters through
// the relative velocity alone (Fossen 2021, §10.3: exact for an irrotational, constant current;
// the world adds the drift V_c at each step's midpoint, as for every model).
// Four horizontal thrusters in the BlueROV2's vectored layout give τ = T f; each force follows
// its command with a first-order lag and is bounded by its forward/reverse limit. The inner loop
// (a digital autopilot: sampled once per autopilot_period_s, its commands held in between) asks
// for τ_d = M a_d + C(ν)ν + D(ν)ν with reference accelerations that bring the surge speed to
// auv.speed_mps (or the commanded surge speed, auv.surge = "commanded") and the yaw rate to the
// policy's command with first-order responses (and, with hold_sway, the sway speed to 0; else τ_Y =
// 0); τ_d is allocated by the pseudo-inverse of T, and the whole force vector is scaled down where
// one force would exceed its limit (the direction of τ_d is kept). A failed thruster gives no
// force; the allocation does not know. Within a period the forces' lag toward the held commands is
// exact (exponential) and the hull's equations are integrated by classical Runge–Kutta,
// integration_steps per period; a physics step is cut into ⌈Δt / autopilot_period_s⌉ equal periods,
// so a planner's coarser physics step steps the same vehicle (docs/model.md#vehicle-dynamics).
#pragma once

#include <array>
#include <span>

#include "config/scenario.h"
#include "core/vec2.h"

namespace auvtrack {

struct FossenVehicle {
  // The numbers of one AUV's model, derived from [auv.dynamics] for a physics step of dt_s.
  struct Params {
    double mass_surge = 0.0, mass_sway = 0.0, inertia_yaw = 0.0;  // M's diagonal
    double inverse_mass_surge = 0.0, inverse_mass_sway = 0.0, inverse_inertia_yaw = 0.0;
    double du = 0.0, dv = 0.0, dr = 0.0;                               // linear damping
    double duu = 0.0, dvv = 0.0, drr = 0.0;                            // quadratic damping
    std::array<std::array<double, 4>, 3> allocation{};                 // T: τ = T f
    std::array<std::array<double, 3>, 4> pseudo_inverse{};             // T⁺
    double forward_max = 0.0, reverse_max = 0.0, thruster_rate = 0.0;  // 1/time constant
    double surge_rate = 0.0, yaw_rate_gain = 0.0, sway_rate = 0.0;     // 1/time constants
    bool hold_sway = false;
    int failed_thruster = -1;  // 0-based, −1 = none (for this AUV)
    double surge_command_mps = 0.0;
    double yaw_rate_command_radps = 0.0;
    double dt_s = 0.0;                               // the physics step they are for
    double period_s = 0.0;                           // one autopilot period
    int periods = 1;                                 // per physics step
    int steps = 1;                                   // Runge–Kutta steps per period
    double step_decay = 1.0, half_step_decay = 1.0;  // e^{−h/T_f}, e^{−h/(2T_f)}, h = period/steps
    double period_decay = 1.0;                       // e^{−period/T_f}
  };
  // The integrated state: heading, velocity through the water and the thrusters' forces.
  struct Motion {
    double heading_rad = 0.0;
    double u = 0.0, v = 0.0, r = 0.0;  // surge, sway [m/s], yaw rate [rad/s]
    std::array<double, 4> force_n{};
    // (cos ψ, sin ψ): set by start() from the world's heading at each decision, then turned by
    // each Runge–Kutta step's heading change (no sin/cos per step).
    Vec2 heading_unit{1.0, 0.0};
  };
  struct State {
    bool initialized = false;  // false until the first decision after a reset
    Motion motion;
    Params params;
  };

  template <class Vehicle>
  static void start_decision(const Scenario& s, int auv, double yaw_rate_radps, double surge_mps,
                             double dt_s, bool /*continued*/, const Vehicle& v, State& state) {
    start(s, auv, yaw_rate_radps, surge_mps, dt_s, v.heading_rad, state);
  }
  // Integrates the next physics step; returns the displacement through the water.
  static Vec2 own_displacement(State& state);
  // own_displacement() of every state at once, bit for bit the same numbers: the AUVs in four
  // SIMD lanes (AVX2 where the CPU has it, else SSE2 pairs), falling back to one at a time for
  // lanes that need the library's sin/cos (a Runge–Kutta stage turning more than 0.25 rad).
  // Every state must have been started from the same scenario and physics step (the AUVs of one
  // world at one decision: step_world()); out has one entry per state.
  static void own_displacements(std::span<State> states, std::span<Vec2> out);
  template <class Vehicle>
  static void finish_step(State& state, Vehicle& v) {
    v.heading_rad = state.motion.heading_rad;
  }

  // The decision's parameters and command (the yaw rate and the surge speed the inner loop
  // tracks); on the first decision after a reset the vehicle is put in steady straight motion at
  // auv.speed_mps with the thrusters' forces for it.
  static void start(const Scenario& s, int auv, double yaw_rate_radps, double surge_mps,
                    double dt_s, double heading_rad, State& state);
  static Params params(const Scenario& s, int auv, double yaw_rate_radps, double dt_s);
  // The thrusters' held commands for the motion m (the autopilot's sample), the failed one's 0.
  static std::array<double, 4> command(const Params& p, const Motion& m);
  // The hull's acceleration (u̇, v̇, ṙ) under the generalised force τ.
  static std::array<double, 3> acceleration(const Params& p, double u, double v, double r,
                                            const std::array<double, 3>& tau);
  // The thrusters' commanded forces for a generalised force τ_d = (X, Y, N), scaled into the
  // limits (the failed thruster's command is kept: it just gives nothing).
  static std::array<double, 4> allocate(const Params& p, const std::array<double, 3>& tau);
};

}  // namespace auvtrack
