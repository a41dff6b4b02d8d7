// `auvtrack sweep`: a grid or random search over [train] keys, every point trained and evaluated
// on every task, ranked, resumable (run_sweep, src/eval/sweep.h, describes the output directory).
#include <fmt/format.h>

#include <iostream>
#include <limits>
#include <memory>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "eval/sweep.h"

namespace auvtrack::cli {

void register_sweep(CLI::App& app) {
  auto r = std::make_shared<SweepRequest>();
  auto no_figures = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Hyperparameter sweep: train and evaluate every point of a grid or random search "
      "on every task, ranked (resumable; docs/sweep.md)");
  cmd->add_option("--config", r->config,
                  "The base training config every point overrides: preset or TOML file (its "
                  "`algorithm` is the learner)")
      ->capture_default_str();
  cmd->add_option("--grid", r->grid,
                  "KEY=V1,V2,... (repeatable): [train] key and TOML values; the points are the "
                  "Cartesian product, the first --grid varying slowest")
      ->allow_extra_args(false);
  cmd->add_option("--random", r->random,
                  "KEY=DIST (repeatable): uniform:LO:HI, loguniform:LO:HI, int:LO:HI or "
                  "choice:V1,V2,...")
      ->allow_extra_args(false);
  add_integer_option(cmd, "--samples", r->samples, "Random search: points to draw", 1,
                     kMaxSweepPoints);
  add_integer_option(
      cmd, "--search-seed", r->search_seed,
      fmt::format("Random search: seed of the draws (default {})", kDefaultSearchSeed), 0,
      std::numeric_limits<std::uint64_t>::max());
  cmd->add_option("--tasks", r->tasks, "Comma-separated presets or TOML files")
      ->capture_default_str()
      ->check(name_list());
  add_integer_option(cmd, "--seeds", r->seeds, "Training seeds per point and task (1..N)", 1, 100)
      ->capture_default_str();
  cmd->add_option("--budget", r->budget,
                  "quick (the reproduce quick budget per run) or full (500 episodes per run)")
      ->check(CLI::IsMember({"quick", "full"}))
      ->capture_default_str();
  cmd->add_option("--out", r->out, "Sweep directory (rerun the same command to resume)")
      ->required();
  const auto launcher = add_experiment_run_options(cmd, *r, *no_figures);
  cmd->callback([r, no_figures, launcher] {
    r->figures = !*no_figures;
    run_experiment_command(*launcher, [&](const ExperimentHooks& hooks) {
      const SweepOutcome outcome = run_sweep(*r, hooks);
      if (outcome.finished) {
        std::cout << fmt::format("{}\nwrote {}/sweep.md, sweep.json and best.toml\n",
                                 outcome.summary, r->out);
      }
    });
  });
}

}  // namespace auvtrack::cli
