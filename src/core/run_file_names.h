// The file names of a training run directory, declared once. Torch-free, so that the commands,
// the experiment machinery and the figures name the same files whether or not the learning code
// is built (rl/run_files.h reads and writes them).
//   config.toml     the full resolved run config (scenario, train, seed)
//   metrics.csv     one row per finished episode
//   checkpoint.pt   everything needed to resume (networks, optimisers, replay, RNGs)
//   policy.pt       the actor alone, for eval / load_policy
//   evaluations.csv one row per evaluation during training (train.eval_every > 0)
//   best_policy.pt  the actor of the evaluation with the best mean per-AUV success (policy.pt's
//                   format)
#pragma once

namespace auvtrack::rl {

inline constexpr const char* kConfigFile = "config.toml";
inline constexpr const char* kMetricsFile = "metrics.csv";
inline constexpr const char* kCheckpointFile = "checkpoint.pt";
inline constexpr const char* kPolicyFile = "policy.pt";
// Not eval.csv: `auvtrack reproduce` writes its final per-episode evaluation there.
inline constexpr const char* kEvaluationsFile = "evaluations.csv";
inline constexpr const char* kBestPolicyFile = "best_policy.pt";

}  // namespace auvtrack::rl

namespace auvtrack {

// An evaluated run's replays (eval/episode_replays.h, shown by report.html):
// replays/episode<K>.csv and their index replays/replays.json.
inline constexpr const char* kReplaysDir = "replays";
inline constexpr const char* kReplaysIndexFile = "replays.json";
// Beside an experiment run's eval.csv for a scenario distribution: the same evaluation episodes
// on training instances (eval.csv holds the held-out test instances), for the generalization gap.
inline constexpr const char* kTrainSplitEvaluationFile = "eval-train.csv";
// Beside a learning run's eval.csv: the best evaluated actor (best_policy.pt) on the plan's
// best_actor_episodes evaluation episodes (eval/experiment_plan.h).
inline constexpr const char* kBestActorEvaluationFile = "eval-best.csv";
// Beside eval.csv: what a built-in policy reports of itself over those episodes
// (Policy::diagnostics(), e.g. how often a planner chose a guidance law's plan), when it does.
inline constexpr const char* kPolicyDiagnosticsFile = "policy-diagnostics.json";

}  // namespace auvtrack
