// `auvtrack suite`: every policy on every task of the suite with one training config,
// resumable (run_suite, src/eval/suite.h, describes the output directory).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "eval/suite.h"

namespace auvtrack::cli {

void register_suite(CLI::App& app) {
  auto r = std::make_shared<SuiteRequest>();
  auto no_figures = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "suite", "Train and evaluate every policy on every task of the suite (resumable)");
  cmd->add_option("--tasks", r->tasks,
                  fmt::format("Comma-separated presets or TOML files (default: the distribution "
                              "tasks {}; the fixed instances by name: {})",
                              fmt::join(suite_default_task_names(), ","),
                              fmt::join(suite_task_names(), ",")))
      ->check(name_list());
  cmd->add_option(
         "--algos", r->algorithms,
         fmt::format("Comma-separated (default: all but the variants): {}", algorithm_list_help()))
      ->check(name_list());
  add_integer_option(cmd, "--seeds", r->seeds, "Training seeds per learner and task (1..N)", 1, 100)
      ->capture_default_str();
  cmd->add_option("--budget", r->budget,
                  "quick (the reproduce quick budget per run) or full (500 episodes per run)")
      ->check(CLI::IsMember({"quick", "full"}))
      ->capture_default_str();
  cmd->add_option("--config", r->config,
                  "The one training config of every learner on every task: preset or TOML")
      ->capture_default_str();
  cmd->add_option("--out", r->out, "Suite directory (rerun the same command to resume)")
      ->check(non_empty_path())
      ->required();
  const auto launcher = add_experiment_run_options(cmd, *r, *no_figures);
  add_evidence_options(cmd, *r,
                       fmt::format("{} with a budget that counts decisions, else the config's "
                                   "train.eval_every",
                                   kSuiteTrainEvaluations));
  auto export_args = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--export", *export_args,
                  "FORMAT FILE: also write the run data for other tools; FORMAT marl-eval "
                  "(instadeepai/marl-eval's raw-data JSON, docs/evidence.md)")
      ->expected(2)
      ->type_name("FORMAT FILE");
  cmd->callback([r, no_figures, launcher, export_args] {
    r->figures = !*no_figures;
    if (!export_args->empty()) {
      if ((*export_args)[0] != "marl-eval") {
        throw CLI::ValidationError(
            "--export", fmt::format("'{}' is not a format: marl-eval", (*export_args)[0]));
      }
      if ((*export_args)[1].empty()) throw CLI::ValidationError("--export", "FILE is empty");
      r->export_marl_eval = (*export_args)[1];
    }
    run_experiment_command(*launcher, [&](const ExperimentHooks& hooks) {
      const SuiteOutcome outcome = run_suite(*r, hooks);
      if (outcome.finished) {
        std::cout << fmt::format("{}wrote {}/suite.md and suite.json\n", outcome.summary, r->out);
      }
    });
  });
}

}  // namespace auvtrack::cli
