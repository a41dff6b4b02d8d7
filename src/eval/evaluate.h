// Evaluation of any policy over many episodes with the one metrics implementation, and
// its JSON summary (means with 95% bootstrap CIs) shared by `eval` and `reproduce`.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "control/policy.h"
#include "env/metrics.h"

namespace auvtrack {

// Evaluation episode seeds live in their own domain, disjoint from training's streams.
std::uint64_t evaluation_episode_seed(std::uint64_t seed, int episode);

struct EvaluationResult {
  std::vector<EpisodeMetrics> episodes;
  std::vector<double> returns;  // team return (agent 0's), unscaled
};

// Runs evaluation episodes first_episode .. first_episode + episodes − 1 of `seed`; when
// `trajectory` is given, the first of them is written to it (CSV rows without header:
// step,t,vehicle,x,y,heading). Episode k is the same whichever call runs it.
EvaluationResult evaluate_policy(const Scenario& scenario, Policy& policy, int episodes,
                                 std::uint64_t seed, std::ostream* trajectory = nullptr,
                                 int first_episode = 0);

void write_trajectory_header(std::ostream& out);
void write_trajectory_rows(std::ostream& out, const TrackingEnv& env);

// {"episodes", "per_auv_success": {"mean": [..], "ci95": [[lo, hi], ..]},
//  "system_success": {"mean", "ci95"}, "collisions", "formation_error", ...}
nlohmann::json evaluation_summary_json(const EvaluationResult& result);

}  // namespace auvtrack
