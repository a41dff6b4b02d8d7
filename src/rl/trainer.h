// The training loop shared by the off-policy learners: vectorized env interaction, replay,
// updates at the configured update-to-data ratio, per-episode metrics.csv rows, atomic
// checkpoints, resume, and a clean stop on SIGINT/SIGTERM.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include "config/train_config_loader.h"

namespace auvtrack::rl {

struct TrainOptions {
  std::optional<std::int64_t> total_steps;  // overrides train.total_steps
  std::optional<int> episodes;              // overrides train.episodes
  bool force_plain_progress = false;
};

struct TrainSummary {
  int episodes = 0;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  double wall_s = 0.0;
  bool interrupted = false;
};

// Starts a run in `run_dir` (created; it must not already hold a run).
TrainSummary train_new_run(RunConfig run, const std::filesystem::path& run_dir,
                           const TrainOptions& options);
// Continues the run in `run_dir` from its checkpoint.pt.
TrainSummary resume_run(const std::filesystem::path& run_dir, const TrainOptions& options);

// Installs SIGINT/SIGTERM handlers that ask a running loop to checkpoint and stop.
void install_stop_handlers();
// What the handlers call (tests call it directly).
void request_stop();
// Whether SIGINT/SIGTERM (or request_stop) arrived since the handlers were installed or the
// last run started.
bool stop_requested();

}  // namespace auvtrack::rl
