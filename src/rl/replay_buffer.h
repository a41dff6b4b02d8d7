// Preallocated ring buffer of joint transitions for the off-policy learners (MASAC, MADDPG).
// One row = (o [L, obs], a [L, A], r [heads], o' [L, obs], terminal). For `paper` with
// 3 agents, 22 observations and a team reward a row is (2·66 + 3 + 1 + 1)·4 = 548 bytes,
// so 1e6 transitions take 548 MB (bytes_per_transition() tells for any shape).
#pragma once

#include <torch/torch.h>

#include <cstdint>

#include "core/rng.h"

namespace auvtrack::rl {

struct ReplayBatch {
  torch::Tensor observations;       // [B, L, obs]
  torch::Tensor actions;            // [B, L, A] normalised to [−1, 1]
  torch::Tensor rewards;            // [B, heads] (already scaled)
  torch::Tensor next_observations;  // [B, L, obs]
  torch::Tensor terminals;          // [B, 1]: 1 where no bootstrapping from o'
};

class ReplayBuffer {
 public:
  ReplayBuffer(std::int64_t capacity, int num_agents, int observation_size, int action_size,
               int reward_heads);

  // Appends n rows from contiguous float arrays laid out as the tensors above.
  void add(int n, const float* observations, const float* actions, const float* rewards,
           const float* next_observations, const float* terminals);
  // Uniform sample with replacement of `batch` rows, indices drawn from `rng`.
  ReplayBatch sample(int batch, Rng& rng) const;

  std::int64_t size() const { return size_; }
  std::int64_t capacity() const { return capacity_; }
  std::int64_t position() const { return position_; }
  std::int64_t bytes_per_transition() const;

  // Checkpointing: the filled rows only.
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  std::int64_t capacity_;
  std::int64_t size_ = 0;
  std::int64_t position_ = 0;
  torch::Tensor observations_, actions_, rewards_, next_observations_, terminals_;
};

}  // namespace auvtrack::rl
