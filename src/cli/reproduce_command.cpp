// `auvtrack reproduce`: the paper's whole experiment in one resumable command. Every learning
// algorithm is trained for each seed (one `auvtrack train` child process per run, `--jobs`
// at a time: LibTorch keeps global state, and a process per run keeps runs independent and
// resumable), every policy is evaluated on the same evaluation episodes, and DIR/report.json,
// DIR/report.md and the figures are written from the per-episode results.
//
// DIR/plan.json            what was asked (a rerun must ask the same)
// DIR/scenario.toml        the resolved scenario every run trains and is evaluated on
// DIR/configs/<algo>.toml  the resolved training config of each algorithm
// DIR/runs/<algo>-seed<K>/ the run directories (config.toml, metrics.csv, checkpoints,
//                          policy.pt), plus trained.json once training finished,
//                          eval.csv (per-episode metrics) and trajectory.csv (episode 0)
// DIR/runs/lgvf/           eval.csv and trajectory.csv of the guidance-law baseline
// DIR/logs/<run>.log       each training process's output
// DIR/figures/             Fig. 2–5 (PNG, SVG, the gnuplot scripts and their data)
#include <fmt/chrono.h>
#include <fmt/core.h>
#include <sys/utsname.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cli/commands.h"
#include "config/scenario_loader.h"
#include "config/train_config_loader.h"
#include "control/policy.h"
#include "core/atomic_file.h"
#include "core/directory_lock.h"
#include "core/progress.h"
#include "core/subprocess.h"
#include "eval/evaluate.h"
#include "eval/experiment.h"
#include "report/figures.h"
#include "report/gnuplot.h"

#if AUVTRACK_HAVE_TORCH
#include "rl/learned_policy.h"
#include "rl/torch_threads.h"
#include "rl/trainer.h"
#endif

namespace auvtrack::cli {

namespace {

namespace fs = std::filesystem;

// The learners, then the classical controller.
const std::vector<std::string> kKnownAlgorithms = [] {
  std::vector<std::string> names = learner_algorithm_names();
  names.emplace_back("lgvf");
  return names;
}();
constexpr int kPaperEpisodes = 500;  // N of Table I

// The quick budget: env decisions per training run. MASAC gets what fits the 15-minute goal
// (200k decisions with the agent-centred critic, whose updates cost twice the joint one's;
// docs/reproduce.md has the measured times); MADDPG, which does not converge anyway, 60k;
// MAPPO, whose updates are cheap, 200k (under 1 min).
std::int64_t quick_budget_steps(const std::string& algorithm) {
  if (algorithm == "mappo") return 200000;  // on-policy: cheap updates, many samples
  if (algorithm == "masac") return 200000;
  return 60000;  // maddpg
}

struct Plan {
  std::string scenario_argument;
  std::vector<std::string> algorithms;
  int seeds = 5;
  std::string budget = "quick";
  int eval_episodes = 100;
  std::uint64_t eval_seed = 0;
  std::string config = "tuned";
  std::int64_t total_steps = 0;  // overrides the budget's length when > 0

  // Env decisions (quick, or an override) or episodes (paper) a run trains for.
  double run_length(const std::string& algorithm) const {
    if (total_steps > 0) return static_cast<double>(total_steps);
    return budget == "quick" ? static_cast<double>(quick_budget_steps(algorithm))
                             : static_cast<double>(kPaperEpisodes);
  }
  bool counts_steps() const { return total_steps > 0 || budget == "quick"; }

  nlohmann::json to_json() const {
    return {{"scenario", scenario_argument},
            {"algorithms", algorithms},
            {"seeds", seeds},
            {"budget", budget},
            {"eval_episodes", eval_episodes},
            {"eval_seed", eval_seed},
            {"config", config},
            {"total_steps", total_steps}};
  }
  bool is_learning(const std::string& a) const { return a != "lgvf"; }
};

struct TrainingJob {
  std::string algorithm;
  std::uint64_t seed = 0;
  fs::path dir;
  std::string name;  // "<algo>-seed<K>"
};

std::vector<std::string> split_algorithms(const std::string& list) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) throw std::invalid_argument("--algos: empty name in the list");
    bool known = false;
    for (const std::string& k : kKnownAlgorithms) known = known || k == item;
    if (!known) {
      throw std::invalid_argument(
          fmt::format("--algos: unknown algorithm '{}' (known: masac, maddpg, mappo, lgvf)", item));
    }
    if (!seen.insert(item).second) {
      throw std::invalid_argument(fmt::format("--algos: '{}' is listed twice", item));
    }
    out.push_back(item);
  }
  if (out.empty()) throw std::invalid_argument("--algos: no algorithm given");
  return out;
}

// Absolute path for a file argument, the preset name otherwise.
std::string resolved_scenario_argument(const std::string& argument) {
  if (argument.find('/') != std::string::npos || argument.ends_with(".toml")) {
    return fs::absolute(argument).lexically_normal().string();
  }
  return argument;
}

void check_or_write_plan(const fs::path& dir, const Plan& plan) {
  const fs::path path = dir / "plan.json";
  const nlohmann::json wanted = plan.to_json();
  if (fs::exists(path)) {
    std::ifstream in(path);
    nlohmann::json found;
    try {
      found = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      throw std::runtime_error(
          fmt::format("{}: not a reproduce plan ({})", path.string(), e.what()));
    }
    for (const auto& [key, value] : wanted.items()) {
      if (!found.contains(key) || found[key] != value) {
        throw std::invalid_argument(fmt::format(
            "{} holds an experiment with {} = {}, not {}: rerun with the same options to resume "
            "it, or choose another --out",
            dir.string(), key, found.contains(key) ? found[key].dump() : "(missing)",
            value.dump()));
      }
    }
    return;
  }
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw std::invalid_argument(fmt::format(
        "{} exists and is not a reproduce directory (no plan.json): choose another --out",
        dir.string()));
  }
  fs::create_directories(dir);
  write_file_atomically(path, wanted.dump(2) + "\n");
}

// Env decisions and episodes a run has logged (the last complete metrics.csv row).
std::pair<std::int64_t, int> run_progress(const fs::path& run_dir) {
  std::ifstream in(run_dir / "metrics.csv");
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  if (last.empty() || last.starts_with("episode")) return {0, 0};
  std::stringstream fields(last);
  std::string episode, steps;
  std::getline(fields, episode, ',');
  std::getline(fields, steps, ',');
  try {
    return {std::stoll(steps), std::stoi(episode)};
  } catch (const std::exception&) {
    return {0, 0};
  }
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.starts_with("model name")) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  long memory_kib = 0;
  std::ifstream meminfo("/proc/meminfo");
  while (std::getline(meminfo, line)) {
    if (line.starts_with("MemTotal:")) memory_kib = std::stol(line.substr(9));
  }
  utsname u{};
  ::uname(&u);
  return fmt::format("{}, {} cores, {:.0f} GiB, {} {}", cpu, std::thread::hardware_concurrency(),
                     memory_kib / 1048576.0, u.sysname, u.release);
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  return fmt::format("{:%Y-%m-%d %H:%M} UTC", tm);
}

#if AUVTRACK_HAVE_TORCH

// Trains every job that has not finished, `jobs` child processes at a time.
// Returns false when interrupted (SIGINT/SIGTERM): the runs checkpointed and a rerun resumes.
bool train_all(const std::vector<TrainingJob>& all_jobs, const Plan& plan, const fs::path& dir,
               int jobs, bool plain) {
  std::vector<TrainingJob> pending;
  for (const TrainingJob& job : all_jobs) {
    if (!fs::exists(job.dir / "trained.json")) pending.push_back(job);
  }
  if (pending.empty()) return true;
  fs::create_directories(dir / "logs");
  const fs::path self = current_executable();
  const auto fraction_of = [&](const TrainingJob& job) {
    const auto [steps, episodes] = run_progress(job.dir);
    const double done = plan.counts_steps() ? static_cast<double>(steps) : episodes;
    return std::min(1.0, done / plan.run_length(job.algorithm));
  };

  struct Active {
    TrainingJob job;
    ChildProcess process;
    std::chrono::steady_clock::time_point started;
  };
  std::vector<Active> active;
  std::size_t next = 0;
  int finished = static_cast<int>(all_jobs.size() - pending.size());
  const int total = static_cast<int>(all_jobs.size());
  ProgressReporter progress("training runs (permille)", 1000L * static_cast<long>(pending.size()),
                            plain);
  double completed_units = 0.0;
  bool stopping = false;
  std::string failure;
  while (!active.empty() || (next < pending.size() && !stopping && failure.empty())) {
    while (!stopping && failure.empty() && next < pending.size() &&
           static_cast<int>(active.size()) < jobs) {
      const TrainingJob& job = pending[next++];
      std::vector<std::string> argv = {self.string(), "train", "--plain-progress"};
      if (fs::exists(job.dir / "checkpoint.pt")) {
        argv.insert(argv.end(), {"--resume", job.dir.string()});
      } else {
        // A directory without a checkpoint holds nothing worth keeping (killed before its
        // first checkpoint): start that run over.
        fs::remove_all(job.dir);
        argv.insert(argv.end(), {"--scenario", (dir / "scenario.toml").string(), "--config",
                                 (dir / "configs" / (job.algorithm + ".toml")).string(), "--seed",
                                 std::to_string(job.seed), "--out", job.dir.string()});
      }
      const fs::path log = dir / "logs" / (job.name + ".log");
      {
        std::ofstream(log, std::ios::app)
            << fmt::format("# {} {}\n", utc_now(), fmt::join(argv, " "));
      }
      active.push_back({job, ChildProcess::start(argv, log), std::chrono::steady_clock::now()});
    }
    if (!stopping && rl::stop_requested()) {
      stopping = true;
      // A terminal's Ctrl-C reaches the children too; a SIGTERM to this process alone must
      // be passed on so that they checkpoint.
      for (Active& a : active) a.process.signal(SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::string status;
    double active_units = 0.0;
    for (auto it = active.begin(); it != active.end();) {
      const std::optional<int> code = it->process.poll();
      if (!code) {
        const double f = fraction_of(it->job);
        active_units += 1000.0 * f;
        status += fmt::format(" | {} {:.0f}%", it->job.name, 100.0 * f);
        ++it;
        continue;
      }
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
      if (*code != 0 && (stopping || rl::stop_requested())) {
        // Stopped before its signal handler was installed: nothing of it is lost that a
        // rerun does not redo (no checkpoint yet means a fresh start).
      } else if (*code != 0) {
        failure = fmt::format("training {} failed (exit status {}); see {}", it->job.name, *code,
                              (dir / "logs" / (it->job.name + ".log")).string());
        for (Active& a : active) a.process.signal(SIGTERM);
      } else if (!stopping && !rl::stop_requested()) {
        const auto [steps, episodes] = run_progress(it->job.dir);
        nlohmann::json marker = {
            {"env_steps", steps}, {"episodes", episodes}, {"wall_s_last_session", wall}};
        write_file_atomically(it->job.dir / "trained.json", marker.dump() + "\n");
        ++finished;
        completed_units += 1000.0;
      }
      it = active.erase(it);
    }
    progress.update(static_cast<std::int64_t>(completed_units + active_units),
                    fmt::format("{}/{} runs done{}", finished, total, status));
  }
  if (!failure.empty()) throw std::runtime_error(failure);
  if (stopping) {
    progress.finish(
        "interrupted: the running trainings saved checkpoints; rerun the same "
        "command to resume");
    return false;
  }
  progress.finish(fmt::format("training done: {}/{} runs", finished, total));
  return true;
}

#endif  // AUVTRACK_HAVE_TORCH

struct EvaluationJob {
  std::string algorithm;
  std::uint64_t seed = 0;  // training seed (0 for a fixed controller)
  fs::path dir;
};

// Evaluates every policy without an eval.csv, on two threads (each run owns its policy).
void evaluate_all(const std::vector<EvaluationJob>& all_jobs, const Scenario& scenario,
                  const Plan& plan, bool plain) {
  std::vector<EvaluationJob> pending;
  for (const EvaluationJob& job : all_jobs) {
    if (!fs::exists(job.dir / "eval.csv")) pending.push_back(job);
  }
  if (pending.empty()) return;
#if AUVTRACK_HAVE_TORCH
  rl::configure_single_threaded_math();
#endif
  std::atomic<std::size_t> next{0};
  std::atomic<int> done_episodes{0};
  std::mutex error_mutex;
  std::string error;
  const auto worker = [&] {
    for (std::size_t k = next++; k < pending.size(); k = next++) {
      const EvaluationJob& job = pending[k];
      try {
        std::unique_ptr<Policy> policy;
        // A learned policy runs on its run's scenario: the experiment's, plus the observation
        // elements its training config added (same physics, same episodes).
        const Scenario* episode_scenario = &scenario;
        if (job.algorithm == "lgvf") {
          policy = make_builtin_policy("lgvf", scenario);
        } else {
#if AUVTRACK_HAVE_TORCH
          auto learned = rl::LearnedPolicy::load(job.dir);
          episode_scenario = &learned->run().scenario;
          policy = std::move(learned);
#else
          throw std::runtime_error("this auvtrack was built without LibTorch");
#endif
        }
        fs::create_directories(job.dir);
        AtomicOutputFile trajectory(job.dir / "trajectory.csv");
        write_trajectory_header(trajectory.stream());
        EvaluationResult result;
        // Episode by episode (as evaluate_policy does) to count progress.
        for (int e = 0; e < plan.eval_episodes; ++e) {
          EvaluationResult one =
              evaluate_policy(*episode_scenario, *policy, 1, plan.eval_seed,
                              e == 0 ? &trajectory.stream() : nullptr, /*first_episode=*/e);
          result.episodes.push_back(std::move(one.episodes[0]));
          result.returns.push_back(one.returns[0]);
          ++done_episodes;
        }
        trajectory.commit();
        AtomicOutputFile csv(job.dir / "eval.csv");
        write_episode_csv(csv.stream(), result);
        csv.commit();
      } catch (const std::exception& e) {
        std::lock_guard lock(error_mutex);
        if (error.empty()) error = fmt::format("evaluating {}: {}", job.dir.string(), e.what());
        next = pending.size();
      }
    }
  };
  ProgressReporter progress("evaluation episodes",
                            static_cast<std::int64_t>(pending.size()) * plan.eval_episodes, plain);
  std::thread helper(worker);
  std::thread own(worker);
  while (next < pending.size() ||
         done_episodes < static_cast<int>(pending.size()) * plan.eval_episodes) {
    {
      std::lock_guard lock(error_mutex);
      if (!error.empty()) break;
    }
    progress.update(done_episodes, fmt::format("{} policies", pending.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  helper.join();
  own.join();
  if (!error.empty()) throw std::runtime_error(error);
  progress.finish(
      fmt::format("evaluated {} policies × {} episodes", pending.size(), plan.eval_episodes));
}

}  // namespace

void register_reproduce(CLI::App& app) {
  struct Args {
    std::string scenario = "paper";
    std::string algos = "masac,maddpg,mappo,lgvf";
    int seeds = 5;
    std::string budget = "quick";
    int eval_episodes = 100;
    std::uint64_t eval_seed = 2026;
    std::string config = "tuned";
    int jobs = 2;
    std::string out;
    bool plain = false;
    bool no_figures = false;
    std::int64_t total_steps = 0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "Train, evaluate and report every algorithm over several seeds (resumable)");
  cmd->add_option("--scenario", a->scenario, "Preset name or TOML file")->capture_default_str();
  cmd->add_option("--algos", a->algos, "Comma-separated: masac, maddpg, mappo, lgvf")
      ->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "Training seeds per learning algorithm (1..N)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--budget", a->budget,
                  "quick (minutes; docs/reproduce.md) or paper (500 episodes per run)")
      ->check(CLI::IsMember({"quick", "paper"}))
      ->capture_default_str();
  cmd->add_option("--eval-episodes", a->eval_episodes, "Evaluation episodes per policy")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--eval-seed", a->eval_seed,
                  "Evaluation seed (episodes use their own seed domain, disjoint from training)")
      ->capture_default_str();
  cmd->add_option("--config", a->config, "Training config for every algorithm: preset or TOML")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "Training runs at a time (each one thread)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--total-steps", a->total_steps,
                  "Env decisions per training run, instead of the budget's (smoke tests, custom "
                  "budgets)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", a->out, "Experiment directory (rerun the same command to resume)")
      ->required();
  cmd->add_flag("--plain-progress", a->plain, "Log lines instead of a progress bar");
  cmd->add_flag("--no-figures", a->no_figures, "Skip the gnuplot figures");
  cmd->callback([a] {
    if (a->eval_seed > kMaxRunSeed) {
      throw std::invalid_argument("--eval-seed must be below 2^63");
    }
    Plan plan;
    plan.scenario_argument = resolved_scenario_argument(a->scenario);
    plan.algorithms = split_algorithms(a->algos);
    plan.seeds = a->seeds;
    plan.budget = a->budget;
    plan.eval_episodes = a->eval_episodes;
    plan.eval_seed = a->eval_seed;
    plan.config = a->config;
    plan.total_steps = a->total_steps;
    bool any_learning = false;
    for (const std::string& algo : plan.algorithms)
      any_learning = any_learning || plan.is_learning(algo);
#if !AUVTRACK_HAVE_TORCH
    if (any_learning) {
      throw std::runtime_error(
          "this auvtrack was built without LibTorch: only --algos lgvf can run; install "
          "libtorch-dev (scripts/install-deps.sh) and rebuild");
    }
#endif
    // Everything that can be refused is refused before hours of training.
    const Scenario scenario = load_scenario(a->scenario);
    const TrainConfig base_config = load_train_config(a->config);
    if (!a->no_figures) report::find_gnuplot();
    const fs::path dir = a->out;
    check_or_write_plan(dir, plan);
    // Two commands on one experiment would train the same runs twice over.
    const DirectoryLock lock(dir, "`auvtrack reproduce`");
    write_file_atomically(dir / "scenario.toml", scenario_to_toml(scenario));
    fs::create_directories(dir / "configs");
    for (const std::string& algo : plan.algorithms) {
      if (!plan.is_learning(algo)) continue;
      TrainConfig c = base_config;
      c.algorithm = *algorithm_from_name(algo);
      c.threads = 1;  // one core per run; --jobs runs share the machine
      if (plan.counts_steps()) {
        c.total_steps = static_cast<std::int64_t>(plan.run_length(algo));
        c.episodes = 1000000;  // the step budget decides
      } else {
        c.total_steps = 0;
        c.episodes = kPaperEpisodes;
      }
      write_file_atomically(dir / "configs" / (algo + ".toml"), train_config_to_toml(c));
    }

    std::vector<TrainingJob> training;
    std::vector<std::pair<std::string, std::vector<std::uint64_t>>> strata;
    for (const std::string& algo : plan.algorithms) {
      std::vector<std::uint64_t> seeds;
      if (plan.is_learning(algo)) {
        for (int k = 1; k <= plan.seeds; ++k) {
          const auto seed = static_cast<std::uint64_t>(k);
          const std::string name = fmt::format("{}-seed{}", algo, seed);
          training.push_back({algo, seed, dir / "runs" / name, name});
          seeds.push_back(seed);
        }
      } else {
        seeds.push_back(0);
      }
      strata.emplace_back(algo, seeds);
    }
    const auto run_dir = [&](const std::string& algo, std::uint64_t seed) {
      return seed == 0 && algo == "lgvf" ? dir / "runs" / "lgvf"
                                         : dir / "runs" / fmt::format("{}-seed{}", algo, seed);
    };

#if AUVTRACK_HAVE_TORCH
    rl::install_stop_handlers();
    if (!train_all(training, plan, dir, a->jobs, a->plain)) return;
#else
    (void)training;
#endif
    std::vector<EvaluationJob> evaluations;
    for (const auto& [algo, seeds] : strata) {
      for (std::uint64_t seed : seeds) evaluations.push_back({algo, seed, run_dir(algo, seed)});
    }
    evaluate_all(evaluations, scenario, plan, a->plain);

    // The report, from the per-episode files alone.
    nlohmann::json algorithms = nlohmann::json::array();
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& [algo, seeds] : strata) {
      AlgorithmEvaluation evaluation{algo, {}};
      for (std::uint64_t seed : seeds) {
        const fs::path rd = run_dir(algo, seed);
        evaluation.seeds.push_back(
            {seed, read_episode_csv(rd / "eval.csv", plan.eval_episodes, scenario.num_auvs())});
        nlohmann::json run = {
            {"algorithm", algo}, {"seed", seed}, {"dir", fs::relative(rd, dir).string()}};
        if (fs::exists(rd / "trained.json")) {
          std::ifstream in(rd / "trained.json");
          run["training"] = nlohmann::json::parse(in);
          const auto [steps, episodes] = run_progress(rd);
          run["training"]["env_steps"] = steps;
          run["training"]["episodes"] = episodes;
        }
        runs.push_back(run);
      }
      algorithms.push_back(algorithm_report_json(evaluation));
    }
    // Fig. 3 shows the first algorithm of the list (the first learning one when there is
    // one), from its seed with the best mean per-AUV success: said so in the report.
    std::size_t shown = 0;
    for (std::size_t k = 0; k < strata.size(); ++k) {
      if (plan.is_learning(strata[k].first)) {
        shown = k;
        break;
      }
    }
    fs::path best_trajectory;
    std::string best_trajectory_label;
    double best_score = -1.0;
    for (std::size_t s = 0; s < strata[shown].second.size(); ++s) {
      double score = 0.0;
      for (const nlohmann::json& auv : algorithms[shown]["per_auv_success"]) {
        score += auv["per_seed"][s].is_number() ? auv["per_seed"][s].get<double>() : 0.0;
      }
      if (score > best_score) {
        best_score = score;
        const std::uint64_t seed = strata[shown].second[s];
        best_trajectory = run_dir(strata[shown].first, seed) / "trajectory.csv";
        best_trajectory_label =
            seed == 0 ? strata[shown].first : fmt::format("{} seed {}", strata[shown].first, seed);
      }
    }
    const std::string command = fmt::format(
        "auvtrack reproduce --scenario {} --algos {} --seeds {} --budget {} "
        "--eval-episodes {} --eval-seed {} --config {} --jobs {} --out {}",
        a->scenario, a->algos, a->seeds, a->budget, a->eval_episodes, a->eval_seed, a->config,
        a->jobs, a->out);
    nlohmann::json report = plan.to_json();
    report["scenario_name"] = scenario.name;
    report["command"] = command;
    report["date"] = utc_now();
    report["machine"] = machine_description();
    report["statistics"] =
        "mean over seeds x episodes with a 95% two-level bootstrap CI (2000 resamples, each "
        "redrawing the training seeds, then the episodes within each drawn seed); iqm = "
        "interquartile mean of the per-seed means";
    report["algorithms"] = algorithms;
    report["runs"] = runs;
    report["figure3_policy"] = best_trajectory_label;
    write_file_atomically(dir / "report.json", report.dump(2) + "\n");

    std::string md = fmt::format(
        "# auvtrack reproduce: {}\n\n"
        "- command: `{}`\n- date: {}\n- machine: {}\n- budget: {} ({}), training config `{}`, "
        "seeds 1..{}, {} evaluation episodes per policy (evaluation seed {}, disjoint from "
        "training)\n\n"
        "Mean over seeds × episodes with its 95% bootstrap CI over both levels (each resample "
        "redraws the training seeds, then the episodes within each drawn seed, so the interval "
        "shows the spread between seeds; a fixed controller has one seed). Success rates per "
        "NOTES §6.\n\n{}\n",
        scenario.name, command, report["date"].get<std::string>(),
        report["machine"].get<std::string>(), plan.budget,
        plan.total_steps > 0 ? fmt::format("{} env decisions per run", plan.total_steps)
        : plan.budget == "quick"
            ? fmt::format("env decisions per run: MASAC {}, MADDPG {}, MAPPO {}",
                          quick_budget_steps("masac"), quick_budget_steps("maddpg"),
                          quick_budget_steps("mappo"))
            : fmt::format("{} episodes per run", kPaperEpisodes),
        plan.config, plan.seeds, plan.eval_episodes, plan.eval_seed,
        results_markdown_table(algorithms));
    md +=
        "\n## Training runs\n\n| run | env decisions at its last finished episode | episodes | "
        "wall time (last session) |\n"
        "|---|---|---|---|\n";
    for (const nlohmann::json& run : runs) {
      if (!run.contains("training")) continue;
      const nlohmann::json& t = run["training"];
      md += fmt::format("| {} | {} | {} | {} |\n", run["dir"].get<std::string>(),
                        t["env_steps"].get<std::int64_t>(), t["episodes"].get<int>(),
                        ProgressReporter::format_duration(t["wall_s_last_session"].get<double>()));
    }
    if (!a->no_figures) {
      const fs::path figures = dir / "figures";
      fs::create_directories(figures);
      report::draw_field_figure(scenario, 0.0, report::kDefaultFieldGrid,
                                figures / "fig2_field.png");
      if (!best_trajectory.empty()) {
        report::draw_trajectory_figure(scenario, best_trajectory, figures / "fig3_trajectory.png");
      }
      if (any_learning) {
        report::draw_training_curves(dir, "return", figures / "fig4_curves.png");
      }
      report::draw_success_bars(dir / "report.json", figures / "fig5_success.png");
      md += fmt::format(
          "\n## Figures\n\n![Fig. 2 current field](figures/fig2_field.png)\n\n"
          "![Fig. 3 trajectories ({})](figures/fig3_trajectory.png)\n\n{}"
          "![Fig. 5 success rates](figures/fig5_success.png)\n",
          best_trajectory_label,
          any_learning ? "![Fig. 4 training curves](figures/fig4_curves.png)\n\n" : "");
    }
    write_file_atomically(dir / "report.md", md);
    std::cout << fmt::format("{}\nwrote {}/report.md and report.json\n",
                             results_markdown_table(algorithms), dir.string());
  });
}

}  // namespace auvtrack::cli
