// What a training run (training_run.h) needs from a multi-agent learner, in its two kinds:
// off-policy (MASAC, MADDPG): acting on a batch of joint observations and one gradient
// update from a replay batch; on-policy (MAPPO): a decision per env step for the rollout,
// state values, and an update over a full rollout. Both give their complete state for
// checkpoints and their decentralised actor for evaluation.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <map>
#include <string>

#include "rl/networks.h"
#include "rl/replay_buffer.h"
#include "rl/rollout_buffer.h"

namespace auvtrack::rl {

// Scalars logged per update (loss names → values), averaged per episode by the trainer.
using UpdateStats = std::map<std::string, double>;

// How an off-policy agent acts: kExplore samples its policy (or adds its exploration noise),
// kDeterministic takes the mean action.
enum class Acting { kExplore, kDeterministic };

class OffPolicyAgent {
 public:
  virtual ~OffPolicyAgent() = default;
  // observations [N, L, obs] → actions [N, L, 1] in [−1, 1].
  virtual torch::Tensor act(const torch::Tensor& observations, Acting mode) = 0;
  virtual UpdateStats update(const ReplayBatch& batch) = 0;
  virtual void save(torch::serialize::OutputArchive& archive) = 0;
  virtual void load(torch::serialize::InputArchive& archive) = 0;
  // The decentralised policy alone, for evaluation and deployment.
  virtual MultiAgentActor actor() = 0;
  // Called once per env decision (noise schedules).
  virtual void on_env_steps(std::int64_t /*total_env_steps*/) {}
};

// Sees the stats of each gradient step right after it (the run stops on a non-finite loss).
using StepObserver = std::function<void(const UpdateStats&)>;

class OnPolicyAgent {
 public:
  struct Decision {
    torch::Tensor pre_squash;  // z [N, L, 1]
    torch::Tensor action;      // tanh z [N, L, 1], in (−1, 1)
    torch::Tensor log_prob;    // [N, L]
    torch::Tensor raw_value;   // [N, H] critic outputs (the agent's own units)
  };
  virtual ~OnPolicyAgent() = default;
  // observations [N, L, obs], states [N, S]; what the rollout stores for this decision.
  virtual Decision act(const torch::Tensor& observations, const torch::Tensor& states) = 0;
  // V(states) [N, H] in reward units (the bootstrap of an episode end that is not terminal).
  virtual torch::Tensor value(const torch::Tensor& states) = 0;
  // Learns from a full rollout; `last_values` [N, H] = value() of the states after its last
  // decision. Returns the means of the steps' stats.
  virtual UpdateStats update(const RolloutBuffer& rollout, const torch::Tensor& last_values,
                             const StepObserver& after_step) = 0;
  virtual void save(torch::serialize::OutputArchive& archive) = 0;
  virtual void load(torch::serialize::InputArchive& archive) = 0;
  virtual MultiAgentActor actor() = 0;
};

// Saves/loads every parameter and buffer of a module under a key prefix (not torch::save
// of the module itself, so that several modules and optimisers share one archive).
void save_module(torch::serialize::OutputArchive& archive, const std::string& prefix,
                 const torch::nn::Module& module);
// Throws std::runtime_error naming the tensor whose shape differs (another network shape).
void load_module(torch::serialize::InputArchive& archive, const std::string& prefix,
                 torch::nn::Module& module);
void save_optimizer(torch::serialize::OutputArchive& archive, const std::string& prefix,
                    const torch::optim::Optimizer& optimizer);
void load_optimizer(torch::serialize::InputArchive& archive, const std::string& prefix,
                    torch::optim::Optimizer& optimizer);

// Clips the global gradient norm of `parameters` to max_norm when max_norm > 0.
void clip_gradients(const std::vector<torch::Tensor>& parameters, double max_norm);

}  // namespace auvtrack::rl
