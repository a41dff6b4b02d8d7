// MADDPG (the paper's DDPG in multi-agent form): deterministic decentralised actors,
// a centralised critic on the joint observation and joint action, target networks for
// both, and Gaussian exploration noise whose σ decays linearly.
#pragma once

#include <memory>

#include "config/train_config.h"
#include "rl/agent.h"

namespace auvtrack::rl {

class Maddpg final : public OffPolicyAgent {
 public:
  Maddpg(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
         std::uint64_t seed);

  torch::Tensor act(const torch::Tensor& observations, Acting mode) override;
  UpdateStats update(const ReplayBatch& batch) override;
  void save(torch::serialize::OutputArchive& archive) override;
  void load(torch::serialize::InputArchive& archive) override;
  MultiAgentActor actor() override { return actor_; }
  void on_env_steps(std::int64_t total_env_steps) override;

  double noise_std() const { return noise_std_; }

 private:
  TrainConfig config_;
  int num_agents_;
  int reward_heads_;
  at::Generator generator_;
  double noise_std_;
  MultiAgentActor actor_, actor_target_;
  CentralCritic critic_, critic_target_;
  // The networks' parameters, packed (declared after the networks: built from them).
  std::unique_ptr<PackedParameters> actor_params_, actor_target_params_, critic_params_,
      critic_target_params_;
  std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_;
};

}  // namespace auvtrack::rl
