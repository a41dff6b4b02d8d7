// What every `auvtrack` subcommand reads and writes the same way: whole-number options,
// output files and trained policies.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/atomic_file.h"
#include "core/run_file_names.h"
#include "eval/evaluate.h"
#include "eval/reproduce.h"

namespace auvtrack::cli {

// Checks a whole-number option (integer_option_problem: decimal digits only, in [min, max])
// and passes it on in plain decimal (CLI11 would read "010" as octal).
CLI::Validator integer_in(std::uint64_t min, std::uint64_t max);
// A comma-separated list option (core/name_list.h): an empty list, an empty entry or an entry
// given twice is refused (leaving the option out gives its default).
CLI::Validator name_list();

namespace detail {
template <class T>
struct OptionValue {
  using type = T;
};
template <class T>
struct OptionValue<std::optional<T>> {
  using type = T;
};
}  // namespace detail

// A whole-number option read into `target` (an unsigned or signed integer, or an optional of
// one), allowed values [min, max].
template <class T>
CLI::Option* add_integer_option(CLI::App* cmd, const std::string& name, T& target,
                                const std::string& description, std::uint64_t min,
                                std::uint64_t max) {
  using Value = typename detail::OptionValue<T>::type;
  static_assert(std::is_integral_v<Value>);
  if (max > static_cast<std::uint64_t>(std::numeric_limits<Value>::max())) {
    throw std::logic_error(name + ": the allowed range exceeds the option's type");
  }
  return cmd->add_option(name, target, description)->transform(integer_in(min, max));
}

// A seed option: [0, kMaxRunSeed] (a run file's TOML integer holds no more).
CLI::Option* add_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& target,
                             const std::string& description);
// An episode seed option: any 64-bit value [0, 2^64 − 1], as `instance --eval-seed S
// --episode k` prints them (evaluation_episode_seed), for the commands that play one episode
// and store its seed in no run file (`instance --seed`, `simulate --seed`).
CLI::Option* add_episode_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& target,
                                     const std::string& description);

// "--time": seconds, finite and >= 0.
CLI::Option* add_time_option(CLI::App* cmd, double& target, const std::string& description);
// A number in [min, max] (nan, inf and text refused), in `unit`; a bound of 0 excluded when
// `min_exclusive` (then the smallest accepted is the smallest normal double, so that a
// subnormal such as 1e-320 is refused with the same message).
CLI::Validator finite_in(double min, double max, const std::string& unit,
                         bool min_exclusive = false);
// A path that is not empty (--out '' would be the working directory's parent's "" entry).
CLI::Validator non_empty_path();

// The rule for every output file an option names: an existing path is replaced only with
// --force, otherwise the command refuses before doing any work. add_force_flag adds that
// flag; check_output_path applies the rule (an empty path means "not asked for").
void add_force_flag(CLI::App* cmd, bool& force);
void check_output_path(const std::string& option, const std::filesystem::path& path, bool force);

// A trajectory CSV (write_trajectory_header written) at `path`, or nullptr when it is empty.
std::unique_ptr<AtomicOutputFile> open_trajectory_csv(const std::string& path);

// "this auvtrack was built without LibTorch ...; install libtorch-dev ... and rebuild"
std::string no_torch_message();
// rl::LearnedPolicy::load of a run's `policy_file` (its last actor, policy.pt, or the best one
// evaluated during training, best_policy.pt) behind the library's loader type (single-threaded
// torch math set once here); an empty loader when built without LibTorch.
LearnedPolicyLoader learned_policy_loader(const std::string& policy_file = rl::kPolicyFile);
// The trained policy (`policy_file`) of `run_dir` when it is not empty, else the built-in
// `policy` on `scenario`; throws no_torch_message() for a run without the learning code.
LoadedPolicy load_run_or_builtin(const std::string& run_dir, const std::string& policy,
                                 const std::string& scenario,
                                 const std::string& policy_file = rl::kPolicyFile);

// A trained policy's transfer to `scenario_argument` (`eval --scenario`, `robustness
// --scenario`): that scenario with the run's observation settings. Throws std::invalid_argument
// naming the argument, `run` and the reason when the run's policy cannot observe it.
Scenario transfer_scenario(const Scenario& trained_on, const std::string& scenario_argument,
                           const std::string& run);

// Where an experiment command's trainings run: --launcher, --threads-per-rank, --rank-timeout
// (eval/job_launcher.h, cluster/mpi_session.h).
struct LauncherRequest {
  std::string launcher = "auto";
  int threads_per_rank = 1;
  double rank_timeout_s = 60.0;
  const CLI::App* command = nullptr;  // to tell options given from defaults
};
std::shared_ptr<LauncherRequest> add_launcher_options(CLI::App* cmd);

// The options every experiment command (reproduce, suite, sweep) shares, on the request fields
// of the same names: --eval-episodes, --eval-seed, --jobs, --total-steps, --plain-progress, and
// --no-figures into `no_figures` (the callback sets request.figures from it); plus the
// launcher's options, returned for run_experiment_command.
template <typename Request>
std::shared_ptr<LauncherRequest> add_experiment_run_options(CLI::App* cmd, Request& r,
                                                            bool& no_figures) {
  add_integer_option(cmd, "--eval-episodes", r.eval_episodes, "Evaluation episodes per policy", 1,
                     100000)
      ->capture_default_str();
  add_seed_option(cmd, "--eval-seed", r.eval_seed,
                  "Evaluation seed (episodes use their own seed domain, disjoint from training)")
      ->capture_default_str();
  add_integer_option(cmd, "--jobs", r.jobs, "Training runs at a time (each one thread)", 1, 64)
      ->capture_default_str();
  add_integer_option(cmd, "--total-steps", r.total_steps,
                     "Env decisions per training run, instead of the budget's (smoke tests, "
                     "custom budgets)",
                     1, std::numeric_limits<std::int64_t>::max());
  cmd->add_flag("--plain-progress", r.plain_progress, "Log lines instead of a progress bar");
  cmd->add_flag("--no-figures", no_figures, "Skip the gnuplot figures");
  return add_launcher_options(cmd);
}
// --train-evaluations and --best-actor-episodes of reproduce and suite (ExperimentPlan's fields;
// `evaluations_default` is the help's description of the default).
template <typename Request>
void add_evidence_options(CLI::App* cmd, Request& r, const std::string& evaluations_default) {
  add_integer_option(cmd, "--train-evaluations", r.train_evaluations,
                     "Evaluations during each learning run, at every run length / N decisions "
                     "(sample-efficiency curves, best_policy.pt; default " +
                         evaluations_default + ")",
                     0, 100000);
  add_integer_option(cmd, "--best-actor-episodes", r.best_actor_episodes,
                     "Re-evaluate each run's best evaluated actor (best_policy.pt) on this many "
                     "episodes and report it as <learner>@best (marl-eval's absolute metric: 10 x "
                     "--eval-episodes; needs evaluations during training)",
                     1, 1000000);
}
// The hooks of an experiment command: the learned-policy loader and, with LibTorch, the
// SIGINT/SIGTERM stop flag (its handlers installed here).
ExperimentHooks experiment_hooks();
// Runs an experiment command under its launcher: locally, body(experiment_hooks()); under MPI,
// rank 0 runs body with the MPI launcher in its hooks while the other ranks serve its jobs.
// Refuses what choose_launcher refuses, --jobs with MPI (--threads-per-rank sets the slots)
// and --threads-per-rank or --rank-timeout without it.
void run_experiment_command(const LauncherRequest& launcher,
                            const std::function<void(const ExperimentHooks&)>& body);

}  // namespace auvtrack::cli
