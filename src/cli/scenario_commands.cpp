// `auvtrack scenarios`, `auvtrack field` and `auvtrack simulate`.
#include <fmt/core.h>
#include <fmt/ostream.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "cli/commands.h"
#include "config/scenario_loader.h"
#include "control/policy.h"
#include "core/atomic_file.h"
#include "env/tracking_env.h"
#include "eval/evaluate.h"
#include "eval/metrics_json.h"
#include "sim/current_field.h"

namespace auvtrack::cli {

void register_scenarios(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scenarios", "List the built-in scenario presets");
  cmd->callback([] {
    for (const PresetInfo& p : scenario_presets()) {
      fmt::print("{:<16} {}\n", p.name, p.description);
    }
  });
}

void register_field(CLI::App& app) {
  struct Options {
    std::string scenario = "paper";
    int grid = 0;
    double time_s = 0.0;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("field", "Write the ocean current on an N×N grid as CSV");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--grid", opt->grid, "Grid points per side (edges included), >= 2")->required();
  cmd->add_option("--time", opt->time_s, "Time [s] at which to sample the field, >= 0")
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Output CSV file")->required();
  cmd->callback([opt] {
    if (opt->grid < 2) {
      throw std::invalid_argument(fmt::format("--grid must be >= 2 (got {})", opt->grid));
    }
    if (!std::isfinite(opt->time_s) || opt->time_s < 0.0) {
      throw std::invalid_argument(
          fmt::format("--time must be finite and >= 0 (got {})", opt->time_s));
    }
    const Scenario scenario = load_scenario(opt->scenario);
    const CurrentField field(scenario.current);
    const CurrentField::Snapshot snapshot = field.at(opt->time_s);
    const double h = scenario.arena_half_width_m;
    AtomicOutputFile file(opt->out);
    std::ostream& out = file.stream();
    out << "x,y,u,v,speed,vorticity\n";
    for (int row = 0; row < opt->grid; ++row) {
      const double y = -h + 2.0 * h * row / (opt->grid - 1);
      for (int col = 0; col < opt->grid; ++col) {
        const double x = -h + 2.0 * h * col / (opt->grid - 1);
        const Vec2 u = snapshot.velocity({x, y});
        fmt::print(out, "{},{},{},{},{},{}\n", x, y, u.x, u.y, norm(u), snapshot.vorticity({x, y}));
      }
    }
    file.commit();
  });
}

void register_simulate(CLI::App& app) {
  struct Options {
    std::string scenario = "paper";
    std::string policy;
    std::uint64_t seed = 0;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("simulate", "Run one episode with a built-in policy");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--policy", opt->policy, "Built-in policy")
      ->required()
      ->check(CLI::IsMember(builtin_policy_names()));
  cmd->add_option("--seed", opt->seed, "Episode seed")->required();
  cmd->add_option("--out", opt->out, "Trajectory CSV (long format)");
  cmd->callback([opt] {
    const Scenario scenario = load_scenario(opt->scenario);
    TrackingEnv env(scenario);
    std::unique_ptr<Policy> policy = make_builtin_policy(opt->policy, scenario);
    std::unique_ptr<AtomicOutputFile> trajectory;
    if (!opt->out.empty()) {
      trajectory = std::make_unique<AtomicOutputFile>(opt->out);
      write_trajectory_header(trajectory->stream());
    }
    env.reset(opt->seed);
    policy->reset(env, opt->seed);
    if (trajectory) write_trajectory_rows(trajectory->stream(), env);
    std::vector<double> actions(env.num_agents());
    double team_return = 0.0;
    RewardTerms term_sums;
    while (!env.done()) {
      policy->act(env, actions);
      env.step(std::span<const double>(actions));
      team_return += env.rewards()[0];
      const RewardTerms& t = env.reward_terms();
      term_sums.approach += t.approach;
      term_sums.follow += t.follow;
      term_sums.collision += t.collision;
      term_sums.formation += t.formation;
      if (trajectory) write_trajectory_rows(trajectory->stream(), env);
    }
    if (trajectory) trajectory->commit();
    nlohmann::json result = episode_metrics_json(env.metrics());
    result["scenario"] = scenario.name;
    result["policy"] = opt->policy;
    result["seed"] = opt->seed;
    result["return_agent0"] = team_return;
    result["reward_terms"] = {{"approach", term_sums.approach},
                              {"follow", term_sums.follow},
                              {"collision", term_sums.collision},
                              {"formation", term_sums.formation}};
    std::cout << result.dump() << "\n";
  });
}

}  // namespace auvtrack::cli
