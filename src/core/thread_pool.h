// A fixed set of worker threads running one parallel-for at a time. Work is split into
// contiguous static chunks, so which thread runs an index never changes a result.
//
// Hand-off: a parallel_for of the vectorized env lasts tens of microseconds, about what a
// condition-variable wake-up costs on a VM, so idle workers first spin on an atomic generation
// counter for up to kSpinMicroseconds and only then sleep; the caller waits for the last chunk
// the same way. A worker that finds no work within that time parks on a condition variable,
// so a pool between long pauses (a learner's update, an experiment's jobs) costs no CPU.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace auvtrack {

class ThreadPool {
 public:
  // How long an idle thread polls before it sleeps [µs].
  static constexpr int kSpinMicroseconds = 200;

  // num_threads ≥ 1 counts the calling thread: 1 means no worker threads at all.
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(begin, end) on disjoint chunks covering [0, n); returns when all are done.
  // The first exception thrown by a chunk is rethrown here. Not reentrant: one call at a time.
  void parallel_for(int n, const std::function<void(int, int)>& fn);

 private:
  void worker_loop(int worker_index);
  void run_chunk(int chunk);

  std::vector<std::thread> workers_;
  // Written by the caller before generation_ is released, read by workers after acquiring it.
  const std::function<void(int, int)>* job_ = nullptr;
  int job_size_ = 0;
  std::atomic<long> generation_{0};  // one more per parallel_for
  std::atomic<int> pending_{0};      // workers still running a chunk of the current job
  std::atomic<bool> stopping_{false};

  std::mutex mutex_;  // guards the sleeping flags and error_
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  int sleeping_workers_ = 0;
  bool caller_sleeping_ = false;
  std::exception_ptr error_;
};

}  // namespace auvtrack
