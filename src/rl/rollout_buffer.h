// On-policy storage for MAPPO: one rollout of T decisions of N vectorized env copies, and
// GAE(λ) over it. Rows are [T, N, ...] float32 tensors; H = reward heads (1 team, L per-agent).
#pragma once

#include <torch/torch.h>

namespace auvtrack::rl {

struct GaeResult {
  torch::Tensor advantages;  // [T, N, H]
  torch::Tensor returns;     // advantages + values: the value targets
};

// Generalised advantage estimation (Schulman et al. 2016) with episode ends inside the rollout.
//   rewards, values       [T, N, H]  (values in reward units)
//   dones                 [T, N]     1 where the episode ended at decision t (termination,
//                                    truncation, or a cut when resuming mid-episode)
//   bootstrap_values      [T, N, H]  where dones = 1: V(final state) if the end is bootstrapped
//                                    (truncation; arena exit with bootstrap_on_arena_exit; a
//                                    cut), 0 for a real termination; ignored where dones = 0
//   last_values           [N, H]     V of the state after the last decision
// δ_t = r_t + γ·V_next − V_t, V_next = bootstrap_t if done_t, else V_{t+1} (last_values at T−1);
// A_t = δ_t + γλ(1 − done_t)·A_{t+1}, accumulated in double.
GaeResult compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                      const torch::Tensor& dones, const torch::Tensor& bootstrap_values,
                      const torch::Tensor& last_values, double gamma, double lambda);

class RolloutBuffer {
 public:
  RolloutBuffer(int steps, int num_envs, int num_agents, int observation_size, int state_size,
                int heads, int action_size = 1);

  int capacity() const { return steps_; }
  int size() const { return size_; }
  bool full() const { return size_ == steps_; }
  void clear() { size_ = 0; }

  // Appends decision t = size(): observations [N, L, obs] and states [N, S] as the env wrote
  // them, the pre-squash samples z [N, L, 1], their log-probs [N, L], the critic's raw outputs
  // [N, H]. Its outcome is zero (not done) until set_outcome().
  void add_decision(const float* observations, const float* states, const torch::Tensor& pre_squash,
                    const torch::Tensor& log_probs, const torch::Tensor& raw_values);
  // The outcome of the last added decision: rewards [N, H] (learning rewards), dones [N],
  // bootstrap values [N, H] (read where dones = 1).
  void set_outcome(const float* rewards, const float* dones, const torch::Tensor& bootstrap_values);
  // Ends copy k's episode at the last stored decision, bootstrapped with `value` [H] (for a
  // resume that restarts the episode copy k was in the middle of).
  void cut(int k, const torch::Tensor& value);

  // The first size() rows, [size, N, ...].
  torch::Tensor observations() const { return observations_.narrow(0, 0, size_); }
  torch::Tensor states() const { return states_.narrow(0, 0, size_); }
  torch::Tensor pre_squash() const { return pre_squash_.narrow(0, 0, size_); }
  torch::Tensor log_probs() const { return log_probs_.narrow(0, 0, size_); }
  torch::Tensor raw_values() const { return raw_values_.narrow(0, 0, size_); }
  torch::Tensor rewards() const { return rewards_.narrow(0, 0, size_); }
  torch::Tensor dones() const { return dones_.narrow(0, 0, size_); }
  torch::Tensor bootstrap_values() const { return bootstrap_values_.narrow(0, 0, size_); }

  // Checkpointing: the filled rows only, under "rollout/".
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  int steps_;
  int size_ = 0;
  torch::Tensor observations_, states_, pre_squash_, log_probs_, raw_values_, rewards_, dones_,
      bootstrap_values_;
};

}  // namespace auvtrack::rl
