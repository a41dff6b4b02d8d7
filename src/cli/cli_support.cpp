#include "cli/cli_support.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "config/scenario_loader.h"
#include "config/train_config_loader.h"
#include "core/name_list.h"
#include "core/subprocess.h"
#include "env/observation_layout.h"
#include "eval/integer_option.h"
#include "eval/job_launcher.h"

#if AUVTRACK_HAVE_MPI
#include "cluster/mpi_session.h"
constexpr bool kBuiltWithMpi = true;
#else
constexpr bool kBuiltWithMpi = false;
#endif

#if AUVTRACK_HAVE_TORCH
#include "rl/learned_policy.h"
#include "rl/torch_threads.h"
#include "rl/trainer.h"
#endif

namespace auvtrack::cli {

CLI::Validator integer_in(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        if (const auto problem = integer_option_problem(text, min, max)) return *problem;
        text = std::to_string(parse_integer_option("", text, min, max));
        return {};
      },
      fmt::format("in [{}, {}]", min, max));
}

CLI::Validator name_list() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          parse_name_list("", text);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what()).substr(2);  // without the empty option name's ": "
        }
        return {};
      },
      "LIST");
}

CLI::Option* add_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& target,
                             const std::string& description) {
  return add_integer_option(cmd, name, target, description, 0, kMaxRunSeed);
}

CLI::Option* add_episode_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& target,
                                     const std::string& description) {
  return add_integer_option(cmd, name, target, description, 0,
                            std::numeric_limits<std::uint64_t>::max());
}

CLI::Option* add_time_option(CLI::App* cmd, double& target, const std::string& description) {
  const CLI::Validator finite_non_negative(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) ||
            value < 0.0) {
          return fmt::format("must be a finite number of seconds >= 0 (got '{}')", text);
        }
        return {};
      },
      ">= 0");
  return cmd->add_option("--time", target, description)
      ->check(finite_non_negative)
      ->capture_default_str();
}

CLI::Validator finite_in(double min, double max, const std::string& unit, bool min_exclusive) {
  // Above 0: from the smallest normal double (1e-320 is positive but subnormal).
  const double low = min_exclusive && min == 0.0 ? std::numeric_limits<double>::min() : min;
  const std::string range = fmt::format("in [{:g}, {:g}] {}", low, max, unit);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        const bool above = min_exclusive ? value > min && value >= low : value >= min;
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || !above ||
            !(value <= max)) {
          return fmt::format("must be a finite number {} (got '{}')", range, text);
        }
        return {};
      },
      range);
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "must name a folder (got '')" : std::string();
      },
      "PATH");
}

void add_force_flag(CLI::App* cmd, bool& force) {
  cmd->add_flag("--force", force,
                "Replace existing output files (without it, an existing output is refused)");
}

void check_output_path(const std::string& option, const std::filesystem::path& path, bool force) {
  if (path.empty() || force) return;
  std::error_code ignored;
  if (std::filesystem::exists(std::filesystem::symlink_status(path, ignored))) {
    throw std::invalid_argument(
        fmt::format("{}: '{}' already exists (pass --force to replace it)", option, path.string()));
  }
}

std::unique_ptr<AtomicOutputFile> open_trajectory_csv(const std::string& path) {
  if (path.empty()) return nullptr;
  auto file = std::make_unique<AtomicOutputFile>(path);
  write_trajectory_header(file->stream());
  return file;
}

std::string no_torch_message() {
  return "this auvtrack was built without LibTorch (AUVTRACK_WITH_TORCH=OFF); install "
         "libtorch-dev (scripts/install-deps.sh) and rebuild";
}

LearnedPolicyLoader learned_policy_loader(const std::string& policy_file) {
#if AUVTRACK_HAVE_TORCH
  rl::configure_single_threaded_math();
  return [policy_file](const std::filesystem::path& run_dir) {
    auto learned = rl::LearnedPolicy::load(run_dir, policy_file);
    LoadedPolicy loaded;
    loaded.scenario = learned->run().scenario;
    loaded.label = algorithm_name(learned->run().train.algorithm);
    loaded.policy = std::move(learned);
    return loaded;
  };
#else
  (void)policy_file;
  return {};
#endif
}

LoadedPolicy load_run_or_builtin(const std::string& run_dir, const std::string& policy,
                                 const std::string& scenario, const std::string& policy_file) {
  if (run_dir.empty()) return load_builtin_policy(policy, scenario);
  const LearnedPolicyLoader load = learned_policy_loader(policy_file);
  if (!load) throw std::runtime_error(no_torch_message());
  return load(run_dir);
}

Scenario transfer_scenario(const Scenario& trained_on, const std::string& scenario_argument,
                           const std::string& run) {
  Scenario target = load_scenario(scenario_argument);
  target.observation = trained_on.observation;
  const std::string difference = observation_layout_difference(trained_on, target);
  if (!difference.empty()) {
    throw std::invalid_argument(fmt::format("--scenario {}: the run '{}' cannot observe it: {}",
                                            scenario_argument, run, difference));
  }
  return target;
}

ExperimentHooks experiment_hooks() {
  ExperimentHooks hooks;
  hooks.load_learned_policy = learned_policy_loader();
  hooks.load_best_policy = learned_policy_loader(rl::kBestPolicyFile);
#if AUVTRACK_HAVE_TORCH
  rl::install_stop_handlers();
  hooks.stop_requested = [] { return rl::stop_requested(); };
#endif
  return hooks;
}

std::shared_ptr<LauncherRequest> add_launcher_options(CLI::App* cmd) {
  auto l = std::make_shared<LauncherRequest>();
  l->command = cmd;
  cmd->add_option("--launcher", l->launcher,
                  "Where trainings run: auto (mpi when started by mpirun with several ranks), "
                  "local, mpi (docs/cluster.md)")
      ->check(CLI::IsMember(launcher_names()))
      ->capture_default_str();
  add_integer_option(cmd, "--threads-per-rank", l->threads_per_rank,
                     "With --launcher mpi: trainings each rank runs at a time (each one thread)", 1,
                     64)
      ->capture_default_str();
  cmd->add_option("--rank-timeout", l->rank_timeout_s,
                  "With --launcher mpi: seconds of silence after which a rank counts as lost "
                  "and its trainings run elsewhere")
      ->check(finite_in(1.0, 86400.0, "s"))
      ->capture_default_str();
  return l;
}

void run_experiment_command(const LauncherRequest& launcher,
                            const std::function<void(const ExperimentHooks&)>& body) {
  const int world = mpi_world_size_from_environment();
  const LauncherKind kind = choose_launcher(launcher.launcher, world, kBuiltWithMpi);
  const auto given = [&](const char* name) {
    return launcher.command && launcher.command->count(name) > 0;
  };
  if (kind == LauncherKind::local) {
    for (const char* name : {"--threads-per-rank", "--rank-timeout"}) {
      if (given(name)) {
        throw std::invalid_argument(fmt::format(
            "{}: only with the MPI launcher (--launcher mpi, under mpirun); a local run sets "
            "its trainings at a time with --jobs",
            name));
      }
    }
    body(experiment_hooks());
    return;
  }
  if (given("--jobs")) {
    throw std::invalid_argument(
        "--jobs: the MPI launcher runs --threads-per-rank trainings on every rank instead");
  }
#if AUVTRACK_HAVE_MPI
  MpiSession session({launcher.threads_per_rank, launcher.rank_timeout_s, current_executable()});
  if (!session.is_coordinator()) {
    session.serve();
    return;
  }
  if (!mpi_recovery_enabled_from_environment()) {
    std::cerr << "note: Open MPI ends the whole job when a rank dies unless mpirun is given "
                 "--enable-recovery (a rerun of the same command resumes either way)\n";
  }
  ExperimentHooks hooks = experiment_hooks();
  hooks.launcher = session.launcher();
  body(hooks);
#endif
}

}  // namespace auvtrack::cli
