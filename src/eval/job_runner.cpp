#include "eval/job_runner.h"

#include <exception>
#include <mutex>

namespace auvtrack {

JobRunner::JobRunner(int parallel) : pool_(parallel) {}

void JobRunner::run(int count, const std::function<void(int)>& job,
                    const std::function<bool()>& stop) {
  cancelled_ = false;
  std::atomic<int> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  // One chunk per worker, each taking jobs from the shared counter: jobs of unequal length
  // keep every worker busy (a static split would leave one idle behind a long job).
  pool_.parallel_for(parallel(), [&](int begin, int end) {
    for (int worker = begin; worker < end; ++worker) {
      while (!cancelled_ && !(stop && stop())) {
        const int k = next++;
        if (k >= count) break;
        try {
          job(k);
        } catch (...) {
          std::lock_guard lock(error_mutex);
          if (!error) error = std::current_exception();
          cancelled_ = true;
        }
      }
    }
  });
  if (error) std::rethrow_exception(error);
}

}  // namespace auvtrack
