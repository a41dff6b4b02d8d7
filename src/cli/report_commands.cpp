// `auvtrack plot field|trajectory|curves|success` and `auvtrack render`: the figures of
// docs/figures.md, drawn by gnuplot.
#include <fmt/core.h>

#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "config/scenario_loader.h"
#include "control/policy.h"
#include "eval/evaluate.h"
#include "eval/field_table.h"
#include "report/figures.h"
#include "report/gnuplot.h"
#include "report/html_report.h"

namespace auvtrack::cli {

namespace {

// A figure's --out: F<extension>, replaced only with --force (its script and data beside it
// are replaced with it).
struct FigureOutput {
  std::string path;
  bool force = false;

  void add_options(CLI::App* cmd, const std::string& description) {
    cmd->add_option("--out", path, description)->required();
    add_force_flag(cmd, force);
  }
  void check(std::string_view extension) const {
    if (std::filesystem::path(path).extension() != extension) {
      throw std::invalid_argument(fmt::format("--out must end in {} (got '{}')", extension, path));
    }
    check_output_path("--out", path, force);
  }
};

constexpr const char* kFigureOut = "Output F.png (also F.svg, F.gp, F.*.dat)";

// Where the episode of `plot trajectory` and `render` comes from: exactly one of a trajectory
// CSV, a trained run or a built-in policy.
struct EpisodeSource {
  std::string trajectory;
  std::string run;
  std::string policy;
  std::string scenario = "paper";
  std::uint64_t seed = 1000;

  void add_options(CLI::App* cmd) {
    cmd->add_option("--trajectory", trajectory,
                    "Trajectory CSV (simulate --out, eval --trajectory)");
    cmd->add_option("--run", run, "Run directory: replay its trained policy");
    cmd->add_option("--policy", policy, "Built-in policy to replay")
        ->check(CLI::IsMember(builtin_policy_names()));
    cmd->add_option("--scenario", scenario, "Scenario for --trajectory and --policy")
        ->capture_default_str();
    add_seed_option(cmd, "--seed", seed, "Evaluation seed of the episode (as eval --episodes 1)")
        ->capture_default_str();
  }

  void validate(const CLI::App* cmd) const {
    if (!trajectory.empty() + !run.empty() + !policy.empty() != 1) {
      throw std::invalid_argument(
          "give exactly one of --trajectory F.csv, --run DIR, --policy NAME");
    }
    if (!run.empty() && cmd->count("--scenario") > 0) {
      throw std::invalid_argument(
          "--scenario applies to --trajectory and --policy; a run uses "
          "its own scenario");
    }
    if (!trajectory.empty() && cmd->count("--seed") > 0) {
      throw std::invalid_argument("--seed applies to --run and --policy, not to --trajectory");
    }
  }

  // The scenario and the episode: read from the CSV, or the first episode of
  // evaluate_policy (the one `eval --seed K --trajectory` writes).
  std::pair<Scenario, report::Trajectory> load() const {
    if (!trajectory.empty()) {
      return {load_scenario(scenario), report::read_trajectory_csv(trajectory)};
    }
    const LoadedPolicy loaded = load_run_or_builtin(run, policy, scenario);
    std::stringstream csv;
    write_trajectory_header(csv);
    evaluate_policy(loaded.scenario, *loaded.policy, 1, seed, &csv);
    return {loaded.scenario, report::parse_trajectory_csv(csv, "episode")};
  }
};

void register_plot_field(CLI::App* plot) {
  struct Options {
    std::string scenario = "paper";
    double time_s = 0.0;
    int grid = report::kDefaultFieldGrid;
    FigureOutput out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = plot->add_subcommand("field", "Fig. 2: the current field of a scenario");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  add_time_option(cmd, opt->time_s, "Time [s] of the field, >= 0");
  add_integer_option(cmd, "--grid", opt->grid, "Heatmap points per side", kMinFieldGrid,
                     kMaxFieldGrid)
      ->capture_default_str();
  opt->out.add_options(cmd, kFigureOut);
  cmd->callback([opt] {
    opt->out.check(".png");
    report::find_gnuplot();
    report::draw_field_figure(load_scenario(opt->scenario), opt->time_s, opt->grid, opt->out.path);
  });
}

void register_plot_trajectory(CLI::App* plot) {
  struct Options {
    EpisodeSource source;
    FigureOutput out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd =
      plot->add_subcommand("trajectory", "Fig. 3: target and AUV trajectories of one episode");
  opt->source.add_options(cmd);
  opt->out.add_options(cmd, kFigureOut);
  cmd->callback([opt, cmd] {
    opt->out.check(".png");
    opt->source.validate(cmd);
    report::find_gnuplot();
    const auto [scenario, trajectory] = opt->source.load();
    report::draw_trajectory_figure(scenario, trajectory, opt->out.path);
  });
}

void register_plot_curves(CLI::App* plot) {
  struct Options {
    std::string from;
    std::string metric = "return";
    int window = report::kDefaultSmoothingWindow;
    FigureOutput out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = plot->add_subcommand(
      "curves", "Fig. 4: training curves of DIR/runs/<algo>-seed<K>/metrics.csv, mean ± 95% CI");
  cmd->add_option("--from", opt->from, "Reproduce directory (holds runs/)")->required();
  cmd->add_option("--metric", opt->metric, "metrics.csv column (return, system_success, ...)")
      ->capture_default_str();
  add_integer_option(cmd, "--window", opt->window, "Moving-average window [episodes]", 1,
                     std::numeric_limits<int>::max())
      ->capture_default_str();
  opt->out.add_options(cmd, kFigureOut);
  cmd->callback([opt] {
    opt->out.check(".png");
    report::find_gnuplot();
    report::draw_training_curves(opt->from, opt->metric, opt->out.path, opt->window);
  });
}

void register_plot_success(CLI::App* plot) {
  struct Options {
    std::string report;
    FigureOutput out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = plot->add_subcommand(
      "success", "Fig. 5: per-AUV and system success per algorithm from a report.json");
  cmd->add_option("--report", opt->report, "report.json of `auvtrack reproduce`")->required();
  opt->out.add_options(cmd, kFigureOut);
  cmd->callback([opt] {
    opt->out.check(".png");
    report::find_gnuplot();
    report::draw_success_bars(opt->report, opt->out.path);
  });
}

void register_render(CLI::App& app) {
  struct Options {
    EpisodeSource source;
    int frame_every = 0;
    FigureOutput out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("render", "Animated GIF replay of one episode (gnuplot)");
  opt->source.add_options(cmd);
  add_integer_option(
      cmd, "--frame-every", opt->frame_every,
      fmt::format("Decisions per frame (0: at most {} frames)", report::kMaxGifFrames), 0,
      std::numeric_limits<int>::max())
      ->capture_default_str();
  opt->out.add_options(cmd, "Output F.gif (also F.gp, F.*.dat)");
  cmd->callback([opt, cmd] {
    opt->out.check(".gif");
    opt->source.validate(cmd);
    report::find_gnuplot();
    const auto [scenario, trajectory] = opt->source.load();
    report::render_episode_gif(scenario, trajectory, opt->out.path, opt->frame_every);
  });
}

// `auvtrack report --html DIR`: DIR/report.html from the folder's own files (docs/report.md).
void register_report_html(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Regenerate the self-contained report.html of a reproduce, suite or sweep folder");
  cmd->add_option("--html", *dir, "Results folder DIR: writes DIR/report.html")->required();
  cmd->callback([dir] {
    const std::filesystem::path out = report::write_html_report(*dir);
    fmt::print("wrote {}\n", out.string());
  });
}

}  // namespace

void register_report_commands(CLI::App& app) {
  CLI::App* plot = app.add_subcommand(
      "plot", "Draw a figure with gnuplot: F.png and F.svg, with its script F.gp and data beside");
  plot->require_subcommand(1);
  register_plot_field(plot);
  register_plot_trajectory(plot);
  register_plot_curves(plot);
  register_plot_success(plot);
  register_render(app);
  register_report_html(app);
}

}  // namespace auvtrack::cli
