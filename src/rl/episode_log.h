// The per-episode record of a training run, shared by every trainer: return and reward-term
// sums of each env copy, one metrics.csv row per finished episode, and the progress line
// (rate since the last row, moving success average).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "env/metrics.h"
#include "env/tracking_env.h"
#include "env/vector_env.h"
#include "rl/agent.h"

namespace auvtrack::rl {

// Every write throws RunFileError (checkpoint.h) naming metrics.csv and the cause; a row that
// cannot be written whole is taken back.
class EpisodeLog {
 public:
  EpisodeLog(std::filesystem::path metrics_path, int num_envs, int num_agents);
  ~EpisodeLog();
  EpisodeLog(const EpisodeLog&) = delete;
  EpisodeLog& operator=(const EpisodeLog&) = delete;

  // Starts metrics.csv with its header (a new run).
  void write_header() const;
  // Opens metrics.csv for appending rows; `env_steps`, `wall_s` are where the run stands.
  void open(std::int64_t env_steps, double wall_s);

  // Before a resume: throws std::runtime_error naming the file unless metrics.csv exists,
  // starts with this log's header and holds at least the `episodes` rows the checkpoint
  // covers (the rows of a resumed run continue them).
  void check_resumable(int episodes) const;
  // After a resume: keeps the header and the first `episodes` rows (those the checkpoint
  // covers), so that re-run episodes are not listed twice.
  void keep_rows(int episodes) const;
  // Adds the last step's team reward (agent 0's) and reward terms of every copy.
  void add_step(const OwnedVectorEnvBuffers& buffers);
  // Appends copy k's row for its finished episode; `stats` fills the loss columns (names
  // missing from it stay empty). Clears copy k's sums.
  void finish(int k, const EpisodeMetrics& metrics, int episode, std::int64_t env_steps,
              std::int64_t updates, const UpdateStats& stats, double wall_s);
  // "R steps/s | success(ema) S" (since the last row) for the progress reporter.
  std::string status(std::int64_t env_steps, double wall_s) const;

 private:
  struct Sums {
    double return_sum = 0.0;
    double terms[kNumRewardTerms] = {0, 0, 0, 0};
  };
  std::string header() const;
  void append(const std::string& row);
  std::filesystem::path path_;
  int num_agents_;
  std::vector<Sums> sums_;
  int fd_ = -1;  // metrics.csv, opened for appending
  std::int64_t steps_at_last_row_ = 0;
  double wall_at_last_row_ = 0.0;
  double recent_success_ = 0.0;
  bool have_recent_ = false;
};

}  // namespace auvtrack::rl
