// `auvtrack scenarios`, `auvtrack instance`, `auvtrack field` and `auvtrack simulate`.
#include <fmt/core.h>

#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"
#include "config/tasks.h"
#include "config/train_config_loader.h"
#include "control/policy.h"
#include "control/rollout.h"
#include "core/atomic_file.h"
#include "eval/evaluate.h"
#include "eval/field_netcdf.h"
#include "eval/field_table.h"
#include "eval/registry.h"
#include "sim/instance_feasibility.h"

namespace auvtrack::cli {

void register_scenarios(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "scenarios",
      "List the built-in scenario presets ('suite': a task of `auvtrack suite`; 'random': a "
      "distribution of instances, docs/distributions.md)");
  cmd->callback([] {
    for (const PresetInfo& p : scenario_presets()) {
      const bool random = is_distribution(load_scenario(p.name));
      fmt::print("{:<24} {:<6} {:<6} {}\n", p.name, is_suite_task(p.name) ? "suite" : "",
                 random ? "random" : "", p.description);
    }
  });
  CLI::App* registry = app.add_subcommand(
      "registry", "Print the learners, policies, suite tasks and vehicle models (Markdown)");
  registry->callback([] { fmt::print("{}", registry_markdown()); });
}

// The episode seed an `instance` or `simulate` call names: --seed itself, or the seed of episode
// --episode of an evaluation with --eval-seed (control/rollout.h).
struct EpisodeSeedOptions {
  std::uint64_t seed = 0;
  std::uint64_t eval_seed = 0;
  int episode = 0;
};

void add_split_option(CLI::App* cmd, std::string& split, const std::string& what) {
  cmd->add_option("--split", split, what)
      ->check(CLI::IsMember({"test", "train"}))
      ->capture_default_str();
}

void register_instance(CLI::App& app) {
  struct Options {
    std::string scenario = "paper";
    EpisodeSeedOptions seeds;
    std::string split = "test";
    std::string out;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "instance",
      "Write the instance an episode draws from a scenario distribution as a fixed scenario TOML "
      "(docs/distributions.md): `simulate --scenario FILE --seed N` then replays that episode");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  CLI::Option* seed = add_episode_seed_option(cmd, "--seed", opt->seeds.seed, "Episode seed");
  CLI::Option* eval_seed =
      add_seed_option(cmd, "--eval-seed", opt->seeds.eval_seed,
                      "Instead of --seed: the evaluation seed of `eval --seed` (with --episode)");
  CLI::Option* episode = add_integer_option(
      cmd, "--episode", opt->seeds.episode,
      "With --eval-seed: the episode's number in that evaluation (from 0)", 0, 1 << 30);
  seed->excludes(eval_seed);
  eval_seed->needs(episode);
  episode->needs(eval_seed);
  add_split_option(cmd, opt->split, "Which instance stream: held-out test or train");
  cmd->add_option("--out", opt->out, "Output scenario TOML")->required();
  add_force_flag(cmd, opt->force);
  cmd->callback([opt, seed, eval_seed] {
    if (seed->count() == 0 && eval_seed->count() == 0) {
      throw std::invalid_argument("give --seed N, or --eval-seed S with --episode K");
    }
    check_output_path("--out", opt->out, opt->force);
    const std::uint64_t episode_seed =
        seed->count() > 0 ? opt->seeds.seed
                          : evaluation_episode_seed(opt->seeds.eval_seed, opt->seeds.episode);
    const Scenario scenario = load_scenario(opt->scenario);
    const InstanceSplit split = parse_split(opt->split);
    const InstanceDraw draw = draw_checked_instance(scenario, split, episode_seed);
    AtomicOutputFile file(opt->out);
    file.stream() << fmt::format(
        "# The {} instance of '{}' for episode seed {} ({} draw{}); replay the episode with\n"
        "#   auvtrack simulate --scenario FILE --seed {} --policy NAME\n",
        split_name(split), scenario.name, episode_seed, draw.attempts,
        draw.attempts == 1 ? "" : "s", episode_seed);
    file.stream() << scenario_to_toml(draw.scenario);
    file.commit();
    fmt::print("{}\n", episode_seed);
  });
}

void register_field(CLI::App& app) {
  struct Options {
    std::string scenario = "paper";
    int grid = 0;
    double time_s = 0.0;
    std::string format = "csv";
    int time_steps = 1;
    double time_step_s = 1.0;
    std::string out;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "field", "Write the ocean current on an N×N grid as CSV, or over time as CF NetCDF");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  add_integer_option(cmd, "--grid", opt->grid, "Grid points per side (edges included)",
                     kMinFieldGrid, kMaxFieldGrid)
      ->required();
  add_time_option(cmd, opt->time_s,
                  "Time [s] at which to sample the field (netcdf: the first), >= 0");
  cmd->add_option("--format", opt->format, "csv (one time) or netcdf (CF-1.8, docs/currents.md)")
      ->check(CLI::IsMember({"csv", "netcdf"}))
      ->capture_default_str();
  add_integer_option(cmd, "--time-steps", opt->time_steps,
                     "netcdf: samples in time, --time-step-s apart", 1, kMaxFieldTimeSteps)
      ->capture_default_str();
  cmd->add_option("--time-step-s", opt->time_step_s, "netcdf: seconds between time samples, > 0")
      ->check(finite_in(0.0, std::numeric_limits<double>::max(), "s", true))
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Output file")->required();
  add_force_flag(cmd, opt->force);
  cmd->callback([opt, cmd] {
    if (opt->format == "csv" &&
        (cmd->count("--time-steps") > 0 || cmd->count("--time-step-s") > 0)) {
      throw std::invalid_argument("--time-steps and --time-step-s need --format netcdf");
    }
    check_output_path("--out", opt->out, opt->force);
    const Scenario scenario = load_scenario(opt->scenario);
    if (opt->format == "netcdf") {
      write_field_netcdf(opt->out, scenario,
                         {.grid = opt->grid,
                          .start_time_s = opt->time_s,
                          .time_steps = opt->time_steps,
                          .time_step_s = opt->time_step_s});
      return;
    }
    AtomicOutputFile file(opt->out);
    write_field_csv(file.stream(), scenario, opt->time_s, opt->grid);
    file.commit();
  });
}

void register_simulate(CLI::App& app) {
  struct Options {
    std::string scenario = "paper";
    std::string policy;
    std::uint64_t seed = 0;
    std::string split = "test";
    std::string out;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("simulate", "Run one episode with a built-in policy");
  add_split_option(cmd, opt->split, "A distribution's instance stream: held-out test or train");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--policy", opt->policy, "Built-in policy")
      ->required()
      ->check(CLI::IsMember(builtin_policy_names()));
  add_episode_seed_option(cmd, "--seed", opt->seed, "Episode seed")->required();
  cmd->add_option("--out", opt->out, "Trajectory CSV (long format)");
  add_force_flag(cmd, opt->force);
  cmd->callback([opt] {
    check_output_path("--out", opt->out, opt->force);
    const LoadedPolicy loaded = load_builtin_policy(opt->policy, opt->scenario);
    const std::unique_ptr<AtomicOutputFile> trajectory = open_trajectory_csv(opt->out);
    const SimulatedEpisode episode =
        simulate_episode(loaded.scenario, *loaded.policy, opt->seed,
                         trajectory ? &trajectory->stream() : nullptr, parse_split(opt->split));
    if (trajectory) trajectory->commit();
    std::cout
        << simulated_episode_json(episode, loaded.scenario.name, opt->policy, opt->seed).dump()
        << "\n";
  });
}

}  // namespace auvtrack::cli
