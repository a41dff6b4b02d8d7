// The vehicle-model seam: how the world moves an AUV by its own means, through the water. The
// world (sim/world.cpp) owns everything else about a physics step — the current sampled at the
// step's midpoint, the drift it adds, contacts and the arena — and asks the scenario's vehicle
// model (AuvConfig::model) only for the AUV's own displacement and heading. A model is one file
// (sim/kinematic_vehicle.h, sim/fossen_vehicle.h) and one line in each of: the enum VehicleModel
// with its TOML name (config/scenario.h, config/scenario_loader.cpp), the alternatives of
// VehicleModelStates below, and the dispatch in step_world().
//
// The seam is static: step_world() is instantiated once per model, so a model's calls are
// inlined into the physics loop (a virtual call per vehicle and physics step would cost about
// a third of a decision).
#pragma once

#include <concepts>
#include <variant>
#include <vector>

#include "config/scenario.h"
#include "core/vec2.h"
#include "sim/fossen_vehicle.h"
#include "sim/kinematic_vehicle.h"

namespace auvtrack {

struct VehicleState;  // sim/world.h

// A vehicle model M: per-AUV state kept by the world across decisions (M::State), and
// - M::start_decision(scenario, auv, yaw_rate, surge, dt, continued, vehicle, state): AUV
//   `auv`'s (0-based) command for the decision — a yaw rate [rad/s] in [ω_min, ω_max] and a
//   surge speed through the water [m/s] (auv.speed_mps unless auv.surge = "commanded") — is
//   held for its physics steps of dt [s]; `continued` is false on the first decision after a reset
//   or when the caller restarts the state's arcs (a planner's copy), and reset_world() empties the
//   states, so a model with memory (velocities, thrusters) starts over only after a reset;
// - M::own_displacement(state): the vehicle's displacement through the water over the next
//   physics step [m], world axes (a dynamic model integrates the step here);
// - M::finish_step(state, vehicle): after the world moved the vehicle by that displacement plus
//   the current's drift, advance the model's own state and the vehicle's heading.
// Optionally M::own_displacements(states, out): own_displacement() of every AUV's state at once
// (the same numbers; a model that steps its vehicles in SIMD lanes). The world then asks for it
// at the start of each physics step instead: an own displacement never depends on where the
// vehicle is.
template <class M>
concept VehicleModelType = requires(const Scenario& s, typename M::State& state, VehicleState& v,
                                    int auv, double command, double surge, double dt,
                                    bool continued) {
  M::start_decision(s, auv, command, surge, dt, continued, v, state);
  { M::own_displacement(state) } -> std::convertible_to<Vec2>;
  M::finish_step(state, v);
};

// One alternative per vehicle model: the per-AUV states of the scenario's model.
using VehicleModelStates =
    std::variant<std::vector<KinematicVehicle::State>, std::vector<FossenVehicle::State>>;

}  // namespace auvtrack
