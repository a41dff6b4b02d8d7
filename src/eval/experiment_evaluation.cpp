#include "eval/experiment_evaluation.h"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <sys/utsname.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/directory_lock.h"
#include "core/progress.h"
#include "core/run_file_names.h"
#include "core/subprocess.h"
#include "eval/episode_replays.h"
#include "eval/experiment.h"
#include "eval/job_runner.h"
#include "report/figures.h"
#include "report/gnuplot.h"

namespace auvtrack {

namespace fs = std::filesystem;

namespace {

// The best evaluated actors of the learning runs that lack eval-best.csv.
void evaluate_best_actors(const std::vector<ExperimentRun>& runs, const ExperimentPlan& plan,
                          const EvaluationOptions& options) {
  std::vector<ExperimentRun> pending;
  for (const ExperimentRun& run : runs) {
    if (run.learns() && !fs::exists(run.dir / kBestActorEvaluationFile)) pending.push_back(run);
  }
  if (pending.empty()) return;
  if (!options.load_best_policy)
    throw std::runtime_error("this auvtrack was built without LibTorch");
  for (const ExperimentRun& run : pending) {
    if (!fs::exists(run.dir / rl::kBestPolicyFile)) {
      throw std::runtime_error(fmt::format(
          "{}: no {} to re-evaluate: the run evaluated nothing during training (its "
          "train.eval_every is 0); give --train-evaluations N before it trains, or leave out "
          "--best-actor-episodes",
          run.dir.string(), rl::kBestPolicyFile));
    }
  }
  std::mutex progress_mutex;
  std::int64_t done_episodes = 0;
  ProgressReporter progress("best-actor episodes",
                            static_cast<std::int64_t>(pending.size()) * plan.best_actor_episodes,
                            options.plain_progress);
  const EpisodeProgress count_episode = [&](int) {
    std::lock_guard lock(progress_mutex);
    progress.update(++done_episodes, fmt::format("{} best actors", pending.size()));
  };
  JobRunner(kEvaluationThreads).run(static_cast<int>(pending.size()), [&](int k) {
    const ExperimentRun& run = pending[static_cast<std::size_t>(k)];
    try {
      const LoadedPolicy loaded = options.load_best_policy(run.dir);
      const EvaluationResult result =
          evaluate_policy(loaded.scenario, *loaded.policy, plan.best_actor_episodes, plan.eval_seed,
                          nullptr, 0, count_episode);
      AtomicOutputFile csv(run.dir / kBestActorEvaluationFile);
      write_episode_csv(csv.stream(), result);
      csv.commit();
    } catch (const std::exception& e) {
      throw std::runtime_error(
          fmt::format("evaluating the best actor of {}: {}", run.dir.string(), e.what()));
    }
  });
  progress.finish(fmt::format("evaluated {} best actors × {} episodes", pending.size(),
                              plan.best_actor_episodes));
}

}  // namespace

void evaluate_runs(const std::vector<ExperimentRun>& runs, const Scenario& scenario,
                   const ExperimentPlan& plan, const EvaluationOptions& options) {
  const std::vector<ExperimentRun> pending = runs_to_evaluate(runs);
  if (pending.empty()) {
    if (plan.best_actor_episodes > 0) evaluate_best_actors(runs, plan, options);
    return;
  }
  std::mutex progress_mutex;
  std::int64_t done_episodes = 0;
  ProgressReporter progress("evaluation episodes",
                            static_cast<std::int64_t>(pending.size()) * plan.eval_episodes,
                            options.plain_progress);
  const EpisodeProgress count_episode = [&](int) {
    std::lock_guard lock(progress_mutex);
    progress.update(++done_episodes, fmt::format("{} policies", pending.size()));
  };
  const auto evaluate_one = [&](int k) {
    const ExperimentRun& run = pending[static_cast<std::size_t>(k)];
    try {
      LoadedPolicy loaded;
      if (run.learns()) {
        if (!options.load_learned_policy) {
          throw std::runtime_error("this auvtrack was built without LibTorch");
        }
        loaded = options.load_learned_policy(run.dir);
      } else {
        loaded = {make_builtin_policy(run.algorithm, scenario), scenario, run.algorithm};
      }
      fs::create_directories(run.dir);
      AtomicOutputFile trajectory(run.dir / "trajectory.csv");
      write_trajectory_header(trajectory.stream());
      const EvaluationResult result =
          evaluate_policy(loaded.scenario, *loaded.policy, plan.eval_episodes, plan.eval_seed,
                          &trajectory.stream(), 0, count_episode);
      trajectory.commit();
      if (const auto figures = loaded.policy->diagnostics(); !figures.empty()) {
        nlohmann::json out = nlohmann::json::object();
        for (const auto& [name, value] : figures) out[name] = value;
        write_file_atomically(run.dir / kPolicyDiagnosticsFile, out.dump(2) + "\n");
      }
      write_replay_trajectories(run.dir, loaded.scenario, *loaded.policy, plan.eval_seed, result);
      if (is_distribution(loaded.scenario)) {
        // The same episodes on training instances, for the generalization gap.
        const EvaluationResult train =
            evaluate_policy(loaded.scenario, *loaded.policy, plan.eval_episodes, plan.eval_seed,
                            nullptr, 0, {}, InstanceSplit::kTrain);
        AtomicOutputFile train_csv(run.dir / kTrainSplitEvaluationFile);
        write_episode_csv(train_csv.stream(), train);
        train_csv.commit();
      }
      // eval.csv last: its presence marks the run evaluated.
      AtomicOutputFile csv(run.dir / "eval.csv");
      write_episode_csv(csv.stream(), result);
      csv.commit();
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("evaluating {}: {}", run.dir.string(), e.what()));
    }
  };
  JobRunner(kEvaluationThreads).run(static_cast<int>(pending.size()), evaluate_one);
  progress.finish(
      fmt::format("evaluated {} policies × {} episodes", pending.size(), plan.eval_episodes));
  if (plan.best_actor_episodes > 0) evaluate_best_actors(runs, plan, options);
}

}  // namespace auvtrack
