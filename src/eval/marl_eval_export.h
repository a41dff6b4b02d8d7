// The run data of an experiment in marl-eval's raw-data layout (instadeepai/marl-eval, README
// "Data Structure for Raw Experiment data"), so that its and rliable's tools load our results:
//
//   {"auvtrack": {task: {policy: {"run_<seed>": {"step_<k>": {"step_count": decisions,
//     "mean_per_auv_success": [..], "system_success": [..]}, ..., "absolute_metrics": {..}}}}}}
//
// - A learner's steps are its evaluations during training (evaluations.csv): each holds the
//   evaluation's mean over its train.eval_episodes episodes as a one-element list (marl-eval
//   averages the list, so the step's value is the same).
// - A policy without evaluations during training (a classical one, seed 0) has one step,
//   step_0 at step_count 0, holding the final evaluation's per-episode values.
// - "absolute_metrics" holds per-episode values: of the best evaluated actor (eval-best.csv,
//   marl-eval's absolute metric) where it was evaluated, else of the final evaluation
//   (eval.csv).
// docs/evidence.md has the mapping.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/experiment_plan.h"

namespace auvtrack {

inline constexpr const char* kMarlEvalEnvironment = "auvtrack";

// One task of an experiment: its name, runs (plan_runs, every one evaluated), plan and AUVs.
struct MarlEvalTask {
  std::string name;
  std::vector<ExperimentRun> runs;
  const ExperimentPlan* plan = nullptr;
  int num_auvs = 0;
};
// The export; errors name the file at fault.
nlohmann::json marl_eval_json(const std::vector<MarlEvalTask>& tasks);

}  // namespace auvtrack
