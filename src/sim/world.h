// The physical world: an immutable model (scenario + current field) and a mutable state,
// advanced by one free function (MuJoCo's mjModel / mjData / mj_step split).
// Physics only: no observations, no rewards.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "config/scenario.h"
#include "core/rng.h"
#include "sim/current_field.h"
#include "sim/kinematic_vehicle.h"
#include "sim/vehicle_model.h"

namespace auvtrack {

struct WorldModel {
  explicit WorldModel(Scenario scenario);
  Scenario scenario;
  CurrentField current;
};

struct VehicleState {
  Vec2 position_m{};
  double heading_rad = 0.0;
  Vec2 ground_velocity_mps{};  // over the last physics step (own velocity + drift)
  Vec2 current_mps{};          // current at the last step's midpoint (also the next predictor)
};

// What happened to one AUV during the last decision (any of its physics steps).
struct AuvContacts {
  bool with_auv = false;
  bool with_obstacle = false;
  bool with_target = false;
  bool any() const { return with_auv || with_obstacle || with_target; }
};

// One contact test that the broad phase of a decision could not rule out (world.cpp).
struct ContactCheck {
  // kLand: a land node of the gridded current (GriddedCurrent::land_nodes), an obstacle.
  enum class Kind : unsigned char { kAuv, kObstacle, kTarget, kLand };
  Kind kind = Kind::kAuv;
  int auv = 0;                  // AUV index
  int other = 0;                // the other AUV (kAuv), the obstacle (kObstacle), the node (kLand)
  double reach_squared_m2 = 0;  // contact when the squared distance is below this
};

struct WorldState {
  double time_s = 0.0;
  int decision_step = 0;  // decisions taken since reset
  VehicleState target;
  double target_yaw_rate_radps = 0.0;
  double target_next_turn_s = 0.0;  // random-turn: when the next yaw rate is drawn
  std::vector<VehicleState> auvs;
  std::vector<AuvContacts> contacts;  // of the last decision, one per AUV
  bool left_arena = false;            // some vehicle left the arena during the last decision
  Rng rng;                            // the target's random turns
  CurrentField::Snapshot current;     // scratch, refreshed every physics step
  ArcStepper target_arc;              // scratch: the target's arc (kept while ω holds)
  // The AUVs' vehicle-model states (sim/vehicle_model.h), one per AUV, of the scenario's model.
  VehicleModelStates auv_models;
  // Scratch of step_world(): the tests the broad phase kept for this decision and the
  // vehicles that might leave the arena (−1 = the target).
  std::vector<ContactCheck> contact_checks;
  std::vector<int> arena_checks;
  std::vector<Vec2> own_displacements;  // scratch: the AUVs' of one physics step (batched models)
  bool arcs_started = false;  // target_arc and auv_models hold a decision's state (not after reset)
};

// Puts the world at t = 0: vehicles at their starts, AUV headings drawn uniformly in
// [heading_min, heading_max] from an RNG seeded with `seed`.
void reset_world(const WorldModel& model, std::uint64_t seed, WorldState& state);

// Advances one decision: substeps_per_decision physics steps holding each AUV's yaw rate and
// surge speed. yaw_rates_radps has one entry per AUV and must already lie in [ω_min, ω_max];
// surge_mps is empty (every AUV at auv.speed_mps) or has one entry per AUV, already in
// [surge_min, surge_max] (auv.surge = "commanded").
void step_world(const WorldModel& model, WorldState& state, std::span<const double> yaw_rates_radps,
                std::span<const double> surge_mps = {});

// Moves a kinematic vehicle one physics step: its own arc plus the current drift sampled at the
// step's midpoint (predicted with the previous step's current), then advances the arc.
void advance_vehicle(const CurrentField& field, const CurrentField::Snapshot& current_mid,
                     double dt_s, ArcStepper& arc, VehicleState& v);

// std::remainder(heading, 2π), bit for bit: the heading in [−π, π] (the library call only
// where |heading| ≥ 3π).
double wrap_angle(double heading_rad);

inline bool outside_arena(const Scenario& scenario, Vec2 p) {
  const double h = scenario.arena_half_width_m;
  return std::abs(p.x) > h || std::abs(p.y) > h;
}

}  // namespace auvtrack
