#include "eval/experiment_plan.h"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <sys/utsname.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/directory_lock.h"
#include "core/name_list.h"
#include "core/progress.h"
#include "core/run_file_names.h"
#include "core/subprocess.h"
#include "eval/experiment.h"
#include "eval/job_runner.h"
#include "report/figures.h"
#include "report/gnuplot.h"

namespace auvtrack {

namespace fs = std::filesystem;

nlohmann::json read_json_file(const fs::path& path, std::string_view what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be read", path.string()));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not {} ({})", path.string(), what, e.what()));
  }
}

std::vector<std::string> experiment_algorithm_names() {
  std::vector<std::string> names = learner_algorithm_names();
  names.insert(names.end(), classical_baseline_names().begin(), classical_baseline_names().end());
  return names;
}

std::optional<ExperimentLearner> experiment_learner(std::string_view name) {
  ExperimentLearner learner;
  if (name.ends_with(kWithoutGuidanceSuffix)) {
    name.remove_suffix(kWithoutGuidanceSuffix.size());
    learner.without_guidance = true;
  }
  const std::optional<Algorithm> algorithm = algorithm_from_name(name);
  if (!algorithm) return std::nullopt;
  learner.algorithm = *algorithm;
  return learner;
}

bool is_learning_algorithm(std::string_view name) { return experiment_learner(name).has_value(); }

std::string algorithm_list_help() {
  return fmt::format(
      "{}; a learner's name + '{}' (e.g. masac{}) trains it without the guidance "
      "observation",
      fmt::join(experiment_algorithm_names(), ", "), kWithoutGuidanceSuffix,
      kWithoutGuidanceSuffix);
}

std::vector<std::string> parse_algorithm_list(const std::string& list) {
  const std::vector<std::string>& baselines = classical_baseline_names();
  const std::vector<std::string> names = parse_name_list("--algos", list);
  for (const std::string& name : names) {
    if (!is_learning_algorithm(name) &&
        std::find(baselines.begin(), baselines.end(), name) == baselines.end()) {
      throw std::invalid_argument(
          fmt::format("--algos: unknown algorithm '{}' (known: {}, and a learner's name + '{}')",
                      name, fmt::join(experiment_algorithm_names(), ", "), kWithoutGuidanceSuffix));
    }
  }
  return names;
}

std::int64_t quick_budget_steps(Algorithm algorithm) {
  return learner_spec(algorithm).quick_budget_steps;
}

double ExperimentPlan::run_length(const std::string& algorithm) const {
  if (total_steps > 0) return static_cast<double>(total_steps);
  if (budget != "quick") return static_cast<double>(kPaperEpisodes);
  const std::optional<ExperimentLearner> learner = experiment_learner(algorithm);
  if (!learner) throw std::invalid_argument(fmt::format("'{}' does not train", algorithm));
  return static_cast<double>(quick_budget_steps(learner->algorithm));
}

bool ExperimentPlan::any_learning() const {
  return std::any_of(algorithms.begin(), algorithms.end(),
                     [](const std::string& a) { return is_learning_algorithm(a); });
}

nlohmann::json ExperimentPlan::to_json() const {
  nlohmann::json out = {
      {"scenario", scenario}, {"algorithms", algorithms},       {"seeds", seeds},
      {"budget", budget},     {"eval_episodes", eval_episodes}, {"eval_seed", eval_seed},
      {"config", config},     {"total_steps", total_steps}};
  // Only when asked, so that plans written before the key existed still match.
  if (train_evaluations > 0) out["train_evaluations"] = train_evaluations;
  return out;
}

void check_evidence_options(const ExperimentPlan& plan) {
  if (plan.train_evaluations < 0 || plan.best_actor_episodes < 0) {
    throw std::invalid_argument("--train-evaluations and --best-actor-episodes must be >= 0");
  }
  if (plan.train_evaluations > 0 && !plan.counts_steps()) {
    throw std::invalid_argument(
        "--train-evaluations: the budget counts episodes (500 per run), not decisions; set "
        "train.eval_every in the config instead, or use --budget quick or --total-steps");
  }
}

std::string experiment_evidence_arguments(int train_evaluations, int best_actor_episodes) {
  std::string out;
  if (train_evaluations > 0) out += fmt::format(" --train-evaluations {}", train_evaluations);
  if (best_actor_episodes > 0) out += fmt::format(" --best-actor-episodes {}", best_actor_episodes);
  return out;
}

std::vector<std::string> reported_policies(const ExperimentPlan& plan) {
  std::vector<std::string> out;
  for (const std::string& a : plan.algorithms) {
    out.push_back(a);
    if (plan.best_actor_episodes > 0 && is_learning_algorithm(a)) {
      out.push_back(a + std::string(kBestActorSuffix));
    }
  }
  return out;
}

std::string resolved_scenario_argument(const std::string& argument) {
  if (config_detail::looks_like_path(argument)) {
    return fs::absolute(argument).lexically_normal().string();
  }
  return argument;
}

void check_or_write_plan(const fs::path& dir, const ExperimentPlan& plan) {
  check_or_write_plan_json(dir, "plan.json", plan.to_json(), "reproduce");
}

void check_or_write_plan_json(const fs::path& dir, const std::string& file_name,
                              const nlohmann::json& wanted, const std::string& what) {
  const fs::path path = dir / file_name;
  if (fs::exists(path)) {
    const nlohmann::json found = read_json_file(path, fmt::format("a {} plan", what));
    for (const auto& [key, value] : wanted.items()) {
      if (!found.is_object() || !found.contains(key) || found[key] != value) {
        throw std::invalid_argument(fmt::format(
            "{} holds an experiment with {} = {}, not {}: rerun with the same options to resume "
            "it, or choose another --out",
            dir.string(), key,
            found.is_object() && found.contains(key) ? found[key].dump() : "(missing)",
            value.dump()));
      }
    }
    return;
  }
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw std::invalid_argument(
        fmt::format("{} exists and is not a {} directory (no {}): choose another --out",
                    dir.string(), what, file_name));
  }
  fs::create_directories(dir);
  write_file_atomically(path, wanted.dump(2) + "\n");
}

std::vector<ExperimentRun> plan_runs(const ExperimentPlan& plan, const fs::path& dir) {
  std::vector<ExperimentRun> runs;
  for (const std::string& algorithm : plan.algorithms) {
    if (!is_learning_algorithm(algorithm)) {
      runs.push_back({algorithm, 0, algorithm, dir / "runs" / algorithm});
      continue;
    }
    for (int k = 1; k <= plan.seeds; ++k) {
      const std::string name = fmt::format("{}-seed{}", algorithm, k);
      runs.push_back({algorithm, static_cast<std::uint64_t>(k), name, dir / "runs" / name});
    }
  }
  return runs;
}

std::vector<ExperimentRun> runs_to_train(const std::vector<ExperimentRun>& runs) {
  std::vector<ExperimentRun> pending;
  for (const ExperimentRun& run : runs) {
    if (run.learns() && !fs::exists(run.dir / "trained.json")) pending.push_back(run);
  }
  return pending;
}

std::vector<ExperimentRun> runs_to_evaluate(const std::vector<ExperimentRun>& runs) {
  std::vector<ExperimentRun> pending;
  for (const ExperimentRun& run : runs) {
    if (!fs::exists(run.dir / "eval.csv")) pending.push_back(run);
  }
  return pending;
}

TrainConfig run_train_config(const ExperimentPlan& plan, const TrainConfig& base,
                             Algorithm algorithm) {
  TrainConfig c = base;
  c.algorithm = algorithm;
  c.threads = 1;  // one core per run; --jobs runs share the machine
  if (plan.counts_steps()) {
    c.total_steps = static_cast<std::int64_t>(plan.run_length(algorithm_name(algorithm)));
    c.episodes = 1000000;  // the step budget decides
    if (plan.train_evaluations > 0) {
      c.eval_every = std::max<std::int64_t>(1, c.total_steps / plan.train_evaluations);
    }
  } else {
    c.total_steps = 0;
    c.episodes = kPaperEpisodes;
  }
  return c;
}

TrainConfig run_train_config(const ExperimentPlan& plan, const TrainConfig& base,
                             const std::string& policy) {
  const std::optional<ExperimentLearner> learner = experiment_learner(policy);
  if (!learner) throw std::invalid_argument(fmt::format("'{}' does not train", policy));
  TrainConfig c = run_train_config(plan, base, learner->algorithm);
  if (learner->without_guidance) c.guidance_observation = GuidanceObservationChoice::kOff;
  return c;
}

void write_experiment_inputs(const fs::path& dir, const ExperimentPlan& plan,
                             const Scenario& scenario, const TrainConfig& base) {
  write_file_atomically(dir / "scenario.toml", scenario_to_toml(scenario));
  fs::create_directories(dir / "configs");
  for (const std::string& name : plan.algorithms) {
    if (!is_learning_algorithm(name)) continue;
    write_file_atomically(dir / "configs" / (name + ".toml"),
                          train_config_to_toml(run_train_config(plan, base, name)));
  }
}

}  // namespace auvtrack
