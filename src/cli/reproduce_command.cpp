// `auvtrack reproduce`: the paper's whole experiment in one resumable command
// (run_reproduce, src/eval/reproduce.h, describes the experiment directory).
#include <fmt/format.h>

#include <iostream>
#include <limits>
#include <memory>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "eval/reproduce.h"

#if AUVTRACK_HAVE_TORCH
#include "rl/trainer.h"
#endif

namespace auvtrack::cli {

void register_reproduce(CLI::App& app) {
  auto r = std::make_shared<ReproduceRequest>();
  auto no_figures = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "Train, evaluate and report every algorithm over several seeds (resumable)");
  cmd->add_option("--scenario", r->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--algos", r->algorithms,
                  fmt::format("Comma-separated: {}", fmt::join(experiment_algorithm_names(), ", ")))
      ->capture_default_str();
  add_integer_option(cmd, "--seeds", r->seeds, "Training seeds per learning algorithm (1..N)", 1,
                     100)
      ->capture_default_str();
  cmd->add_option("--budget", r->budget,
                  "quick (minutes; docs/reproduce.md) or paper (500 episodes per run)")
      ->check(CLI::IsMember({"quick", "paper"}))
      ->capture_default_str();
  add_integer_option(cmd, "--eval-episodes", r->eval_episodes, "Evaluation episodes per policy", 1,
                     100000)
      ->capture_default_str();
  add_seed_option(cmd, "--eval-seed", r->eval_seed,
                  "Evaluation seed (episodes use their own seed domain, disjoint from training)")
      ->capture_default_str();
  cmd->add_option("--config", r->config, "Training config for every algorithm: preset or TOML")
      ->capture_default_str();
  add_integer_option(cmd, "--jobs", r->jobs, "Training runs at a time (each one thread)", 1, 64)
      ->capture_default_str();
  add_integer_option(cmd, "--total-steps", r->total_steps,
                     "Env decisions per training run, instead of the budget's (smoke tests, "
                     "custom budgets)",
                     1, std::numeric_limits<std::int64_t>::max());
  cmd->add_option("--out", r->out, "Experiment directory (rerun the same command to resume)")
      ->required();
  cmd->add_flag("--plain-progress", r->plain_progress, "Log lines instead of a progress bar");
  cmd->add_flag("--no-figures", *no_figures, "Skip the gnuplot figures");
  cmd->callback([r, no_figures] {
    r->figures = !*no_figures;
    ExperimentHooks hooks;
    hooks.load_learned_policy = learned_policy_loader();
#if AUVTRACK_HAVE_TORCH
    rl::install_stop_handlers();
    hooks.stop_requested = [] { return rl::stop_requested(); };
#endif
    const ReproduceOutcome outcome = run_reproduce(*r, hooks);
    if (outcome.finished) {
      std::cout << fmt::format("{}\nwrote {}/report.md and report.json\n", outcome.results_table,
                               r->out);
    }
  });
}

}  // namespace auvtrack::cli
