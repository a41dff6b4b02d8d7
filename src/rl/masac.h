// Multi-agent soft actor-critic (Algorithm 1): decentralised squashed-Gaussian
// actors, centralised twin critics on the joint observation and joint action, target
// critics with Polyak averaging, and automatic entropy tuning per agent.
#pragma once

#include <memory>

#include "config/train_config.h"
#include "core/thread_pool.h"
#include "rl/agent.h"
#include "rl/masac_fused.h"

namespace auvtrack::rl {

class Masac final : public OffPolicyAgent {
 public:
  // reward_heads: 1 for a team reward (Eq. 15), L for per-agent rewards.
  Masac(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
        std::uint64_t seed, int action_size = 1);

  torch::Tensor act(const torch::Tensor& observations, Acting mode) override;
  UpdateStats update(const ReplayBatch& batch) override;
  void save(torch::serialize::OutputArchive& archive) override;
  void load(torch::serialize::InputArchive& archive) override;
  MultiAgentActor actor() override { return actor_; }

  torch::Tensor alpha() const { return log_alpha_.exp().detach(); }  // [L]

  // Copies of the packed parameters and of the last update's gradients (tests, diagnostics).
  struct State {
    torch::Tensor actor, critics, critic_targets, log_alpha;  // parameters
    torch::Tensor actor_gradient, critic_gradient, log_alpha_gradient;
  };
  State state() const;

 private:
  UpdateStats update_critics(const ReplayBatch& batch, const torch::Tensor& next_noise,
                             const torch::Tensor& alpha);
  UpdateStats update_actor_and_alpha(const ReplayBatch& batch, const torch::Tensor& noise);
  // update_kernels = fused: the same update with the gradients of FusedMasacGradients.
  UpdateStats fused_update(const ReplayBatch& batch, const torch::Tensor& next_noise,
                           const torch::Tensor& noise, const torch::Tensor& alpha);
  void refresh_mirrors();  // mirrors ← actor and critics

  TrainConfig config_;
  int num_agents_;
  int reward_heads_;
  int action_size_;          // per agent
  at::Generator generator_;  // all policy noise; drawn on the calling thread only

  MultiAgentActor actor_;
  CentralCritic q1_, q2_, q1_target_, q2_target_;
  // Read-only copies used by the half of an update that runs beside the other half:
  // the critic update samples a' from actor_mirror_, the actor update differentiates
  // through q*_mirror_. Both are refreshed after every update, so the result is the
  // same whether the halves run on one thread or two.
  MultiAgentActor actor_mirror_;
  CentralCritic q1_mirror_, q2_mirror_;
  // The parameters above, packed per role (declared after the networks: built from them).
  std::unique_ptr<PackedParameters> actor_params_, critic_params_, critic_target_params_,
      critic_mirror_params_, actor_mirror_params_;
  torch::Tensor log_alpha_;  // [L]
  std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_, alpha_optimizer_;
  std::unique_ptr<ThreadPool> pool_;  // 2 threads when config.threads = 2: critic ∥ actor
  std::unique_ptr<FusedMasacGradients> fused_;  // update_kernels = fused
};

}  // namespace auvtrack::rl
