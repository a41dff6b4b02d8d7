// One training run, for every learner: the run directory (run_files.h) held under a lock, the
// run's seeds, the vectorized env interaction with its learning rewards (Eq. 15) and episode-end
// rule, one metrics.csv row per finished episode, evaluations during training
// (training_evaluation.h: evaluations.csv, best_policy.pt, stop_at_success), checkpoints,
// resume, and a clean stop on SIGINT/SIGTERM. metrics.csv's wall_s includes the time spent
// evaluating; evaluations.csv's excludes it. The algorithm comes in through one of the two
// learner interfaces of agent.h:
//   OffPolicyAgent (MASAC, MADDPG, MATD3): uniform random actions for warmup_steps, then the
//   agent's
//     exploring actions; every transition into a replay buffer; updates_per_step gradient
//     updates per env decision once the warm-up is over; loss columns = means over the
//     episode's updates.
//   OnPolicyAgent (MAPPO): the agent's sampled actions into a rollout of rollout_steps
//     decisions per env copy; one update as soon as the rollout is full, before that step's
//     episode rows and checkpoints (a checkpoint never holds a full rollout); loss columns =
//     means of the most recent update cycle (alpha and q_mean empty, actor_loss = policy loss,
//     critic_loss = value loss, entropy = pre-squash Gaussian entropy), empty before the first;
//     updates = gradient steps.
// An episode end is terminal (no bootstrap) when the episode terminated, unless it left the
// arena and bootstrap_on_arena_exit is set; a truncation is always bootstrapped.
//
// Checkpoints are written after the episode that completes each checkpoint_every episodes and
// at the end, so resume is exact at those boundaries with num_envs = 1. A copy that was
// mid-episode at the checkpoint (a signal, --total-steps, or num_envs > 1) restarts its
// episode on resume; an on-policy rollout cuts that copy's last stored decision there,
// bootstrapped with V(state it was in).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "config/train_config_loader.h"

namespace auvtrack::rl {

struct TrainOptions {
  TrainOptions() = default;
  // The two limits most callers set: train.total_steps and train.episodes.
  TrainOptions(std::optional<std::int64_t> total_steps, std::optional<int> episodes,
               bool plain_progress);
  // [train] keys set for this run, on a new run and on --resume (train_flags(),
  // config/train_config_loader.h: the `train` command's flags): key → value text, applied and
  // checked as the key is in a train file.
  TrainOverrides overrides;
  bool force_plain_progress = false;
};

// Why train() returned.
enum class StopReason {
  kEpisodes,    // train.episodes finished
  kTotalSteps,  // train.total_steps reached
  kSuccess,     // an evaluation reached train.stop_at_success
  kSignal,      // SIGINT/SIGTERM or request_stop()
};

struct TrainSummary {
  int episodes = 0;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  double wall_s = 0.0;
  bool interrupted = false;
  StopReason stop_reason = StopReason::kEpisodes;
  std::optional<double> evaluated_success;  // mean per-AUV success of the last evaluation
};

// The random streams of a run, each seeded by derive_seed(run seed, its salt) from one table
// (training_run.cpp). The env copies' episode seeds come from the run seed itself (VectorEnv).
enum class SeedStream {
  kNetworkInit,   // torch's global generator while the networks are built
  kAgent,         // the agent's own generator (policy noise, minibatch order)
  kReplay,        // warm-up actions and replay sampling
  kEpisodeStart,  // the start-phase curriculum's decisions per episode
};
std::uint64_t stream_seed(std::uint64_t run_seed, SeedStream stream);

class TrainingRun {
 public:
  // A new run in `dir` (created): refused when `dir` already holds a run. `options` override
  // train.total_steps / train.episodes before the config is validated and saved.
  static std::unique_ptr<TrainingRun> start(RunConfig run, const std::filesystem::path& dir,
                                            const TrainOptions& options);
  // The run in `dir`, restored from its checkpoint.pt. Refused, with config.toml untouched,
  // when `options` set a limit the run has already reached, when metrics.csv is missing or
  // does not start with its header, or when the checkpoint is damaged or does not fit.
  static std::unique_ptr<TrainingRun> resume(const std::filesystem::path& dir,
                                             const TrainOptions& options);
  // Both hold DirectoryLock(dir, "`auvtrack train`") for the life of the object: a second run
  // on the same folder, in this process or another, is refused naming the folder.
  ~TrainingRun();
  TrainingRun(const TrainingRun&) = delete;
  TrainingRun& operator=(const TrainingRun&) = delete;

  // Trains until train.episodes, train.total_steps (0 = no limit) or a stop request, then
  // checkpoints. Throws RunFileError (checkpoint.h) when a run file cannot be written, and
  // std::runtime_error on a non-finite loss (saying whether a checkpoint is there to resume).
  TrainSummary train();

  const RunConfig& run() const;
  const std::filesystem::path& directory() const;

  struct State;  // everything that lives between steps (training_run.cpp)

 private:
  explicit TrainingRun(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Installs SIGINT/SIGTERM handlers that ask a running train() to checkpoint and stop.
void install_stop_handlers();
// What the handlers call (tests call it directly).
void request_stop();
// Whether SIGINT/SIGTERM (or request_stop) arrived since the handlers were installed or the
// last run started.
bool stop_requested();

}  // namespace auvtrack::rl
