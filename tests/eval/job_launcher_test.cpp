#include "eval/job_launcher.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "config/scenario_loader.h"
#include "config/train_config_loader.h"
#include "core/directory_lock.h"
#include "episode_fixtures.h"
#include "eval/reproduce.h"

namespace auvtrack {
namespace {

namespace fs = std::filesystem;
using fixtures::error_of;
using fixtures::fresh_temp_dir;

// Sets an environment variable for the life of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ChooseLauncherTest, AutoIsLocalUnlessSeveralRanksStartedIt) {
  EXPECT_EQ(choose_launcher("auto", 0, true), LauncherKind::local);
  EXPECT_EQ(choose_launcher("auto", 1, true), LauncherKind::local);
  EXPECT_EQ(choose_launcher("auto", 3, true), LauncherKind::mpi);
  EXPECT_EQ(choose_launcher("local", 1, true), LauncherKind::local);
  EXPECT_EQ(choose_launcher("mpi", 0, true), LauncherKind::mpi);
  EXPECT_EQ(choose_launcher("mpi", 4, true), LauncherKind::mpi);
}

TEST(ChooseLauncherTest, RefusalsNameTheReason) {
  EXPECT_NE(error_of([] { choose_launcher("mpi", 0, false); }).find("built without MPI"),
            std::string::npos);
  const std::string local = error_of([] { choose_launcher("local", 2, true); });
  EXPECT_NE(local.find("--launcher local: started by an MPI launcher with 2 ranks"),
            std::string::npos)
      << local;
  EXPECT_NE(local.find("use --launcher mpi"), std::string::npos) << local;
  const std::string no_mpi = error_of([] { choose_launcher("auto", 3, false); });
  EXPECT_NE(no_mpi.find("3 ranks"), std::string::npos) << no_mpi;
  EXPECT_NE(no_mpi.find("built without MPI"), std::string::npos) << no_mpi;
  EXPECT_NE(error_of([] { choose_launcher("slurm", 0, true); }).find("'slurm' is not one of"),
            std::string::npos);
}

TEST(MpiEnvironmentTest, WorldSizeFromOpenMpiOrPmi) {
  {
    ScopedEnv ompi("OMPI_COMM_WORLD_SIZE", nullptr);
    ScopedEnv pmi("PMI_SIZE", nullptr);
    EXPECT_EQ(mpi_world_size_from_environment(), 0);
    EXPECT_TRUE(mpi_recovery_enabled_from_environment());
  }
  {
    ScopedEnv ompi("OMPI_COMM_WORLD_SIZE", "4");
    ScopedEnv recovery("OMPI_MCA_orte_enable_recovery", nullptr);
    EXPECT_EQ(mpi_world_size_from_environment(), 4);
    EXPECT_FALSE(mpi_recovery_enabled_from_environment());
    ScopedEnv on("OMPI_MCA_orte_enable_recovery", "1");
    EXPECT_TRUE(mpi_recovery_enabled_from_environment());
  }
  {
    ScopedEnv ompi("OMPI_COMM_WORLD_SIZE", nullptr);
    ScopedEnv pmi("PMI_SIZE", "16");
    EXPECT_EQ(mpi_world_size_from_environment(), 16);
  }
  for (const char* bad : {"", "x", "-2", "0", "3x"}) {
    ScopedEnv ompi("OMPI_COMM_WORLD_SIZE", bad);
    ScopedEnv pmi("PMI_SIZE", nullptr);
    EXPECT_EQ(mpi_world_size_from_environment(), 0) << bad;
  }
}

TEST(LocalLauncherTest, RunsTheExecutableWithTheArgumentsIntoTheLog) {
  const fs::path dir = fresh_temp_dir("auvtrack_local_launcher");
  const auto launcher = local_launcher(2, "/bin/sh");
  EXPECT_EQ(launcher->slots(), 2);
  auto job = launcher->start({"-c", "echo hello; exit 3"}, dir / "job.log");
  std::optional<JobEnd> end;
  while (!(end = job->poll())) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(end->completed);
  EXPECT_EQ(end->exit_status, 3);
  EXPECT_EQ(job->place(), "here");
  std::ifstream log(dir / "job.log");
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "hello");
  EXPECT_THROW(local_launcher(0, "/bin/sh"), std::invalid_argument);
}

// A launcher whose jobs end at once, as `auvtrack train` would leave a finished run (its run
// file and a metrics row), recording the order of the runs it was given; the first start of
// the run named `lose` is lost instead.
class RecordingLauncher final : public JobLauncher {
 public:
  RecordingLauncher(const Scenario& scenario, std::string lose)
      : scenario_(scenario), lose_(std::move(lose)) {}
  int slots() const override { return 1; }
  std::unique_ptr<LaunchedJob> start(const std::vector<std::string>& args,
                                     const fs::path&) override {
    const fs::path out = args.back();  // "--out DIR" ends a new run's arguments
    std::lock_guard lock(mutex_);
    started.push_back(out.filename().string());
    const bool lost = out.filename() == lose_ && !lost_once_;
    if (lost) {
      lost_once_ = true;
    } else {
      fs::create_directories(out);
      RunConfig run;
      run.scenario = scenario_;
      run.train = load_train_config("tuned");
      run.seed = 1;
      std::ofstream(out / "config.toml") << run_config_to_toml(run);
      std::ofstream(out / "metrics.csv") << "episode,env_steps\n1,200000\n";
    }
    return std::make_unique<Job>(lost);
  }
  std::vector<std::string> started;

 private:
  class Job final : public LaunchedJob {
   public:
    explicit Job(bool lost) : lost_(lost) {}
    std::optional<JobEnd> poll() override { return JobEnd{!lost_, 0}; }
    void request_stop() override {}
    std::string place() const override { return "rank 1"; }

   private:
    bool lost_;
  };
  Scenario scenario_;
  std::string lose_;
  bool lost_once_ = false;
  std::mutex mutex_;
};

TEST(TrainJobsTest, LongestRunsFirstAndALostRunRunsAgain) {
  const fs::path dir = fresh_temp_dir("auvtrack_train_jobs_launcher");
  ExperimentPlan plan;
  plan.scenario = "paper";
  plan.algorithms = {"maddpg", "masac"};  // quick budget: 60k and 200k decisions
  plan.seeds = 1;
  const Scenario scenario = load_scenario("paper");
  write_experiment_inputs(dir, plan, scenario, load_train_config("tuned"));
  const std::vector<ExperimentRun> runs = plan_runs(plan, dir);
  auto launcher = std::make_shared<RecordingLauncher>(scenario, "masac-seed1");
  TrainingOptions options;
  options.plain_progress = true;
  options.launcher = launcher;
  ASSERT_TRUE(train_runs(runs, plan, dir, options));
  EXPECT_EQ(launcher->started,
            (std::vector<std::string>{"masac-seed1", "masac-seed1", "maddpg-seed1"}));
  for (const ExperimentRun& run : runs) EXPECT_TRUE(fs::exists(run.dir / "trained.json"));
  EXPECT_TRUE(runs_to_train(runs).empty());
}

TEST(DirectoryLockTest, IsHeldWhileALockLives) {
  const fs::path dir = fresh_temp_dir("auvtrack_lock_is_held");
  EXPECT_FALSE(DirectoryLock::is_held(dir));         // no lock file
  EXPECT_FALSE(DirectoryLock::is_held(dir / "no"));  // no folder
  {
    const DirectoryLock lock(dir, "test");
    // flock locks belong to open file descriptions: this process's second open sees it too.
    EXPECT_TRUE(DirectoryLock::is_held(dir));
  }
  EXPECT_FALSE(DirectoryLock::is_held(dir));
}

}  // namespace
}  // namespace auvtrack
