// The gradients of one MADDPG or MATD3 update (maddpg.cpp, matd3.cpp) computed by hand with
// DenseMlp (dense_mlp.h) instead of LibTorch autograd, as masac_fused.h does for MASAC: the
// same losses, the same noise, the same networks (parameters read from, gradients written to
// the packed buffers LibTorch's optimisers step), so a run with `update_kernels = "fused"`
// follows the one with "libtorch" to float rounding (tests/rl/deterministic_fused_test.cpp).
//
// The two learners differ only in what this class is given: MADDPG one critic and no target
// smoothing, MATD3 twin critics (the target takes their minimum) and TD3's smoothing noise. The
// critic and the actor gradients are separate calls, because both learners step the critic
// before the actor's loss is taken through it.
//
// As in the MASAC update, the batch is cut into kShards fixed halves whose gradient shares are
// added in shard order, so one or two threads give the same result bit for bit.
#pragma once

#include <functional>
#include <vector>

#include "config/train_config.h"
#include "core/thread_pool.h"
#include "rl/dense_mlp.h"
#include "rl/fused_layout.h"
#include "rl/networks.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl {

// A MADDPG or MATD3 agent's packed parameters and last gradients (copies), for tests.
struct DeterministicAgentState {
  torch::Tensor actor, actor_target, critics, critic_targets;
  torch::Tensor actor_gradient, critic_gradient;
};

DeterministicAgentState deterministic_agent_state(const PackedParameters& actor,
                                                  const PackedParameters& actor_target,
                                                  const PackedParameters& critics,
                                                  const PackedParameters& critic_targets);

class FusedDeterministicGradients {
 public:
  static constexpr int kShards = 2;

  struct Networks {
    const MultiAgentActorImpl& actor;
    const MultiAgentActorImpl& actor_target;
    std::vector<const CentralCriticImpl*> critics;         // 1 (MADDPG) or 2 (MATD3)
    std::vector<const CentralCriticImpl*> critic_targets;  // as many
    const PackedParameters& actor_params;                  // trainable: its gradient is written
    const PackedParameters& actor_target_params;
    const PackedParameters& critic_params;  // trainable: the critics in order
    const PackedParameters& critic_target_params;
  };

  // TD3's target-policy smoothing: ã' = clip(μ_t(s') + clip(policy_noise·ε, ±noise_clip), ±1).
  struct Smoothing {
    bool enabled = false;
    double policy_noise = 0.0;
    double noise_clip = 0.0;
  };

  struct CriticResult {
    double critic_loss = 0;  // Σ over the critics of MSE(Q_c, y)
    double q_mean = 0;       // mean of the first critic on the batch
  };

  // Deterministic actors with one action per agent; throws std::invalid_argument otherwise.
  FusedDeterministicGradients(const TrainConfig& config, int num_agents, int observation_size,
                              int reward_heads, const Networks& networks, Smoothing smoothing);
  ~FusedDeterministicGradients();
  FusedDeterministicGradients(const FusedDeterministicGradients&) = delete;
  FusedDeterministicGradients& operator=(const FusedDeterministicGradients&) = delete;

  // Writes the critics' gradient of Σ_c MSE(Q_c(s, a), y), y = r + γ(1 − d)·min_c Q_t,c(s', ã')
  // and ã' the target actors' (smoothed with next_noise [B, L], standard normal, when
  // smoothing is on; nullptr otherwise) into the critic gradient buffer.
  CriticResult critic_gradient(const ReplayBatch& batch, const float* next_noise, ThreadPool* pool);
  // Writes the actors' gradient of −mean Q_1(s, μ(s)) through the first critic as it is now
  // into the actor gradient buffer; returns that loss.
  double actor_gradient(const ReplayBatch& batch, ThreadPool* pool);

 private:
  struct Shard;
  void size_shards(int batch_size);
  void run_shards(ThreadPool* pool, const std::function<void(Shard&)>& work);
  void critic_shard(Shard& shard, const ReplayBatch& batch, const float* next_noise);
  void actor_shard(Shard& shard, const ReplayBatch& batch);
  // tanh of the networks' outputs for the shard's observations [sb, L, obs] into shard.action,
  // with `networks` (the actor's or the target actor's) reading `values`.
  void act(Shard& shard, const std::vector<DenseMlp>& networks, const float* values,
           const float* observations);
  // The batch's rows (checked), cutting the shards anew for another batch size.
  int prepare(const ReplayBatch& batch);

  int num_agents_;
  int observation_size_;
  int reward_heads_;
  int batch_size_ = 0;
  double gamma_;
  Smoothing smoothing_;
  CriticLayout critic_layout_;
  ActorLayout actor_layout_;
  std::vector<DenseMlp> actor_networks_, actor_target_networks_;
  std::vector<DenseMlp> critics_, critic_targets_;
  float* actor_gradient_;
  float* critic_gradient_;
  const float* actor_values_;
  const float* actor_target_values_;
  const float* critic_values_;
  const float* critic_target_values_;
  std::int64_t actor_size_, critic_size_;
  std::vector<Shard> shards_;
};

}  // namespace auvtrack::rl
