#include "eval/reproduce.h"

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

#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/directory_lock.h"
#include "core/progress.h"
#include "core/run_file_names.h"
#include "core/subprocess.h"
#include "eval/experiment.h"
#include "eval/job_runner.h"
#include "report/figures.h"
#include "report/gnuplot.h"
#include "report/html_report.h"

namespace auvtrack {

namespace fs = std::filesystem;

std::string reproduce_command_line(const ReproduceRequest& r) {
  return fmt::format(
             "auvtrack reproduce --scenario {} --algos {} --seeds {} --budget {} "
             "--eval-episodes {} --eval-seed {} --config {} --jobs {} --out {}",
             r.scenario, r.algorithms, r.seeds, r.budget, r.eval_episodes, r.eval_seed, r.config,
             r.jobs, r.out) +
         experiment_evidence_arguments(r.train_evaluations, r.best_actor_episodes);
}

ReproduceOutcome run_reproduce(const ReproduceRequest& request, const ExperimentHooks& hooks) {
  ExperimentPlan plan;
  plan.scenario = resolved_scenario_argument(request.scenario);
  plan.algorithms = parse_algorithm_list(request.algorithms);
  plan.seeds = request.seeds;
  plan.budget = request.budget;
  plan.eval_episodes = request.eval_episodes;
  plan.eval_seed = request.eval_seed;
  plan.config = request.config;
  plan.total_steps = request.total_steps;
  plan.train_evaluations = request.train_evaluations;
  plan.best_actor_episodes = request.best_actor_episodes;
  check_evidence_options(plan);
  if (plan.any_learning() && !hooks.load_learned_policy) {
    throw std::runtime_error(
        "this auvtrack was built without LibTorch: only --algos lgvf can run; install "
        "libtorch-dev (scripts/install-deps.sh) and rebuild");
  }
  // Everything that can be refused is refused before hours of training.
  const Scenario scenario = load_scenario(request.scenario);
  const TrainConfig base_config = load_train_config(request.config);
  if (request.figures) report::find_gnuplot();
  const fs::path dir = request.out;
  check_or_write_plan(dir, plan);
  // Two commands on one experiment would train the same runs twice over.
  const DirectoryLock lock(dir, "`auvtrack reproduce`");
  write_experiment_inputs(dir, plan, scenario, base_config);
  const std::vector<ExperimentRun> runs = plan_runs(plan, dir);

  const TrainingOptions training =
      experiment_training_options(request.jobs, request.plain_progress, hooks, plan.any_learning());
  if (!train_runs(runs, plan, dir, training)) return {};
  evaluate_runs(runs, scenario, plan,
                {request.plain_progress, hooks.load_learned_policy, hooks.load_best_policy});

  const nlohmann::json report = experiment_report_json(
      plan, dir, runs, scenario, report_context_now(reproduce_command_line(request)));
  write_file_atomically(dir / "report.json", report.dump(2) + "\n");
  std::string md = experiment_report_markdown(report, plan);
  if (request.figures) {
    md += draw_experiment_figures(dir, scenario, choose_figure3_run(report, runs),
                                  plan.any_learning());
  }
  write_file_atomically(dir / "report.md", md);
  report::write_html_report(dir);
  return {true, results_markdown_table(report["algorithms"])};
}

}  // namespace auvtrack
