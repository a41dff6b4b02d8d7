// Runs a list of independent jobs a few at a time: the one code path by which an experiment's
// training runs (one child process each) and evaluations (one thread each) are carried out.
// A job is known by its index in the caller's list, so the same list can be cut up between
// machines (rank r of an MPI launcher running indices r, r + n, ...) and run job by job with
// the same function.
#pragma once

#include <atomic>
#include <functional>

#include "core/thread_pool.h"

namespace auvtrack {

class JobRunner {
 public:
  // `parallel` ≥ 1 jobs at a time (the calling thread runs one of them).
  explicit JobRunner(int parallel);

  // Calls job(k) for k = 0, 1, ..., count − 1, handing out the next index to whichever worker
  // is free, so jobs start in index order. No further job starts once `stop()` returns true
  // or a job has thrown; the jobs already running finish (a long job should watch
  // cancelled() and wind down). Returns when they have; the first exception is rethrown.
  void run(int count, const std::function<void(int)>& job, const std::function<bool()>& stop = {});

  // Whether a job of the current run() has thrown: the others should stop early.
  bool cancelled() const { return cancelled_.load(); }
  int parallel() const { return pool_.num_threads(); }

 private:
  ThreadPool pool_;
  std::atomic<bool> cancelled_{false};
};

}  // namespace auvtrack
