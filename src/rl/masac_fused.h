// The gradients of one MASAC update (masac.cpp, Algorithm 1 lines 10–12) computed by hand with
// DenseMlp (dense_mlp.h) instead of LibTorch autograd: the same losses, the same noise, the
// same networks (their parameters are read from and their gradients written to the packed
// buffers LibTorch's optimisers step), so a run with `update_kernels = "fused"` follows the
// one with "libtorch" to float rounding (tests/rl/masac_fused_test.cpp).
//
// The batch is cut into kShards fixed halves; each computes its share of every gradient on its
// own buffers, and the shares are added in shard order. With two threads the halves run side by
// side, with one after each other: the same operations either way, so the result does not
// depend on the thread count (bit for bit).
#pragma once

#include <array>
#include <vector>

#include "config/train_config.h"
#include "core/thread_pool.h"
#include "rl/dense_mlp.h"
#include "rl/fused_layout.h"
#include "rl/networks.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl {

class FusedMasacGradients {
 public:
  static constexpr int kShards = 2;

  struct Networks {
    const MultiAgentActorImpl& actor;
    const CentralCriticImpl& q1;
    const CentralCriticImpl& q2;
    const CentralCriticImpl& q1_target;
    const CentralCriticImpl& q2_target;
    const PackedParameters& actor_params;          // trainable: its gradient buffer is written
    const PackedParameters& critic_params;         // trainable: q1 then q2
    const PackedParameters& critic_target_params;  // q1_target then q2_target
  };

  // What the update reports besides the gradients.
  struct Result {
    double critic_loss = 0;  // MSE of Q1 plus MSE of Q2 against the target
    double q_mean = 0;       // mean of Q1 on the batch
    double actor_loss = 0;
    double entropy = 0;                     // −mean log π(ã|s)
    std::vector<float> log_alpha_gradient;  // [L]: ∂/∂log α_i of −log α_i·(log π_i + H)
  };

  // Networks with one action per agent (the yaw rate); throws std::invalid_argument otherwise.
  FusedMasacGradients(const TrainConfig& config, int num_agents, int observation_size,
                      int reward_heads, const Networks& networks);
  ~FusedMasacGradients();
  FusedMasacGradients(const FusedMasacGradients&) = delete;
  FusedMasacGradients& operator=(const FusedMasacGradients&) = delete;

  // Writes the critics' gradient (critic loss, line 11) and the actor's (line 12, through the
  // critics as they are, before any step) into the packed gradient buffers. noise and
  // next_noise are the standard-normal draws [B, L] of ã and ã'; alpha [L] = exp(log α).
  // `pool` (2 threads) runs the shards side by side; nullptr runs them on this thread.
  Result compute(const ReplayBatch& batch, const float* next_noise, const float* noise,
                 const float* alpha, ThreadPool* pool);

 private:
  struct Shard;
  // Cuts a batch of batch_size rows into the shards and sizes their buffers.
  void size_shards(int batch_size);
  void run_shard(Shard& shard, const ReplayBatch& batch, const float* next_noise,
                 const float* noise, const float* alpha, int batch_size);
  // Squashed-Gaussian samples of the actor on the shard's observations `observations`
  // [sb, L, obs] with `noise` [sb, L]: fills shard.action/log_prob (and the intermediates).
  void sample_actions(Shard& shard, const float* observations, const float* noise);
  // The actor's backward pass from ∂loss/∂action and ∂loss/∂log π [sb, L] of the last sample.
  void actor_backward(Shard& shard, const float* d_action, const float* d_log_prob);

  int num_agents_;
  int observation_size_;
  int reward_heads_;
  int batch_size_ = 0;  // the rows the shards are cut for (size_shards)
  double gamma_;
  double target_entropy_;
  CriticLayout critic_layout_;
  ActorLayout actor_layout_;
  int critic_rows_per_sample_;  // L (agent-centred) or 1 (joint)
  int critic_input_size_;
  std::vector<DenseMlp> actor_networks_;  // one if shared, else L
  DenseMlp q1_, q2_, q1_target_, q2_target_;
  float* actor_gradient_;
  float* critic_gradient_;
  const float* actor_values_;
  const float* critic_values_;
  const float* critic_target_values_;
  std::int64_t actor_size_, critic_size_;
  std::vector<Shard> shards_;
};

}  // namespace auvtrack::rl
