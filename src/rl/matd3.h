// MATD3: MADDPG (maddpg.h) with TD3's three changes (Fujimoto et al. 2018, "Addressing
// Function Approximation Error in Actor-Critic Methods"; CleanRL's td3_continuous_action.py
// reads the same): twin centralised critics whose minimum is the target (against Q's
// overestimation), target-policy smoothing (clipped Gaussian noise on the target actions), and
// an actor and target update only every policy_delay-th critic update. Deterministic
// decentralised actors; exploration as MADDPG's (Gaussian σ decaying linearly).
#pragma once

#include <cstdint>
#include <memory>

#include "config/train_config.h"
#include "core/thread_pool.h"
#include "rl/agent.h"
#include "rl/deterministic_fused.h"

namespace auvtrack::rl {

// TD3's smoothed target action (Eq. 14 of the TD3 paper):
// clip(μ_t(s') + clip(policy_noise·ε, −noise_clip, noise_clip), −1, 1), ε ~ N(0, 1) given as
// `standard_noise`. Normalised action units: ±1 are the ends of the yaw-rate range.
torch::Tensor smoothed_target_action(const torch::Tensor& target_action,
                                     const torch::Tensor& standard_noise, double policy_noise,
                                     double noise_clip);

class Matd3 final : public OffPolicyAgent {
 public:
  Matd3(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
        std::uint64_t seed, int action_size = 1);

  torch::Tensor act(const torch::Tensor& observations, Acting mode) override;
  // One critic update; the actor and the targets move on every policy_delay-th.
  UpdateStats update(const ReplayBatch& batch) override;
  void save(torch::serialize::OutputArchive& archive) override;
  void load(torch::serialize::InputArchive& archive) override;
  MultiAgentActor actor() override { return actor_; }
  void on_env_steps(std::int64_t total_env_steps) override;
  DeterministicAgentState state() const;

  // y = r + γ(1 − d)·min_j Q_t,j(s', ã'), ã' = smoothed_target_action(μ_t(s'), next_noise).
  torch::Tensor critic_target(const ReplayBatch& batch, const torch::Tensor& next_noise);

  double noise_std() const { return noise_std_; }
  std::int64_t critic_updates() const { return critic_updates_; }
  CentralCritic q1() const { return q1_; }
  CentralCritic q2() const { return q2_; }
  CentralCritic q1_target() const { return q1_target_; }
  CentralCritic q2_target() const { return q2_target_; }
  MultiAgentActor actor_target() const { return actor_target_; }

 private:
  TrainConfig config_;
  at::Generator generator_;  // exploration and smoothing noise
  double noise_std_;
  std::int64_t critic_updates_ = 0;
  MultiAgentActor actor_, actor_target_;
  CentralCritic q1_, q2_, q1_target_, q2_target_;
  // The networks' parameters, packed per role (declared after the networks: built from them).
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
  void make_fused_update(int num_agents, int observation_size, int reward_heads);
};

}  // namespace auvtrack::rl
