// Evaluating every run of an experiment on the plan's evaluation episodes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/scenario.h"
#include "eval/evaluate.h"
#include "eval/experiment_plan.h"

namespace auvtrack {

struct EvaluationOptions {
  bool plain_progress = false;
  LearnedPolicyLoader load_learned_policy;  // needed when a run learns
  // Loads a run's best_policy.pt; needed when the plan asks for best_actor_episodes.
  LearnedPolicyLoader load_best_policy;
};
// Evaluates `runs` (runs_to_evaluate) on the plan's evaluation episodes, kEvaluationThreads
// at a time: writes eval.csv (write_episode_csv), trajectory.csv (episode 0) and replays/ (the
// first, median and worst episodes, eval/episode_replays.h) in each run directory. A learned policy
// acts in its run's scenario (the experiment's, plus the observation elements its training config
// added: same physics, same episodes). When the plan has best_actor_episodes > 0, every learning
// run without eval-best.csv then has its best evaluated actor (best_policy.pt) evaluated on that
// many episodes of the same evaluation seed, into eval-best.csv; a run without best_policy.pt (it
// evaluated nothing during training) is an error that says how to get one.
void evaluate_runs(const std::vector<ExperimentRun>& runs, const Scenario& scenario,
                   const ExperimentPlan& plan, const EvaluationOptions& options);

}  // namespace auvtrack
