// A fixed set of worker threads running one parallel-for at a time. Work is split into
// contiguous static chunks, so which thread runs an index never changes a result.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace auvtrack {

class ThreadPool {
 public:
  // num_threads ≥ 1 counts the calling thread: 1 means no worker threads at all.
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(begin, end) on disjoint chunks covering [0, n); returns when all are done.
  // The first exception thrown by a chunk is rethrown here.
  void parallel_for(int n, const std::function<void(int, int)>& fn);

 private:
  void worker_loop(int worker_index);
  void run_chunk(int chunk);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_size_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace auvtrack
