#include "eval/job_launcher.h"

#include <fmt/format.h>

#include <csignal>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "core/subprocess.h"

namespace auvtrack {

namespace {

class LocalJob final : public LaunchedJob {
 public:
  explicit LocalJob(ChildProcess child) : child_(std::move(child)) {}
  std::optional<JobEnd> poll() override {
    const std::optional<int> code = child_.poll();
    if (!code) return std::nullopt;
    return JobEnd{true, *code};
  }
  void request_stop() override { child_.signal(SIGTERM); }
  std::string place() const override { return "here"; }

 private:
  ChildProcess child_;
};

// The callers' job runner never starts more jobs than slots(), so no start() waits here.
class LocalLauncher final : public JobLauncher {
 public:
  LocalLauncher(int jobs, std::filesystem::path executable)
      : jobs_(jobs), executable_(std::move(executable)) {
    if (jobs_ < 1) throw std::invalid_argument("local launcher: jobs must be >= 1");
  }
  int slots() const override { return jobs_; }
  std::unique_ptr<LaunchedJob> start(const std::vector<std::string>& args,
                                     const std::filesystem::path& log_file) override {
    std::vector<std::string> argv{executable_.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    return std::make_unique<LocalJob>(ChildProcess::start(argv, log_file));
  }

 private:
  int jobs_;
  std::filesystem::path executable_;
};

}  // namespace

std::unique_ptr<JobLauncher> local_launcher(int jobs, std::filesystem::path executable) {
  return std::make_unique<LocalLauncher>(jobs, std::move(executable));
}

const std::vector<std::string>& launcher_names() {
  static const std::vector<std::string> names{"auto", "local", "mpi"};
  return names;
}

int mpi_world_size_from_environment() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* value = std::getenv(name);
    if (!value) continue;
    char* end = nullptr;
    const long size = std::strtol(value, &end, 10);
    if (end != value && *end == '\0' && size > 0 && size < (1L << 24)) {
      return static_cast<int>(size);
    }
  }
  return 0;
}

bool mpi_recovery_enabled_from_environment() {
  if (!std::getenv("OMPI_COMM_WORLD_SIZE")) return true;
  const char* value = std::getenv("OMPI_MCA_orte_enable_recovery");
  return value && std::string(value) == "1";
}

LauncherKind choose_launcher(const std::string& launcher, int mpi_world_size, bool built_with_mpi) {
  const std::string no_mpi =
      "this auvtrack was built without MPI; install libopenmpi-dev (scripts/install-deps.sh) "
      "and rebuild";
  if (launcher == "mpi") {
    if (!built_with_mpi) throw std::invalid_argument("--launcher mpi: " + no_mpi);
    return LauncherKind::mpi;
  }
  if (launcher == "local" || launcher == "auto") {
    if (mpi_world_size > 1) {
      if (launcher == "auto" && built_with_mpi) return LauncherKind::mpi;
      throw std::invalid_argument(fmt::format(
          "--launcher {}: started by an MPI launcher with {} ranks, each of which would run the "
          "whole experiment; {}",
          launcher, mpi_world_size,
          built_with_mpi ? "use --launcher mpi (or start auvtrack without mpirun)"
                         : no_mpi + " (or start auvtrack without mpirun)"));
    }
    return LauncherKind::local;
  }
  throw std::invalid_argument(
      fmt::format("--launcher: '{}' is not one of auto, local, mpi", launcher));
}

}  // namespace auvtrack
