// Evaluation during a training run (train.eval_every > 0), like Stable-Baselines3's
// EvalCallback: every eval_every env decisions the current deterministic policy (the actor's
// mean action) plays train.eval_episodes episodes in an env of its own, episode k seeded by
// evaluation_episode_seed(train.eval_seed, k), the same episodes every time. It draws from none
// of the training's random streams, so a run trains exactly as it would without it.
//
// evaluations.csv holds one row per evaluation:
//   decisions        env decisions trained when it ran (all env copies)
//   wall_s           training wall time so far, the time spent evaluating excluded
//   success_auv<i>   per-AUV success of AUV i, mean over the episodes
//   mean_success     mean of the per-AUV successes (what best_policy.pt and stop_at_success use)
//   system_success   mean over the episodes
//   collisions_per_auv_episode   collision onsets per AUV and episode
//   formation_error  mean over the episodes that have one (empty if none)
//   evaluation_s     wall time of this evaluation
// best_policy.pt (policy.pt's format) holds the actor of the first evaluation with the highest
// mean_success so far. The checkpoint records the rows it covers, the best value and the best
// actor, so a resumed run truncates evaluations.csv to them and rewrites best_policy.pt.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "config/train_config_loader.h"
#include "rl/networks.h"

namespace auvtrack::rl {

class TrainingEvaluation {
 public:
  // For the run in `dir`; `run.scenario` is the run's own (learner-side observation included).
  TrainingEvaluation(const RunConfig& run, std::filesystem::path dir);

  bool enabled() const { return run_.train.eval_every > 0; }
  // Whether an evaluation is due after the run reached `env_steps`: a multiple of eval_every was
  // reached or passed since the last one.
  bool due(std::int64_t env_steps) const;
  // Evaluates `actor`, appends its row and keeps best_policy.pt. `training_wall_s` is the run's
  // wall time so far (evaluations included). Throws RunFileError when a file cannot be written.
  void evaluate(const MultiAgentActor& actor, std::int64_t env_steps, double training_wall_s);
  // stop_at_success > 0 and the last evaluation's mean_success reached it.
  bool success_reached() const;
  // "eval 0.42 @ 1500" for the progress line, empty before the first evaluation.
  std::string status() const;

  std::optional<double> last_success() const { return last_success_; }
  std::int64_t last_decisions() const { return last_decisions_; }
  std::optional<double> best_success() const { return best_success_; }
  std::int64_t rows() const { return rows_; }

  // A new run: evaluations.csv with its header (when enabled).
  void start_file();
  // A resumed run, after load(): keeps the header and the rows the checkpoint covers and
  // rewrites best_policy.pt from the checkpoint. Throws std::runtime_error naming
  // evaluations.csv when it is missing, starts with another header or has fewer rows.
  void resume_file();

  void save(torch::serialize::OutputArchive& archive) const;
  // A checkpoint without evaluation keys (written with evaluation off) has no evaluations.
  // `actor` is the run's (it names the best actor's tensors).
  void load(torch::serialize::InputArchive& archive, const MultiAgentActor& actor);

 private:
  std::string header() const;
  void write_best_policy() const;

  RunConfig run_;
  std::filesystem::path dir_;
  int num_agents_;
  int observation_size_;
  std::int64_t rows_ = 0;
  std::int64_t last_decisions_ = 0;
  std::optional<double> last_success_;
  std::optional<double> best_success_;
  double evaluation_wall_s_ = 0.0;  // spent evaluating, over the run's sessions
  std::string contents_;            // evaluations.csv as written
  // The actor's tensors at the best evaluation (copies, named as save_module names them).
  struct Tensors {
    std::vector<std::pair<std::string, torch::Tensor>> parameters, buffers;
  };
  Tensors best_actor_;
};

}  // namespace auvtrack::rl
