// How the files of a training run directory (core/run_file_names.h) are read and written.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

#include "config/train_config_loader.h"
#include "core/run_file_names.h"
#include "env/tracking_env.h"
#include "env/vector_env.h"
#include "rl/checkpoint.h"

namespace auvtrack::rl {

// Reads DIR/config.toml with clear errors for a missing directory or file.
RunConfig read_run_config(const std::filesystem::path& run_dir);

// The keys of config.toml that a resume may change: the budget and the evaluation schedule (the
// options of `train --resume`). Every other key — the seed, every other train key and the whole
// scenario — is one the checkpoint depends on: checkpoint_dependencies lists them, and resuming
// with any of them changed is refused (check_header).
inline constexpr std::array<std::string_view, 6> kKeysResumeMayChange{
    "total_steps", "episodes", "eval_every", "eval_episodes", "eval_seed", "stop_at_success"};
// The run's config.toml without the [train] keys of kKeysResumeMayChange.
std::string checkpoint_dependencies(const RunConfig& run);

// The training checkpoint's header: the policy header plus the critic view and
// checkpoint_dependencies(run).
CheckpointHeader training_header(const RunConfig& run, const TrackingEnv& env);
CheckpointHeader policy_header(const RunConfig& run, const TrackingEnv& env);

// How far the run in `run_dir` has trained: its checkpoint's counters (the env decisions
// trained, which a stop between episodes puts past the last metrics.csv row). Throws
// std::runtime_error naming checkpoint.pt when it is missing or damaged.
struct RunProgress {
  std::int64_t env_steps = 0;
  int episodes = 0;
  std::int64_t updates = 0;
};
RunProgress read_run_progress(const std::filesystem::path& run_dir);

// The env copies' seed streams in a training checkpoint ("trainer/seed_streams",
// "trainer/episode_seeds"); restore_env_seeds throws std::runtime_error when the checkpoint
// was written for another num_envs, then puts every copy at the start of its episode.
void save_env_seeds(torch::serialize::OutputArchive& archive, const VectorEnv& venv);
void restore_env_seeds(torch::serialize::InputArchive& archive, VectorEnv& venv);

}  // namespace auvtrack::rl
