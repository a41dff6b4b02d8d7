// Evaluation of any policy over many episodes with the one metrics implementation, and
// its JSON summary (means with 95% bootstrap CIs) shared by `eval` and `reproduce`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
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

// Called after each finished episode with the number of episodes this call has finished.
using EpisodeProgress = std::function<void(int episodes_done)>;

// Runs evaluation episodes first_episode .. first_episode + episodes − 1 of `seed`; when
// `trajectory` is given, the first of them is written to it (CSV rows without header:
// step,t,vehicle,x,y,heading). Episode k is the same whichever call runs it.
EvaluationResult evaluate_policy(const Scenario& scenario, Policy& policy, int episodes,
                                 std::uint64_t seed, std::ostream* trajectory = nullptr,
                                 int first_episode = 0, const EpisodeProgress& on_episode = {});

void write_trajectory_header(std::ostream& out);
void write_trajectory_rows(std::ostream& out, const TrackingEnv& env);

// {"episodes", "per_auv_success": {"mean": [..], "ci95": [[lo, hi], ..]},
//  "system_success": {"mean", "ci95"}, "collisions", "formation_error", ...}
nlohmann::json evaluation_summary_json(const EvaluationResult& result);

// One episode of `simulate`: the env is reset with `seed` itself (not an evaluation seed).
struct SimulatedEpisode {
  EpisodeMetrics metrics;
  double return_agent0 = 0.0;
  RewardTerms reward_term_sums;  // each term summed over the episode's decisions
};
// Writes the trajectory (CSV rows without header, as evaluate_policy) when given.
SimulatedEpisode simulate_episode(const Scenario& scenario, Policy& policy, std::uint64_t seed,
                                  std::ostream* trajectory = nullptr);
// episode_metrics_json with "scenario", "policy", "seed", "return_agent0" and "reward_terms".
nlohmann::json simulated_episode_json(const SimulatedEpisode& episode,
                                      const std::string& scenario_name,
                                      const std::string& policy_name, std::uint64_t seed);

// A policy ready to act, with the scenario it acts in and the name reports give it.
struct LoadedPolicy {
  std::unique_ptr<Policy> policy;
  Scenario scenario;
  std::string label;  // the built-in policy's name, or the trained run's algorithm
};
// Loads the trained policy of a run directory. The learning code (LibTorch) is not part of
// this library, so a caller that has it provides the loader; an empty one means none.
using LearnedPolicyLoader = std::function<LoadedPolicy(const std::filesystem::path& run_dir)>;
// make_builtin_policy on load_scenario(scenario_argument).
LoadedPolicy load_builtin_policy(const std::string& name, const std::string& scenario_argument);

}  // namespace auvtrack
