// The paper's vehicle (Eq. 1): a unicycle at constant water speed v that obeys the commanded
// yaw rate (and, with commanded surge, the commanded water speed) at once. Over a physics step of
// dt at constant ω the own displacement is the exact circular-arc chord 2·(v/ω)·sin(ωΔt/2) along
// the mid-step heading (docs/model.md).
#pragma once

#include <cmath>

#include "config/scenario.h"
#include "core/vec2.h"

namespace auvtrack {

// The own-motion part of physics steps at constant speed and yaw rate. The mid-step direction
// is rotated by ωΔt from step to step, so a decision costs one sin/cos per vehicle rather than
// one per physics step.
struct ArcStepper {
  ArcStepper() = default;
  ArcStepper(double heading_rad, double speed_mps, double yaw_rate_radps, double dt_s);
  // The same arc started from another heading, exactly as the constructor would start it:
  // only the mid-step direction depends on the heading.
  void restart(double heading_rad, double dt_s);
  // Puts the arc at the start of a decision exactly as ArcStepper(heading, speed, yaw, Δt)
  // would. What depends only on arguments equal, bit for bit, to those of the arc's last start
  // is kept (Δt is the scenario's): the turn when the speed and yaw rate repeat (a held surge
  // and a saturated command), and the mid-step direction too when the heading also repeats (a
  // target moving straight). `started` is false when the arc holds no earlier decision.
  void start(double heading_rad, double speed_mps, double yaw_rate_radps, double dt_s,
             bool started);
  Vec2 displacement() const { return chord_m * mid_direction; }
  // After a step: the heading turns by ωΔt, and so does the next step's mid-step direction.
  void advance(double& heading_rad) {
    heading_rad += turn_rad;
    mid_direction = rotate(mid_direction, turn.x, turn.y);
  }
  double yaw_rate_radps = 0.0;
  double speed_mps = 0.0;
  double chord_m = 0.0;                // length of one step's own displacement
  double turn_rad = 0.0;               // ωΔt
  Vec2 turn{1.0, 0.0};                 // (cos ωΔt, sin ωΔt)
  Vec2 mid_direction{1.0, 0.0};        // unit vector of the current step's mid-step heading
  double start_heading_rad = 0.0;      // the heading it was (re)started from
  Vec2 start_mid_direction{1.0, 0.0};  // mid_direction at that start
};

// The kinematic model through the seam of sim/vehicle_model.h.
struct KinematicVehicle {
  using State = ArcStepper;
  template <class Vehicle>
  static void start_decision(const Scenario& /*s*/, int /*auv*/, double yaw_rate_radps,
                             double surge_mps, double dt_s, bool continued, const Vehicle& v,
                             State& arc) {
    arc.start(v.heading_rad, surge_mps, yaw_rate_radps, dt_s, continued);
  }
  static Vec2 own_displacement(const State& arc) { return arc.displacement(); }
  template <class Vehicle>
  static void finish_step(State& arc, Vehicle& v) {
    arc.advance(v.heading_rad);
  }
};

}  // namespace auvtrack
