#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "core/thread_pool.h"

namespace auvtrack {
namespace {

TEST(RngTest, ReproducibleAndInRange) {
  Rng a(5), b(5), c(6);
  double sum = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
    sum += x;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.01);
  EXPECT_NE(Rng(5).next_u64(), c.next_u64());
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
}

TEST(RngTest, NormalHasUnitVariance) {
  Rng rng(1);
  double s = 0.0, s2 = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double x = rng.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
}

TEST(ThreadPoolTest, CoversEveryIndexOnce) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (int n : {1, 2, 5, 64}) {
      std::vector<std::atomic<int>> hits(n);
      pool.parallel_for(n, [&](int begin, int end) {
        for (int k = begin; k < end; ++k) hits[k]++;
      });
      for (int k = 0; k < n; ++k) EXPECT_EQ(hits[k].load(), 1);
    }
  }
}

// Back-to-back jobs meet spinning workers; jobs after a pause longer than the spin meet
// sleeping ones. Both hand-offs must run every chunk of every job exactly once, and each job
// must see the previous job's writes.
TEST(ThreadPoolTest, SpinningAndSleepingHandOffsRunEveryJob) {
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    std::vector<long> previous(96, 0), next(96, 0);
    for (int round = 0; round < 400; ++round) {
      if (round % 100 == 99) {
        std::this_thread::sleep_for(
            std::chrono::microseconds(3 * ThreadPool::kSpinMicroseconds + 1000));
      }
      pool.parallel_for(static_cast<int>(next.size()), [&](int begin, int end) {
        // Reads what another chunk wrote in the previous job: a missing barrier would show.
        for (int k = begin; k < end; ++k) next[k] = previous[(k + 48) % previous.size()] + 1;
      });
      std::swap(previous, next);
    }
    const std::vector<long>& values = previous;
    for (long v : values) EXPECT_EQ(v, 400);
  }
}

TEST(ThreadPoolTest, RethrowsAWorkerException) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.parallel_for(4,
                                 [](int begin, int) {
                                   if (begin >= 2) throw std::runtime_error("boom");
                                 }),
               std::runtime_error);
  int count = 0;
  pool.parallel_for(1, [&](int, int) { ++count; });  // still usable
  EXPECT_EQ(count, 1);
  EXPECT_THROW(ThreadPool{0}, std::invalid_argument);
}

TEST(AtomicFileTest, AppearsOnlyOnCommit) {
  const auto dir = std::filesystem::temp_directory_path() / "auvtrack_atomic_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = dir / "out.txt";
  {
    AtomicOutputFile f(path);
    f.stream() << "partial";
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  write_file_atomically(path, "done\n");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "done");
  EXPECT_THROW(AtomicOutputFile(dir / "missing" / "x.txt"), std::runtime_error);
  EXPECT_THROW(AtomicOutputFile{dir}, std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace auvtrack
