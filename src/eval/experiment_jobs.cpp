#include "eval/experiment_jobs.h"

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
#include "core/progress.h"
#include "core/run_file_names.h"
#include "core/subprocess.h"
#include "eval/experiment.h"
#include "eval/experiment_report.h"
#include "eval/job_runner.h"
#include "report/figures.h"
#include "report/gnuplot.h"

namespace auvtrack {

namespace fs = std::filesystem;

namespace {

fs::path log_path(const fs::path& dir, const ExperimentRun& run) {
  return dir / "logs" / (run.name + ".log");
}

}  // namespace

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

}  // namespace auvtrack
