// `auvtrack reproduce`: the paper's whole experiment in one resumable command
// (run_reproduce, src/eval/reproduce.h, describes the experiment directory).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "eval/reproduce.h"

namespace auvtrack::cli {

void register_reproduce(CLI::App& app) {
  auto r = std::make_shared<ReproduceRequest>();
  auto no_figures = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "Train, evaluate and report every algorithm over several seeds (resumable)");
  cmd->add_option("--scenario", r->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--algos", r->algorithms,
                  fmt::format("Comma-separated: {}", algorithm_list_help()))
      ->capture_default_str()
      ->check(name_list());
  add_integer_option(cmd, "--seeds", r->seeds, "Training seeds per learning algorithm (1..N)", 1,
                     100)
      ->capture_default_str();
  cmd->add_option("--budget", r->budget,
                  "quick (minutes; docs/reproduce.md) or paper (500 episodes per run)")
      ->check(CLI::IsMember({"quick", "paper"}))
      ->capture_default_str();
  cmd->add_option("--config", r->config, "Training config for every algorithm: preset or TOML")
      ->capture_default_str();
  cmd->add_option("--out", r->out, "Experiment directory (rerun the same command to resume)")
      ->required();
  const auto launcher = add_experiment_run_options(cmd, *r, *no_figures);
  add_evidence_options(cmd, *r, "0: the config's train.eval_every");
  cmd->callback([r, no_figures, launcher] {
    r->figures = !*no_figures;
    run_experiment_command(*launcher, [&](const ExperimentHooks& hooks) {
      const ReproduceOutcome outcome = run_reproduce(*r, hooks);
      if (outcome.finished) {
        std::cout << fmt::format("{}\nwrote {}/report.md and report.json\n", outcome.results_table,
                                 r->out);
      }
    });
  });
}

}  // namespace auvtrack::cli
