// Where an experiment's training processes run. A launcher has a number of slots; a job is an
// `auvtrack` command line (the arguments after the executable) with its output appended to a
// log file, started in a free slot and watched like a child process. The local launcher runs
// the jobs as child processes of this process; the MPI launcher (eval/mpi_launcher.h) hands
// them to the ranks of an MPI job. Either way the job is the same command, so a run trained
// on another machine is the run trained here.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace auvtrack {

// How a started job ended.
struct JobEnd {
  // false: the slot that ran it was lost (its rank stopped answering) before it ended; the
  // job has not finished and must be run again.
  bool completed = true;
  int exit_status = 0;  // when completed: the process's status (128 + signal for a signal)
};

class LaunchedJob {
 public:
  virtual ~LaunchedJob() = default;
  // Nothing while the job runs.
  virtual std::optional<JobEnd> poll() = 0;
  // Asks the job to stop (SIGTERM: a training saves its checkpoint and exits).
  virtual void request_stop() = 0;
  // Where it runs, for progress lines ("here", "rank 2").
  virtual std::string place() const = 0;
  // Once it has ended: a line on the jobs of its place (done, running, failed, lost), for the
  // progress log; empty when there is only one place.
  virtual std::string place_summary() const { return {}; }
};

class JobLauncher {
 public:
  virtual ~JobLauncher() = default;
  // Jobs that can run at once while every slot is alive.
  virtual int slots() const = 0;
  // Starts `auvtrack args...` in a free slot, waiting for one when all are busy. The calling
  // thread must poll the job until it ends (a local child is tied to the thread that started
  // it). Throws std::runtime_error when the job cannot be started.
  virtual std::unique_ptr<LaunchedJob> start(const std::vector<std::string>& args,
                                             const std::filesystem::path& log_file) = 0;
  // One line per place with its jobs done, running, failed and lost, for the progress log;
  // empty when there is only one place.
  virtual std::vector<std::string> status_lines() const { return {}; }
};

// Child processes of this process running `executable`, `jobs` at a time.
std::unique_ptr<JobLauncher> local_launcher(int jobs, std::filesystem::path executable);

// What --launcher accepts: "auto" (MPI when an MPI launcher started this process with more
// than one rank, else local), "local", "mpi".
const std::vector<std::string>& launcher_names();
enum class LauncherKind { local, mpi };
// The ranks of the MPI job that started this process, from the variables that Open MPI
// (OMPI_COMM_WORLD_SIZE) or a PMI launcher such as srun or MPICH's (PMI_SIZE) set; 0 when none
// did.
int mpi_world_size_from_environment();
// Whether Open MPI was told to keep the job running when a rank dies (mpirun
// --enable-recovery); unknown launchers count as yes.
bool mpi_recovery_enabled_from_environment();
// The launcher an experiment command uses, or std::invalid_argument("--launcher ...") naming
// why not: mpi in a build without MPI, local (or auto without MPI) under an MPI launch with
// several ranks (every rank would run the whole experiment), an unknown name.
LauncherKind choose_launcher(const std::string& launcher, int mpi_world_size, bool built_with_mpi);

}  // namespace auvtrack
