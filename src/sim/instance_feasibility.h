// The feasibility rules of a drawn instance that need the physics (config/scenario_distribution.h
// draws, this layer judges): draw_instance() calls them for the distributions that ask.
#pragma once

#include <string>

#include "config/scenario.h"
#include "config/scenario_distribution.h"

namespace auvtrack {

// Points of the target's path the current rule samples, start and end included.
inline constexpr int kCurrentCheckPoints = 65;

// random.current_weaker_than_auv: empty when the drift somewhere along the target's path is
// weaker than the AUVs' speed through the water, else why not. The path is sampled at
// kCurrentCheckPoints times over the episode, each point at the time the target is there: the
// straight path of a straight-moving target; for any other motion the target's start (where
// the target begins, the one place of its path known before the episode). The drift is the
// current's (advection or drag coupling, as the vehicles feel it).
std::string current_infeasibility(const Scenario& instance);

// draw_instance() with current_infeasibility: the draw every caller (env, CLI, Python, MPI)
// makes, so one seed gives one instance everywhere.
inline InstanceDraw draw_checked_instance(const Scenario& scenario, InstanceSplit split,
                                          std::uint64_t episode_seed) {
  return draw_instance(scenario, split, episode_seed, &current_infeasibility);
}

}  // namespace auvtrack
