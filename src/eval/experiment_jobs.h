// Training the learning runs of one or several experiments: each run in its own `auvtrack
// train` child process (or through a JobLauncher: MPI), resumable, with a progress board.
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
#include "config/train_config.h"
#include "eval/evaluate.h"
#include "eval/experiment_plan.h"
#include "eval/job_launcher.h"

namespace auvtrack {

// The arguments after the executable that train `run`: a resume when it has a checkpoint,
// else a new run from DIR's scenario.toml and configs/<algo>.toml.
std::vector<std::string> training_arguments(const ExperimentRun& run,
                                            const std::filesystem::path& dir);

// Env decisions and episodes a run has logged (the last complete row of metrics.csv).
struct TrainingProgress {
  std::int64_t env_steps = 0;
  int episodes = 0;
};
// No metrics.csv or no row yet: zeros. A row that does not start with two integers:
// std::runtime_error naming the file and line.
TrainingProgress read_training_progress(const std::filesystem::path& run_dir);

struct TrainingOptions {
  int jobs = 2;                          // child processes at a time
  bool plain_progress = false;           // log lines instead of a progress bar
  std::function<bool()> stop_requested;  // SIGINT/SIGTERM arrived: stop and checkpoint
  std::filesystem::path executable;      // the `auvtrack` that trains (current_executable())
  // Where the trainings run: empty means `jobs` child processes of `executable` here.
  std::shared_ptr<JobLauncher> launcher;
};
// The TrainingOptions of an experiment command (reproduce, suite, sweep): `jobs` at a time
// (or the hooks' launcher), the hooks' stop flag, this executable as the trainer when any run
// learns.
// What an experiment command gets from its caller.
struct ExperimentHooks {
  LearnedPolicyLoader load_learned_policy;  // empty: built without LibTorch
  LearnedPolicyLoader load_best_policy;     // best_policy.pt; empty: built without LibTorch
  std::function<bool()> stop_requested;     // empty: never
  std::shared_ptr<JobLauncher> launcher;    // empty: --jobs child processes here
};
TrainingOptions experiment_training_options(int jobs, bool plain_progress,
                                            const ExperimentHooks& hooks, bool any_learning);
// A learning run with the experiment it belongs to: what a launcher hands out. Several
// experiments (the tasks of a suite) pool their runs into one list.
struct TrainingJob {
  ExperimentRun run;
  const ExperimentPlan* plan = nullptr;  // the experiment's plan (run lengths)
  std::filesystem::path experiment_dir;  // DIR: scenario.toml, configs/, logs/
  std::string label;                     // shown in the progress line ("paper/masac-seed1")
};
// The jobs of one experiment that still need training (runs_to_train), in plan order.
std::vector<TrainingJob> training_jobs(const std::vector<ExperimentRun>& runs,
                                       const ExperimentPlan& plan, const std::filesystem::path& dir,
                                       const std::string& label_prefix = "");
// The experiments of a command that runs several (suite: one per task; sweep: one per point
// and task), prepared one by one and their pending trainings pooled into one job list.
struct ExperimentBatch {
  std::vector<std::filesystem::path> dirs;       // each experiment's DIR, in add() order
  std::vector<std::vector<ExperimentRun>> runs;  // each experiment's runs (plan_runs)
  std::vector<TrainingJob> jobs;                 // every run still to train
  int learning_runs = 0;                         // learning runs of all experiments
  // Checks or writes DIR's plan and inputs, plans its runs and queues those still to train,
  // labelled `label_prefix` + run name. `plan` must outlive the batch (jobs point to it).
  void add(const std::filesystem::path& dir, const ExperimentPlan& plan, const Scenario& scenario,
           const TrainConfig& config, const std::string& label_prefix);
};
// Trains `jobs`, `options.jobs` child processes at a time (longest run first, each to the
// next free slot), logging to DIR/logs/<name>.log of its experiment and marking each finished
// run with trained.json. `total_runs` (the learning runs of all experiments, trained or not)
// only sizes the progress line. Returns false when stopped: the running trainings are sent
// SIGTERM, checkpoint, and a rerun resumes them. Throws std::runtime_error naming the run and
// its log when a training fails.
bool train_jobs(const std::vector<TrainingJob>& jobs, int total_runs,
                const TrainingOptions& options);
// train_jobs of one experiment's runs.
bool train_runs(const std::vector<ExperimentRun>& runs, const ExperimentPlan& plan,
                const std::filesystem::path& dir, const TrainingOptions& options);

}  // namespace auvtrack
