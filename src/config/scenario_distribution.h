// Scenarios as distributions of oceans (docs/distributions.md). A scenario file may give any
// numeric value, or any element of a vector, as a distribution instead of a number:
//   heading_rad = { uniform = [2.2, 3.5] }          uniform in [lo, hi]
//   speed_mps = { normal = [0.01, 0.003], clip = [0.005, 0.02] }   normal, clipped into [lo, hi]
//   motion = { choice = ["straight", "random-turn"] }               one of the values, equally
//   max_decisions = { int = [1500, 2500] }           an integer uniform in [lo, hi]
// and a [random] table adds the structured randomizers that independent draws cannot express:
// the target's start in a disk, the AUVs' start cluster with a minimum spacing, a random number
// of vortices and of obstacles (kept clear of the starts and of the target's path) and a random
// rigid transform (rotation, reflection) of the whole geometry.
//
// Each episode draws its instance from its episode seed (instance_seed): the same seed gives the
// same instance in the CLI, the vector env, Python and MPI. Infeasible draws (a start in contact,
// an obstacle on the target's path, a target path that leaves the arena, and with
// random.current_weaker_than_auv a current nowhere weaker than the AUVs along the target's path)
// are redrawn, at most random.max_attempts times; a distribution none of whose draws is feasible
// is a ConfigError.
//
// A Scenario read from such a file holds one drawn instance (the nominal: instance_seed(kTrain,
// 0), drawn without the physics rules) in its fields and the distribution in
// Scenario::distribution; scenario_to_toml writes the distribution, so a run folder keeps what it
// trained on.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "config/scenario.h"

namespace auvtrack {

// The two disjoint streams of instance seeds: training draws from kTrain, evaluation by default
// from kTest.
enum class InstanceSplit { kTrain, kTest };

std::string_view split_name(InstanceSplit split);  // "train", "test"
// "train" or "test"; anything else throws std::invalid_argument naming the two.
InstanceSplit parse_split(std::string_view name);

// The seed an episode of `split` with episode seed `episode_seed` draws its instance from. Train
// seeds are even and test seeds odd, so the two streams never share a seed.
std::uint64_t instance_seed(InstanceSplit split, std::uint64_t episode_seed);

// How one draw went.
struct InstanceDraw {
  Scenario scenario;  // the instance: a fixed scenario (distribution == nullptr)
  int attempts = 1;   // draws made; attempts − 1 were rejected as infeasible
};

// A feasibility rule that needs the physics, given by the layer above (config imports nothing
// from sim): the reason a drawn instance is infeasible, or an empty string when it is feasible.
// It is called for random.current_weaker_than_auv: sim/instance_feasibility.h's
// current_infeasibility.
using InstanceCheck = std::string (*)(const Scenario& instance);

// The instance of `split` for `episode_seed`: for a fixed scenario the scenario itself (one
// attempt), for a distribution its draw. Throws ConfigError when no draw is feasible, and
// std::logic_error when the distribution asks for a physics rule and `check` is null (the draw
// would differ from the checked callers').
InstanceDraw draw_instance(const Scenario& scenario, InstanceSplit split,
                           std::uint64_t episode_seed, InstanceCheck check = nullptr);

// Whether the distribution's draws need the physics check (random.current_weaker_than_auv).
bool needs_instance_check(const Scenario& scenario);

// Whether the scenario is a distribution.
inline bool is_distribution(const Scenario& scenario) { return scenario.distribution != nullptr; }

// What the distribution varies, one line per randomized key or randomizer ("target.heading_rad:
// uniform [0, 6.283]", "random.obstacles: count int [1, 3], ..."); empty for a fixed scenario.
std::string distribution_summary(const Scenario& scenario);

}  // namespace auvtrack
