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
#include "control/rollout.h"
#include "env/metrics.h"

namespace auvtrack {

// {"episodes", "per_auv_success": {"mean": [..], "ci95": [[lo, hi], ..]},
//  "system_success": {"mean", "ci95"}, "collisions", "formation_error", ...}
nlohmann::json evaluation_summary_json(const EvaluationResult& result);

// Held-out test instances against training instances of a distribution: for the system success
// and the mean per-AUV success, {"test": {mean, ci95}, "train": {mean, ci95}, "gap": {mean,
// ci95}} with gap = train − test (the generalization gap; CIs by bootstrap over episodes, each
// episode its own instance).
nlohmann::json generalization_json(const EvaluationResult& test, const EvaluationResult& train);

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
