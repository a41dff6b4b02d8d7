#include "core/thread_pool.h"

#include <chrono>
#include <stdexcept>

namespace auvtrack {
namespace {

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Polls done() for up to ThreadPool::kSpinMicroseconds; true once it held.
template <typename Done>
bool spin_until(Done done) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::microseconds(ThreadPool::kSpinMicroseconds);
  while (true) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      cpu_relax();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
}

}  // namespace

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads < 1) throw std::invalid_argument("ThreadPool: num_threads must be >= 1");
  for (int w = 0; w + 1 < num_threads; ++w) {
    workers_.emplace_back([this, w] { worker_loop(w); });
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_.store(true, std::memory_order_release);
  }
  work_ready_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::run_chunk(int chunk) {
  const int chunks = num_threads();
  const int begin = static_cast<int>(static_cast<long>(job_size_) * chunk / chunks);
  const int end = static_cast<int>(static_cast<long>(job_size_) * (chunk + 1) / chunks);
  if (begin >= end) return;
  try {
    (*job_)(begin, end);
  } catch (...) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void ThreadPool::parallel_for(int n, const std::function<void(int, int)>& fn) {
  if (n <= 0) return;
  if (workers_.empty()) {
    fn(0, n);
    return;
  }
  job_ = &fn;
  job_size_ = n;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  bool wake = false;
  {
    // Under the mutex, so that a worker about to sleep either sees the new generation in its
    // wait predicate or is counted in sleeping_workers_ and woken here.
    std::lock_guard lock(mutex_);
    error_ = nullptr;
    generation_.fetch_add(1, std::memory_order_release);
    wake = sleeping_workers_ > 0;
  }
  if (wake) work_ready_.notify_all();

  run_chunk(0);  // the caller takes chunk 0
  const auto all_done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
  std::unique_lock lock(mutex_, std::defer_lock);
  if (!spin_until(all_done)) {
    lock.lock();
    caller_sleeping_ = true;
    work_done_.wait(lock, all_done);
    caller_sleeping_ = false;
  } else {
    lock.lock();
  }
  job_ = nullptr;
  if (error_) {
    std::exception_ptr error = error_;
    error_ = nullptr;
    std::rethrow_exception(error);
  }
}

void ThreadPool::worker_loop(int worker_index) {
  long seen = 0;
  const auto has_news = [&] {
    return stopping_.load(std::memory_order_acquire) ||
           generation_.load(std::memory_order_acquire) != seen;
  };
  while (true) {
    if (!spin_until(has_news)) {
      std::unique_lock lock(mutex_);
      ++sleeping_workers_;
      work_ready_.wait(lock, has_news);
      --sleeping_workers_;
    }
    if (stopping_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    run_chunk(worker_index + 1);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // The last chunk: wake the caller if it stopped spinning. Under the mutex, so that it is
      // either not yet waiting (and its predicate sees pending_ == 0) or waiting and notified.
      std::lock_guard lock(mutex_);
      if (caller_sleeping_) work_done_.notify_one();
    }
  }
}

}  // namespace auvtrack
