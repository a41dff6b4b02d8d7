#include "eval/reproduce.h"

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
#include "core/directory_lock.h"
#include "core/progress.h"
#include "core/subprocess.h"
#include "eval/episode_replays.h"
#include "eval/experiment.h"
#include "eval/job_runner.h"
#include "report/csv.h"
#include "report/figures.h"
#include "report/gnuplot.h"
#include "report/html_report.h"
#include "rl/run_file_names.h"

namespace auvtrack {

namespace fs = std::filesystem;

namespace {

// trained.json and plan.json: the file's name and what is wrong in every error.
nlohmann::json read_json_file(const fs::path& path, std::string_view what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be read", path.string()));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not {} ({})", path.string(), what, e.what()));
  }
}

fs::path log_path(const fs::path& dir, const ExperimentRun& run) {
  return dir / "logs" / (run.name + ".log");
}

}  // namespace

std::string report_date_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  return fmt::format("{:%Y-%m-%d %H:%M} UTC", tm);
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

const std::vector<std::string>& classical_baseline_names() {
  static const std::vector<std::string> names = {"lgvf", "lgvf-current"};
  return names;
}

namespace {

// Why a training that ended by itself stopped, from its files: "stop_at_success" when its
// config stops at a success its last evaluation reached, else "budget" (its episodes or env
// decisions).
std::string training_stop_reason(const fs::path& run_dir) {
  const RunConfig run = load_run_config(run_dir.string());
  if (run.train.stop_at_success > 0.0) {
    const auto points = read_training_evaluations(run_dir);
    if (points && !points->empty() && points->back().mean_success >= run.train.stop_at_success) {
      return "stop_at_success";
    }
  }
  return "budget";
}

}  // namespace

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
  const auto known = [&](const std::string& name) {
    return is_learning_algorithm(name) ||
           std::find(baselines.begin(), baselines.end(), name) != baselines.end();
  };
  std::vector<std::string> out;
  std::set<std::string> seen;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) throw std::invalid_argument("--algos: empty name in the list");
    if (!known(item)) {
      throw std::invalid_argument(
          fmt::format("--algos: unknown algorithm '{}' (known: {}, and a learner's name + '{}')",
                      item, fmt::join(experiment_algorithm_names(), ", "), kWithoutGuidanceSuffix));
    }
    if (!seen.insert(item).second) {
      throw std::invalid_argument(fmt::format("--algos: '{}' is listed twice", item));
    }
    out.push_back(item);
  }
  if (out.empty()) throw std::invalid_argument("--algos: no algorithm given");
  return out;
}

std::int64_t quick_budget_steps(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kMasac:
      return 200000;
    case Algorithm::kMappo:
      return 200000;  // on-policy: cheap updates, many samples
    case Algorithm::kMaddpg:
    case Algorithm::kMatd3:
      return 60000;
  }
  throw std::invalid_argument("quick_budget_steps: unknown algorithm");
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
  return {{"scenario", scenario}, {"algorithms", algorithms},       {"seeds", seeds},
          {"budget", budget},     {"eval_episodes", eval_episodes}, {"eval_seed", eval_seed},
          {"config", config},     {"total_steps", total_steps}};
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

std::vector<std::string> training_arguments(const ExperimentRun& run, const fs::path& dir) {
  std::vector<std::string> args = {"train", "--plain-progress"};
  if (fs::exists(run.dir / rl::kCheckpointFile)) {
    args.insert(args.end(), {"--resume", run.dir.string()});
  } else {
    args.insert(args.end(), {"--scenario", (dir / "scenario.toml").string(), "--config",
                             (dir / "configs" / (run.algorithm + ".toml")).string(), "--seed",
                             std::to_string(run.seed), "--out", run.dir.string()});
  }
  return args;
}

TrainingProgress read_training_progress(const fs::path& run_dir) {
  const fs::path path = run_dir / rl::kMetricsFile;
  std::ifstream in(path);
  if (!in) return {};
  // Only rows ending in a newline count: the trainer may be writing the last one.
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string last;
  int last_line = 0;
  int line_number = 0;
  for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string::npos;
       begin = end + 1) {
    ++line_number;
    if (end > begin) {
      last = text.substr(begin, end - begin);
      last_line = line_number;
    }
  }
  if (last.empty() || last.starts_with("episode")) return {};
  const auto fail = [&] {
    return std::runtime_error(fmt::format(
        "{}:{}: expected a row starting with the episode and env_steps integers, found '{}'",
        path.string(), last_line, last));
  };
  TrainingProgress progress;
  const char* const stop = last.data() + last.size();
  auto r = std::from_chars(last.data(), stop, progress.episodes);
  if (r.ec != std::errc{} || r.ptr == stop || *r.ptr != ',') throw fail();
  r = std::from_chars(r.ptr + 1, stop, progress.env_steps);
  if (r.ec != std::errc{} || (r.ptr != stop && *r.ptr != ',')) throw fail();
  return progress;
}

namespace {

// The training progress of an experiment, one bar for every run, shared by the workers.
class TrainingBoard {
 public:
  TrainingBoard(int total_runs, int pending_runs, bool plain)
      : total_(total_runs),
        finished_(total_runs - pending_runs),
        progress_("training runs (permille)", 1000L * pending_runs, plain) {}

  void started(const std::string& name) {
    std::lock_guard lock(mutex_);
    active_.push_back({name, 0.0});
  }
  void update(const std::string& name, double fraction) {
    std::lock_guard lock(mutex_);
    for (Active& a : active_) {
      if (a.name == name) a.fraction = fraction;
    }
    redraw();
  }
  void ended(const std::string& name, bool finished) {
    std::lock_guard lock(mutex_);
    std::erase_if(active_, [&](const Active& a) { return a.name == name; });
    if (finished) {
      ++finished_;
      completed_units_ += 1000.0;
    }
    redraw();
  }
  void note(const std::string& message) {
    std::lock_guard lock(mutex_);
    progress_.note(message);
  }
  void finish(const std::string& message) {
    std::lock_guard lock(mutex_);
    progress_.finish(message);
  }
  int finished() const { return finished_; }

 private:
  struct Active {
    std::string name;
    double fraction;
  };
  void redraw() {
    std::string status;
    double active_units = 0.0;
    for (const Active& a : active_) {
      active_units += 1000.0 * a.fraction;
      status += fmt::format(" | {} {:.0f}%", a.name, 100.0 * a.fraction);
    }
    progress_.update(static_cast<std::int64_t>(completed_units_ + active_units),
                     fmt::format("{}/{} runs done{}", finished_, total_, status));
  }

  std::mutex mutex_;
  int total_;
  int finished_;
  double completed_units_ = 0.0;
  std::vector<Active> active_;
  ProgressReporter progress_;
};

}  // namespace

std::vector<TrainingJob> training_jobs(const std::vector<ExperimentRun>& runs,
                                       const ExperimentPlan& plan, const fs::path& dir,
                                       const std::string& label_prefix) {
  std::vector<TrainingJob> jobs;
  for (const ExperimentRun& run : runs_to_train(runs)) {
    jobs.push_back({run, &plan, dir, label_prefix + run.name});
  }
  return jobs;
}

void ExperimentBatch::add(const fs::path& dir, const ExperimentPlan& plan, const Scenario& scenario,
                          const TrainConfig& config, const std::string& label_prefix) {
  check_or_write_plan(dir, plan);
  write_experiment_inputs(dir, plan, scenario, config);
  dirs.push_back(dir);
  runs.push_back(plan_runs(plan, dir));
  for (const ExperimentRun& run : runs.back()) learning_runs += run.learns() ? 1 : 0;
  for (TrainingJob& job : training_jobs(runs.back(), plan, dir, label_prefix)) {
    jobs.push_back(std::move(job));
  }
}

TrainingOptions experiment_training_options(int jobs, bool plain_progress,
                                            const ExperimentHooks& hooks, bool any_learning) {
  return {jobs, plain_progress, hooks.stop_requested,
          any_learning ? current_executable() : fs::path(), hooks.launcher};
}

bool train_runs(const std::vector<ExperimentRun>& runs, const ExperimentPlan& plan,
                const fs::path& dir, const TrainingOptions& options) {
  int learning_runs = 0;
  for (const ExperimentRun& run : runs) learning_runs += run.learns() ? 1 : 0;
  return train_jobs(training_jobs(runs, plan, dir), learning_runs, options);
}

bool train_jobs(const std::vector<TrainingJob>& jobs, int total_runs,
                const TrainingOptions& options) {
  if (jobs.empty()) return true;
  // Longest first: the last runs to start are the short ones, so the slots finish together.
  std::vector<TrainingJob> pending = jobs;
  std::stable_sort(pending.begin(), pending.end(), [](const TrainingJob& a, const TrainingJob& b) {
    return a.plan->run_length(a.run.algorithm) > b.plan->run_length(b.run.algorithm);
  });
  const auto stop_requested = [&] { return options.stop_requested && options.stop_requested(); };
  for (const TrainingJob& job : pending) fs::create_directories(job.experiment_dir / "logs");
  const std::shared_ptr<JobLauncher> launcher =
      options.launcher ? options.launcher : local_launcher(options.jobs, options.executable);
  TrainingBoard board(total_runs, static_cast<int>(pending.size()), options.plain_progress);
  JobRunner runner(launcher->slots());
  // One attempt of a job; nothing when its slot was lost before it ended.
  const auto attempt = [&](const TrainingJob& job) -> std::optional<JobEnd> {
    const ExperimentRun& run = job.run;
    const ExperimentPlan& plan = *job.plan;
    const fs::path& dir = job.experiment_dir;
    // A directory without a checkpoint holds nothing worth keeping (killed before its first
    // checkpoint): that run starts over.
    if (!fs::exists(run.dir / rl::kCheckpointFile)) fs::remove_all(run.dir);
    const std::vector<std::string> args = training_arguments(run, dir);
    std::unique_ptr<LaunchedJob> handle = launcher->start(args, log_path(dir, run));
    const std::string label = launcher->slots() > 1 && handle->place() != "here"
                                  ? fmt::format("{} ({})", job.label, handle->place())
                                  : job.label;
    {
      std::ofstream(log_path(dir, run), std::ios::app) << fmt::format(
          "# {} [{}] auvtrack {}\n", report_date_now(), handle->place(), fmt::join(args, " "));
    }
    board.started(label);
    bool signalled = false;
    std::optional<JobEnd> end;
    while (!(end = handle->poll())) {
      if (!signalled && (stop_requested() || runner.cancelled())) {
        // A terminal's Ctrl-C reaches local children too; a SIGTERM to this process alone (or
        // another run's failure) must be passed on so that they checkpoint.
        handle->request_stop();
        signalled = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      double fraction = 0.0;
      try {
        const TrainingProgress p = read_training_progress(run.dir);
        const double done = plan.counts_steps() ? static_cast<double>(p.env_steps) : p.episodes;
        fraction = std::min(1.0, done / plan.run_length(run.algorithm));
      } catch (const std::runtime_error&) {
        // Shown as 0% here; the report reads the file again and names what is wrong.
      }
      board.update(label, fraction);
    }
    if (!end->completed) {
      board.ended(label, false);
      board.note(fmt::format("{}: lost with {}; it runs again in another slot", job.label,
                             handle->place()));
      return std::nullopt;
    }
    const bool stopped = signalled || stop_requested();
    board.ended(label, !stopped && end->exit_status == 0);
    if (const std::string summary = handle->place_summary(); !summary.empty()) board.note(summary);
    return end;
  };
  const auto train_one = [&](int k) {
    const TrainingJob& job = pending[static_cast<std::size_t>(k)];
    const ExperimentRun& run = job.run;
    const fs::path& dir = job.experiment_dir;
    const auto started = std::chrono::steady_clock::now();
    std::optional<JobEnd> end;
    while (!(end = attempt(job))) {
      // The lost process's training may still be saving its checkpoint (its parent's death
      // sends it SIGTERM): the next attempt starts once it has let go of the run folder.
      while (DirectoryLock::is_held(run.dir) && !stop_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
      if (stop_requested()) return;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    // A run that was told to stop exits like a finished one (0, after its checkpoint), or
    // nonzero when the signal came before its handler: either way a rerun resumes it.
    const bool stopped = runner.cancelled() || stop_requested();
    if (end->exit_status != 0 && !stopped) {
      throw std::runtime_error(fmt::format("training {} failed (exit status {}); see {}", job.label,
                                           end->exit_status, log_path(dir, run).string()));
    }
    if (!stopped) {
      const TrainingProgress p = read_training_progress(run.dir);
      const nlohmann::json marker = {{"env_steps", p.env_steps},
                                     {"episodes", p.episodes},
                                     {"wall_s_last_session", wall},
                                     {"stop_reason", training_stop_reason(run.dir)}};
      write_file_atomically(run.dir / "trained.json", marker.dump() + "\n");
    }
  };
  runner.run(static_cast<int>(pending.size()), train_one, stop_requested);
  if (stop_requested()) {
    board.finish(
        "interrupted: the running trainings saved checkpoints; rerun the same "
        "command to resume");
    return false;
  }
  for (const std::string& line : launcher->status_lines()) board.note(line);
  board.finish(fmt::format("training done: {}/{} runs", board.finished(), total_runs));
  return true;
}

void evaluate_runs(const std::vector<ExperimentRun>& runs, const Scenario& scenario,
                   const ExperimentPlan& plan, const EvaluationOptions& options) {
  const std::vector<ExperimentRun> pending = runs_to_evaluate(runs);
  if (pending.empty()) return;
  std::mutex progress_mutex;
  std::int64_t done_episodes = 0;
  ProgressReporter progress("evaluation episodes",
                            static_cast<std::int64_t>(pending.size()) * plan.eval_episodes,
                            options.plain_progress);
  const EpisodeProgress count_episode = [&](int) {
    std::lock_guard lock(progress_mutex);
    progress.update(++done_episodes, fmt::format("{} policies", pending.size()));
  };
  const auto evaluate_one = [&](int k) {
    const ExperimentRun& run = pending[static_cast<std::size_t>(k)];
    try {
      LoadedPolicy loaded;
      if (run.learns()) {
        if (!options.load_learned_policy) {
          throw std::runtime_error("this auvtrack was built without LibTorch");
        }
        loaded = options.load_learned_policy(run.dir);
      } else {
        loaded = {make_builtin_policy(run.algorithm, scenario), scenario, run.algorithm};
      }
      fs::create_directories(run.dir);
      AtomicOutputFile trajectory(run.dir / "trajectory.csv");
      write_trajectory_header(trajectory.stream());
      const EvaluationResult result =
          evaluate_policy(loaded.scenario, *loaded.policy, plan.eval_episodes, plan.eval_seed,
                          &trajectory.stream(), 0, count_episode);
      trajectory.commit();
      write_replay_trajectories(run.dir, loaded.scenario, *loaded.policy, plan.eval_seed, result);
      AtomicOutputFile csv(run.dir / "eval.csv");
      write_episode_csv(csv.stream(), result);
      csv.commit();
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("evaluating {}: {}", run.dir.string(), e.what()));
    }
  };
  JobRunner(kEvaluationThreads).run(static_cast<int>(pending.size()), evaluate_one);
  progress.finish(
      fmt::format("evaluated {} policies × {} episodes", pending.size(), plan.eval_episodes));
}

// ---------------------------------------------------------------------------------------------
// Time to success

std::optional<std::vector<TrainingEvaluationPoint>> read_training_evaluations(
    const fs::path& run_dir) {
  const fs::path path = run_dir / rl::kEvaluationsFile;
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) {
    throw std::runtime_error(fmt::format("{}: cannot be read or is empty", path.string()));
  }
  const std::vector<std::string_view> header = report::split_csv_line(line);
  const auto column = [&](std::string_view name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw std::runtime_error(fmt::format("{}:1: no '{}' column", path.string(), name));
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t decisions = column("decisions"), wall = column("wall_s"),
                    success = column("mean_success");
  std::vector<TrainingEvaluationPoint> points;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = report::split_csv_line(line);
    if (fields.size() != header.size()) {
      throw std::runtime_error(fmt::format("{}:{}: {} fields, the header has {}", path.string(),
                                           number, fields.size(), header.size()));
    }
    const std::optional<double> d = report::parse_number(fields[decisions]);
    const std::optional<double> w = report::parse_number(fields[wall]);
    const std::optional<double> m = report::parse_number(fields[success]);
    if (!d || !w || !m || !std::isfinite(*d) || !std::isfinite(*w) || !std::isfinite(*m)) {
      throw std::runtime_error(fmt::format(
          "{}:{}: decisions, wall_s and mean_success must be numbers", path.string(), number));
    }
    points.push_back({static_cast<std::int64_t>(*d), *w, *m});
  }
  return points;
}

std::optional<TrainingEvaluationPoint> first_success(
    const std::vector<TrainingEvaluationPoint>& points, double threshold) {
  for (const TrainingEvaluationPoint& p : points) {
    if (p.mean_success >= threshold) return p;
  }
  return std::nullopt;
}

TimeSpread time_spread(const std::vector<std::optional<double>>& times) {
  TimeSpread spread;
  spread.runs = static_cast<int>(times.size());
  std::vector<double> reached;
  for (const std::optional<double>& t : times) {
    if (t) reached.push_back(*t);
  }
  std::sort(reached.begin(), reached.end());
  spread.reached = static_cast<int>(reached.size());
  if (reached.empty()) return spread;
  spread.min = reached.front();
  if (spread.reached == spread.runs) spread.max = reached.back();
  // Sorted with the unreached last: the median's one or two middle entries must be reached.
  const std::size_t n = times.size(), upper = n / 2, lower = (n - 1) / 2;
  if (upper < reached.size()) spread.median = 0.5 * (reached[lower] + reached[upper]);
  return spread;
}

nlohmann::json time_spread_json(const TimeSpread& spread) {
  const auto value = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"runs", spread.runs},
          {"reached", spread.reached},
          {"median", value(spread.median)},
          {"min", value(spread.min)},
          {"max", value(spread.max)}};
}

nlohmann::json experiment_report_json(const ExperimentPlan& plan, const fs::path& dir,
                                      const std::vector<ExperimentRun>& runs,
                                      const Scenario& scenario, const ReportContext& context) {
  nlohmann::json algorithms = nlohmann::json::array();
  nlohmann::json runs_json = nlohmann::json::array();
  for (const std::string& algorithm : plan.algorithms) {
    AlgorithmEvaluation evaluation{algorithm, {}};
    std::vector<std::optional<double>> success_wall_s, success_decisions;
    for (const ExperimentRun& run : runs) {
      if (run.algorithm != algorithm) continue;
      evaluation.seeds.push_back(
          {run.seed,
           read_episode_csv(run.dir / "eval.csv", plan.eval_episodes, scenario.num_auvs())});
      nlohmann::json entry = {{"algorithm", algorithm},
                              {"seed", run.seed},
                              {"dir", fs::relative(run.dir, dir).string()}};
      if (fs::exists(run.dir / "trained.json")) {
        nlohmann::json training = read_json_file(run.dir / "trained.json", "a training marker");
        if (!training.is_object() || !training.contains("wall_s_last_session") ||
            !training["wall_s_last_session"].is_number()) {
          throw std::runtime_error(
              fmt::format("{}: not a training marker (no number wall_s_last_session)",
                          (run.dir / "trained.json").string()));
        }
        const TrainingProgress progress = read_training_progress(run.dir);
        training["env_steps"] = progress.env_steps;
        training["episodes"] = progress.episodes;
        entry["training"] = training;
      }
      if (const auto points = read_training_evaluations(run.dir)) {
        const std::optional<TrainingEvaluationPoint> reached =
            first_success(*points, kTimeToSuccessThreshold);
        success_wall_s.push_back(reached ? std::optional<double>(reached->wall_s) : std::nullopt);
        success_decisions.push_back(
            reached ? std::optional<double>(static_cast<double>(reached->decisions))
                    : std::nullopt);
        entry["time_to_success"] = {
            {"wall_s", reached ? nlohmann::json(reached->wall_s) : nlohmann::json(nullptr)},
            {"decisions", reached ? nlohmann::json(reached->decisions) : nlohmann::json(nullptr)}};
      }
      runs_json.push_back(entry);
    }
    nlohmann::json algorithm_json = algorithm_report_json(evaluation);
    if (!success_wall_s.empty()) {
      algorithm_json["time_to_success"] = {
          {"threshold", kTimeToSuccessThreshold},
          {"wall_s", time_spread_json(time_spread(success_wall_s))},
          {"decisions", time_spread_json(time_spread(success_decisions))}};
    }
    algorithms.push_back(algorithm_json);
  }
  nlohmann::json report = plan.to_json();
  report["scenario_name"] = scenario.name;
  report["command"] = context.command;
  report["date"] = context.date;
  report["machine"] = context.machine;
  report["statistics"] =
      "mean over seeds x episodes with a 95% two-level bootstrap CI (2000 resamples, each "
      "redrawing the training seeds, then the episodes within each drawn seed); iqm = "
      "interquartile mean of the per-seed means";
  report["algorithms"] = algorithms;
  report["runs"] = runs_json;
  report["figure3_policy"] = choose_figure3_run(report, runs).label;
  return report;
}

Figure3Choice choose_figure3_run(const nlohmann::json& report,
                                 const std::vector<ExperimentRun>& runs) {
  const nlohmann::json& algorithms = report.at("algorithms");
  std::size_t shown = 0;
  for (std::size_t k = 0; k < algorithms.size(); ++k) {
    if (is_learning_algorithm(algorithms[k].at("name").get<std::string>())) {
      shown = k;
      break;
    }
  }
  const std::string name = algorithms.at(shown).at("name").get<std::string>();
  std::vector<const ExperimentRun*> seeds;
  for (const ExperimentRun& run : runs) {
    if (run.algorithm == name) seeds.push_back(&run);
  }
  Figure3Choice choice;
  double best_score = -1.0;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    double score = 0.0;
    for (const nlohmann::json& auv : algorithms[shown].at("per_auv_success")) {
      const nlohmann::json& value = auv.at("per_seed").at(s);
      score += value.is_number() ? value.get<double>() : 0.0;
    }
    if (score > best_score) {
      best_score = score;
      choice.trajectory_csv = seeds[s]->dir / "trajectory.csv";
      choice.label = seeds[s]->seed == 0 ? name : fmt::format("{} seed {}", name, seeds[s]->seed);
    }
  }
  return choice;
}

namespace {

// "12m 5s [8m 1s, not reached]" from a time_spread_json of seconds, or of decisions.
std::string spread_text(const nlohmann::json& spread, bool seconds) {
  const auto one = [&](const nlohmann::json& v) {
    if (v.is_null()) return std::string("not reached");
    return seconds ? ProgressReporter::format_duration(v.get<double>())
                   : fmt::format("{:.0f}", v.get<double>());
  };
  if (spread.at("reached").get<int>() == 0) return "not reached";
  return fmt::format("{} [{}, {}]", one(spread.at("median")), one(spread.at("min")),
                     one(spread.at("max")));
}

std::string time_to_success_markdown(const nlohmann::json& algorithms) {
  std::string rows;
  for (const nlohmann::json& a : algorithms) {
    if (!a.contains("time_to_success")) continue;
    const nlohmann::json& t = a["time_to_success"];
    rows += fmt::format("| {} | {}/{} | {} | {} |\n", a.at("name").get<std::string>(),
                        t["wall_s"]["reached"].get<int>(), t["wall_s"]["runs"].get<int>(),
                        spread_text(t["wall_s"], true), spread_text(t["decisions"], false));
  }
  if (rows.empty()) return {};
  return fmt::format(
             "\n## Time to success\n\nTraining until the mean per-AUV success of an evaluation "
             "during training (evaluations.csv) first reached {}: median [min, max] over the "
             "seeds with evaluations; a seed that never reached it counts as later than any "
             "that did. Wall time excludes the evaluations themselves.\n\n"
             "| algorithm | seeds reaching {} | wall time | env decisions |\n|---|---|---|---|\n",
             kTimeToSuccessThreshold, kTimeToSuccessThreshold) +
         rows;
}

}  // namespace

std::string experiment_report_markdown(const nlohmann::json& report, const ExperimentPlan& plan) {
  std::string budget_line;
  if (plan.total_steps > 0) {
    budget_line = fmt::format("{} env decisions per run", plan.total_steps);
  } else if (plan.budget == "quick") {
    budget_line =
        fmt::format("env decisions per run: MASAC {}, MADDPG {}, MATD3 {}, MAPPO {}",
                    quick_budget_steps(Algorithm::kMasac), quick_budget_steps(Algorithm::kMaddpg),
                    quick_budget_steps(Algorithm::kMatd3), quick_budget_steps(Algorithm::kMappo));
  } else {
    budget_line = fmt::format("{} episodes per run", kPaperEpisodes);
  }
  std::string md = fmt::format(
      "# auvtrack reproduce: {}\n\n"
      "- command: `{}`\n- date: {}\n- machine: {}\n- budget: {} ({}), training config `{}`, "
      "seeds 1..{}, {} evaluation episodes per policy (evaluation seed {}, disjoint from "
      "training)\n\n"
      "Mean over seeds × episodes with its 95% bootstrap CI over both levels (each resample "
      "redraws the training seeds, then the episodes within each drawn seed, so the interval "
      "shows the spread between seeds; a fixed controller has one seed). Success rates as "
      "docs/model.md#success-metrics defines them.\n\n{}\n",
      report.at("scenario_name").get<std::string>(), report.at("command").get<std::string>(),
      report.at("date").get<std::string>(), report.at("machine").get<std::string>(), plan.budget,
      budget_line, plan.config, plan.seeds, plan.eval_episodes, plan.eval_seed,
      results_markdown_table(report.at("algorithms")));
  md +=
      "\n## Training runs\n\n| run | env decisions at its last finished episode | episodes | "
      "wall time of its last training process |\n"
      "|---|---|---|---|\n";
  for (const nlohmann::json& run : report.at("runs")) {
    if (!run.contains("training")) continue;
    const nlohmann::json& t = run["training"];
    md += fmt::format("| {} | {} | {} | {} |\n", run["dir"].get<std::string>(),
                      t["env_steps"].get<std::int64_t>(), t["episodes"].get<int>(),
                      ProgressReporter::format_duration(t["wall_s_last_session"].get<double>()));
  }
  md += time_to_success_markdown(report.at("algorithms"));
  return md;
}

std::string draw_experiment_figures(const fs::path& dir, const Scenario& scenario,
                                    const Figure3Choice& figure3, bool any_learning) {
  const fs::path figures = dir / "figures";
  fs::create_directories(figures);
  report::draw_field_figure(scenario, 0.0, report::kDefaultFieldGrid, figures / "fig2_field.png");
  if (!figure3.trajectory_csv.empty()) {
    report::draw_trajectory_figure(scenario, figure3.trajectory_csv,
                                   figures / "fig3_trajectory.png");
  }
  if (any_learning) report::draw_training_curves(dir, "return", figures / "fig4_curves.png");
  report::draw_success_bars(dir / "report.json", figures / "fig5_success.png");
  const bool success_time =
      any_learning && draw_success_time_figure(dir, figures / "fig6_success_time.png");
  return fmt::format(
      "\n## Figures\n\n![Fig. 2 current field](figures/fig2_field.png)\n\n"
      "![Fig. 3 trajectories ({})](figures/fig3_trajectory.png)\n\n{}"
      "![Fig. 5 success rates](figures/fig5_success.png)\n{}",
      figure3.label, any_learning ? "![Fig. 4 training curves](figures/fig4_curves.png)\n\n" : "",
      success_time ? "\n![Evaluated success against training wall time]"
                     "(figures/fig6_success_time.png)\n"
                   : "");
}

bool draw_success_time_figure(const fs::path& dir, const fs::path& out_png) {
  // Runs "<algo>-seed<K>" with evaluations, grouped by algorithm (sorted by name).
  std::map<std::string, std::vector<std::pair<std::string, std::vector<TrainingEvaluationPoint>>>>
      by_algorithm;
  const fs::path runs_dir = dir / "runs";
  if (!fs::is_directory(runs_dir)) return false;
  std::vector<fs::path> run_dirs;
  for (const fs::directory_entry& entry : fs::directory_iterator(runs_dir)) {
    if (entry.is_directory()) run_dirs.push_back(entry.path());
  }
  std::sort(run_dirs.begin(), run_dirs.end());
  for (const fs::path& run_dir : run_dirs) {
    const std::string name = run_dir.filename().string();
    const std::size_t at = name.rfind("-seed");
    if (at == std::string::npos || at == 0) continue;
    std::optional<std::vector<TrainingEvaluationPoint>> points = read_training_evaluations(run_dir);
    if (!points || points->empty()) continue;
    by_algorithm[name.substr(0, at)].emplace_back(name, std::move(*points));
  }
  if (by_algorithm.empty()) return false;

  report::FigureFiles files(out_png, ".png");
  static constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                             "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  std::string data, styles;
  std::vector<std::string> clauses;
  int index = 0;
  std::size_t colour = 0;
  for (const auto& [algorithm, runs] : by_algorithm) {
    styles += fmt::format("set linetype {} lc rgb '{}' lw 2  # {}\n", colour + 1,
                          kColours[colour % std::size(kColours)], algorithm);
    for (std::size_t r = 0; r < runs.size(); ++r) {
      fmt::format_to(std::back_inserter(data), "# {}: wall_s  mean_success  decisions\n",
                     runs[r].first);
      for (const TrainingEvaluationPoint& p : runs[r].second) {
        fmt::format_to(std::back_inserter(data), "{} {} {}\n", report::data_number(p.wall_s),
                       report::data_number(p.mean_success), p.decisions);
      }
      data += "\n\n";
      // One legend entry per algorithm, on its first seed's line.
      const std::string title = r == 0 ? "title " + report::gnuplot_quote(fmt::format(
                                                        "{} ({} seed{})", algorithm, runs.size(),
                                                        runs.size() == 1 ? "" : "s"))
                                       : "notitle";
      clauses.push_back(fmt::format("DATA index {} using 1:2 with linespoints lt {} pt 7 ps 0.5 {}",
                                    index, colour + 1, title));
      ++index;
    }
    ++colour;
  }
  const std::string data_file = report::gnuplot_quote(files.add_data("runs", data));
  for (std::string& clause : clauses) clause.replace(0, 4, data_file);
  clauses.push_back(fmt::format("{} with lines dt 2 lc rgb '#555555' title {}",
                                kTimeToSuccessThreshold,
                                report::gnuplot_quote(fmt::format("{}", kTimeToSuccessThreshold))));
  std::string script =
      report::script_header(files, "evaluated mean per-AUV success against training wall time",
                            "auvtrack reproduce", "the PNG and SVG");
  script += "set encoding utf8\nset grid\nset key below horizontal\n";
  script += "set xlabel 'training wall time [s] (evaluations excluded)'\n";
  script += "set ylabel 'evaluated mean per-AUV success'\nset yrange [0:1]\n";
  script += "set title " +
            report::gnuplot_quote(
                "evaluations during training (evaluations.csv), one line per "
                "seed") +
            "\n";
  script += styles;
  script += report::png_and_svg(files, 900, 600, report::plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
  return true;
}

std::string reproduce_command_line(const ReproduceRequest& r) {
  return fmt::format(
      "auvtrack reproduce --scenario {} --algos {} --seeds {} --budget {} "
      "--eval-episodes {} --eval-seed {} --config {} --jobs {} --out {}",
      r.scenario, r.algorithms, r.seeds, r.budget, r.eval_episodes, r.eval_seed, r.config, r.jobs,
      r.out);
}

ReproduceOutcome run_reproduce(const ReproduceRequest& request, const ExperimentHooks& hooks) {
  ExperimentPlan plan;
  plan.scenario = resolved_scenario_argument(request.scenario);
  plan.algorithms = parse_algorithm_list(request.algorithms);
  plan.seeds = request.seeds;
  plan.budget = request.budget;
  plan.eval_episodes = request.eval_episodes;
  plan.eval_seed = request.eval_seed;
  plan.config = request.config;
  plan.total_steps = request.total_steps;
  if (plan.any_learning() && !hooks.load_learned_policy) {
    throw std::runtime_error(
        "this auvtrack was built without LibTorch: only --algos lgvf can run; install "
        "libtorch-dev (scripts/install-deps.sh) and rebuild");
  }
  // Everything that can be refused is refused before hours of training.
  const Scenario scenario = load_scenario(request.scenario);
  const TrainConfig base_config = load_train_config(request.config);
  if (request.figures) report::find_gnuplot();
  const fs::path dir = request.out;
  check_or_write_plan(dir, plan);
  // Two commands on one experiment would train the same runs twice over.
  const DirectoryLock lock(dir, "`auvtrack reproduce`");
  write_experiment_inputs(dir, plan, scenario, base_config);
  const std::vector<ExperimentRun> runs = plan_runs(plan, dir);

  const TrainingOptions training =
      experiment_training_options(request.jobs, request.plain_progress, hooks, plan.any_learning());
  if (!train_runs(runs, plan, dir, training)) return {};
  evaluate_runs(runs, scenario, plan, {request.plain_progress, hooks.load_learned_policy});

  const nlohmann::json report = experiment_report_json(
      plan, dir, runs, scenario,
      {reproduce_command_line(request), report_date_now(), machine_description()});
  write_file_atomically(dir / "report.json", report.dump(2) + "\n");
  std::string md = experiment_report_markdown(report, plan);
  if (request.figures) {
    md += draw_experiment_figures(dir, scenario, choose_figure3_run(report, runs),
                                  plan.any_learning());
  }
  write_file_atomically(dir / "report.md", md);
  report::write_html_report(dir);
  return {true, results_markdown_table(report["algorithms"])};
}

}  // namespace auvtrack
