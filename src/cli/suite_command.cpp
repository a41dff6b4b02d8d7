// `auvtrack suite`: every policy on every task of the suite with one training config,
// resumable (run_suite, src/eval/suite.h, describes the output directory).
#include <fmt/format.h>

#include <iostream>
#include <limits>
#include <memory>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "eval/suite.h"

#if AUVTRACK_HAVE_TORCH
#include "rl/trainer.h"
#endif

namespace auvtrack::cli {

void register_suite(CLI::App& app) {
  auto r = std::make_shared<SuiteRequest>();
  auto no_figures = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "suite", "Train and evaluate every policy on every task of the suite (resumable)");
  cmd->add_option("--tasks", r->tasks,
                  fmt::format("Comma-separated presets or TOML files (default: {})",
                              fmt::join(suite_task_names(), ",")));
  cmd->add_option("--algos", r->algorithms,
                  fmt::format("Comma-separated (default: all): {}",
                              fmt::join(experiment_algorithm_names(), ", ")));
  add_integer_option(cmd, "--seeds", r->seeds, "Training seeds per learner and task (1..N)", 1, 100)
      ->capture_default_str();
  cmd->add_option("--budget", r->budget,
                  "quick (the reproduce quick budget per run) or full (500 episodes per run)")
      ->check(CLI::IsMember({"quick", "full"}))
      ->capture_default_str();
  add_integer_option(cmd, "--eval-episodes", r->eval_episodes,
                     "Evaluation episodes per policy and task", 1, 100000)
      ->capture_default_str();
  add_seed_option(cmd, "--eval-seed", r->eval_seed,
                  "Evaluation seed (episodes use their own seed domain, disjoint from training)")
      ->capture_default_str();
  cmd->add_option("--config", r->config,
                  "The one training config of every learner on every task: preset or TOML")
      ->capture_default_str();
  add_integer_option(cmd, "--jobs", r->jobs, "Training runs at a time (each one thread)", 1, 64)
      ->capture_default_str();
  add_integer_option(cmd, "--total-steps", r->total_steps,
                     "Env decisions per training run, instead of the budget's (smoke tests, "
                     "custom budgets)",
                     1, std::numeric_limits<std::int64_t>::max());
  cmd->add_option("--out", r->out, "Suite directory (rerun the same command to resume)")
      ->required();
  cmd->add_flag("--plain-progress", r->plain_progress, "Log lines instead of a progress bar");
  cmd->add_flag("--no-figures", *no_figures, "Skip the gnuplot figure");
  cmd->callback([r, no_figures] {
    r->figures = !*no_figures;
    ExperimentHooks hooks;
    hooks.load_learned_policy = learned_policy_loader();
#if AUVTRACK_HAVE_TORCH
    rl::install_stop_handlers();
    hooks.stop_requested = [] { return rl::stop_requested(); };
#endif
    const SuiteOutcome outcome = run_suite(*r, hooks);
    if (outcome.finished) {
      std::cout << fmt::format("{}wrote {}/suite.md and suite.json\n", outcome.summary, r->out);
    }
  });
}

}  // namespace auvtrack::cli
