// Experiments on MPI: one `auvtrack` process per rank, all started by mpirun (or srun) with the
// same command line. Rank 0 is the coordinator: it plans the experiment, trains in its own
// slots and hands the other jobs to the worker ranks one at a time, to whichever has a free
// slot, then evaluates and writes the report. A worker rank runs each job it is given as a
// child process (the same `auvtrack train` command a local run starts) and reports its exit
// status. Results land in the experiment directory, which every rank must see at the same path
// (a shared filesystem).
//
// Liveness: every rank sends a heartbeat each second. A worker not heard from for
// `rank_timeout_s` is lost: its jobs are handed out again (each resumes from its last
// checkpoint once the lost training has let go of its run folder; a worker's trainings are
// killed with it, so that checkpoint is a periodic one and the resumed run ends as if it had
// never been lost). A worker that does not hear
// from the coordinator for as long stops its trainings (they checkpoint) and exits. Open MPI
// ends the whole job when one rank dies unless mpirun is given --enable-recovery.
//
// Messages are JSON texts (MPI_CHAR) tagged by kind; only one thread per process makes MPI
// calls (MPI_THREAD_SERIALIZED), the coordinator's communication thread.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "eval/job_launcher.h"

namespace auvtrack {

struct MpiSessionOptions {
  int slots_per_rank = 1;            // jobs each rank (the coordinator included) runs at a time
  double rank_timeout_s = 60;        // s; silence after which a rank counts as lost
  std::filesystem::path executable;  // the `auvtrack` that runs the jobs
};

class MpiSession {
 public:
  // MPI_Init_thread. Throws std::runtime_error when MPI cannot start.
  explicit MpiSession(MpiSessionOptions options);
  // Coordinator: tells the live workers to exit. Every rank: MPI_Finalize.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_coordinator() const { return rank_ == 0; }

  // Coordinator only: the launcher over every rank's slots (rank 0's run here).
  std::shared_ptr<JobLauncher> launcher();
  // Worker ranks only: runs the jobs the coordinator sends until it says the experiment is
  // over. Throws std::runtime_error when the coordinator is lost.
  void serve();

 private:
  class Coordinator;
  MpiSessionOptions options_;
  int rank_ = 0;
  int size_ = 1;
  std::shared_ptr<Coordinator> coordinator_;
  bool finalize_ = true;  // false once a rank was lost (see the destructor)
};

}  // namespace auvtrack
