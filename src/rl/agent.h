// What the trainer loop needs from an off-policy multi-agent learner (MASAC, MADDPG):
// acting on a batch of joint observations, one gradient update from a replay batch,
// and its complete state for checkpoints.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

#include "rl/networks.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl {

// Scalars logged per update (loss names → values), averaged per episode by the trainer.
using UpdateStats = std::map<std::string, double>;

class OffPolicyAgent {
 public:
  virtual ~OffPolicyAgent() = default;
  // observations [N, L, obs] → actions [N, L, 1] in [−1, 1]; explore = sample / add noise.
  virtual torch::Tensor act(const torch::Tensor& observations, bool explore) = 0;
  virtual UpdateStats update(const ReplayBatch& batch) = 0;
  virtual void save(torch::serialize::OutputArchive& archive) = 0;
  virtual void load(torch::serialize::InputArchive& archive) = 0;
  // The decentralised policy alone, for evaluation and deployment.
  virtual MultiAgentActor actor() = 0;
  // Called once per env decision (noise schedules).
  virtual void on_env_steps(std::int64_t /*total_env_steps*/) {}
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
