// `auvtrack plot field|trajectory|curves|success` and `auvtrack render`: the figures of
// docs/figures.md, drawn by gnuplot.
#include <fmt/core.h>

#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "cli/commands.h"
#include "config/scenario_loader.h"
#include "config/train_config_loader.h"
#include "control/policy.h"
#include "eval/evaluate.h"
#include "report/figures.h"
#include "report/gnuplot.h"

#if AUVTRACK_HAVE_TORCH
#include "rl/learned_policy.h"
#include "rl/torch_threads.h"
#endif

namespace auvtrack::cli {

namespace {

void require_extension(const std::string& out, std::string_view extension) {
  if (std::filesystem::path(out).extension() != extension) {
    throw std::invalid_argument(fmt::format("--out must end in {} (got '{}')", extension, out));
  }
}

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
    cmd->add_option("--seed", seed, "Evaluation seed of the episode (as eval --episodes 1)")
        ->check(CLI::Range(std::uint64_t{0}, kMaxRunSeed))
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
    std::unique_ptr<Policy> actor;
    Scenario episode_scenario;
    if (!run.empty()) {
#if AUVTRACK_HAVE_TORCH
      rl::configure_single_threaded_math();
      auto learned = rl::LearnedPolicy::load(run);
      episode_scenario = learned->run().scenario;
      actor = std::move(learned);
#else
      throw std::runtime_error(
          "--run needs the learning code, and this auvtrack was built without LibTorch "
          "(AUVTRACK_WITH_TORCH=OFF); install libtorch-dev (scripts/install-deps.sh) and rebuild");
#endif
    } else {
      episode_scenario = load_scenario(scenario);
      actor = make_builtin_policy(policy, episode_scenario);
    }
    std::stringstream csv;
    write_trajectory_header(csv);
    evaluate_policy(episode_scenario, *actor, 1, seed, &csv);
    return {episode_scenario, report::parse_trajectory_csv(csv, "episode")};
  }
};

void register_plot_field(CLI::App* plot) {
  struct Options {
    std::string scenario = "paper";
    double time_s = 0.0;
    int grid = report::kDefaultFieldGrid;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = plot->add_subcommand("field", "Fig. 2: the current field of a scenario");
  cmd->add_option("--scenario", opt->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--time", opt->time_s, "Time [s] of the field, >= 0")->capture_default_str();
  cmd->add_option("--grid", opt->grid, "Heatmap points per side, >= 2")->capture_default_str();
  cmd->add_option("--out", opt->out, "Output F.png (also F.svg, F.gp, F.*.dat)")->required();
  cmd->callback([opt] {
    require_extension(opt->out, ".png");
    if (opt->grid < 2) {
      throw std::invalid_argument(fmt::format("--grid must be >= 2 (got {})", opt->grid));
    }
    if (!std::isfinite(opt->time_s) || opt->time_s < 0.0) {
      throw std::invalid_argument(
          fmt::format("--time must be finite and >= 0 (got {})", opt->time_s));
    }
    report::find_gnuplot();
    report::draw_field_figure(load_scenario(opt->scenario), opt->time_s, opt->grid, opt->out);
  });
}

void register_plot_trajectory(CLI::App* plot) {
  struct Options {
    EpisodeSource source;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd =
      plot->add_subcommand("trajectory", "Fig. 3: target and AUV trajectories of one episode");
  opt->source.add_options(cmd);
  cmd->add_option("--out", opt->out, "Output F.png (also F.svg, F.gp, F.*.dat)")->required();
  cmd->callback([opt, cmd] {
    require_extension(opt->out, ".png");
    opt->source.validate(cmd);
    report::find_gnuplot();
    const auto [scenario, trajectory] = opt->source.load();
    report::draw_trajectory_figure(scenario, trajectory, opt->out);
  });
}

void register_plot_curves(CLI::App* plot) {
  struct Options {
    std::string from;
    std::string metric = "return";
    int window = report::kDefaultSmoothingWindow;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = plot->add_subcommand(
      "curves", "Fig. 4: training curves of DIR/runs/<algo>-seed<K>/metrics.csv, mean ± 95% CI");
  cmd->add_option("--from", opt->from, "Reproduce directory (holds runs/)")->required();
  cmd->add_option("--metric", opt->metric, "metrics.csv column (return, system_success, ...)")
      ->capture_default_str();
  cmd->add_option("--window", opt->window, "Moving-average window [episodes], >= 1")
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Output F.png (also F.svg, F.gp, F.*.dat)")->required();
  cmd->callback([opt] {
    require_extension(opt->out, ".png");
    if (opt->window < 1) {
      throw std::invalid_argument(fmt::format("--window must be >= 1 (got {})", opt->window));
    }
    report::find_gnuplot();
    report::draw_training_curves(opt->from, opt->metric, opt->out, opt->window);
  });
}

void register_plot_success(CLI::App* plot) {
  struct Options {
    std::string report;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = plot->add_subcommand(
      "success", "Fig. 5: per-AUV and system success per algorithm from a report.json");
  cmd->add_option("--report", opt->report, "report.json of `auvtrack reproduce`")->required();
  cmd->add_option("--out", opt->out, "Output F.png (also F.svg, F.gp, F.*.dat)")->required();
  cmd->callback([opt] {
    require_extension(opt->out, ".png");
    report::find_gnuplot();
    report::draw_success_bars(opt->report, opt->out);
  });
}

void register_render(CLI::App& app) {
  struct Options {
    EpisodeSource source;
    int frame_every = 0;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("render", "Animated GIF replay of one episode (gnuplot)");
  opt->source.add_options(cmd);
  cmd->add_option("--frame-every", opt->frame_every,
                  fmt::format("Decisions per frame (0: at most {} frames)", report::kMaxGifFrames))
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Output F.gif (also F.gp, F.*.dat)")->required();
  cmd->callback([opt, cmd] {
    require_extension(opt->out, ".gif");
    opt->source.validate(cmd);
    report::find_gnuplot();
    const auto [scenario, trajectory] = opt->source.load();
    report::render_episode_gif(scenario, trajectory, opt->out, opt->frame_every);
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
}

}  // namespace auvtrack::cli
