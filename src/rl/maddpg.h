// MADDPG (the paper's DDPG in multi-agent form): deterministic decentralised actors,
// a centralised critic on the joint observation and joint action, target networks for
// both, and Gaussian exploration noise whose σ decays linearly.
#pragma once

#include <memory>

#include "config/train_config.h"
#include "core/thread_pool.h"
#include "rl/agent.h"
#include "rl/deterministic_fused.h"

namespace auvtrack::rl {

class Maddpg final : public OffPolicyAgent {
 public:
  Maddpg(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
         std::uint64_t seed, int action_size = 1);

  torch::Tensor act(const torch::Tensor& observations, Acting mode) override;
  UpdateStats update(const ReplayBatch& batch) override;
  void save(torch::serialize::OutputArchive& archive) override;
  void load(torch::serialize::InputArchive& archive) override;
  MultiAgentActor actor() override { return actor_; }
  void on_env_steps(std::int64_t total_env_steps) override;
  DeterministicAgentState state() const;

  double noise_std() const { return noise_std_; }
  CentralCritic critic() const { return critic_; }
  CentralCritic critic_target() const { return critic_target_; }
  MultiAgentActor actor_target() const { return actor_target_; }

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
  // update_kernels = "fused": the gradients by hand (deterministic_fused.h); its shards run
  // side by side on pool_ when config.threads >= 2.
  std::unique_ptr<FusedDeterministicGradients> fused_;
  std::unique_ptr<ThreadPool> pool_;

  // The LibTorch gradients (update_kernels = "libtorch") of the critic loss and the actor loss.
  UpdateStats critic_gradient(const ReplayBatch& batch, const torch::Tensor& next_noise);
  double actor_gradient(const ReplayBatch& batch);
  // Builds fused_ and pool_ when the config asks for fused kernels.
  void make_fused_update(int observation_size);
};

}  // namespace auvtrack::rl
