// N copies of the tracking env stepped in one call, writing straight into caller-owned
// contiguous float buffers (EnvPool / PufferLib style) that a learner wraps without a copy.
// Copies reset themselves when their episode ends (auto-reset).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "core/thread_pool.h"
#include "env/tracking_env.h"

namespace auvtrack {

// Row-major float32 arrays owned by the caller; N = num_envs, L = agents.
struct VectorEnvBuffers {
  float* observations = nullptr;           // [N, L, observation_size]
  float* states = nullptr;                 // [N, state_size]
  float* rewards = nullptr;                // [N, L]
  float* terminations = nullptr;           // [N] 1.0 when the episode ended by termination
  float* truncations = nullptr;            // [N] 1.0 when it ended at max_decisions
  float* final_observations = nullptr;     // [N, L, observation_size] last obs of an ended episode
  float* final_states = nullptr;           // [N, state_size] (optional: may be null)
  float* reward_terms = nullptr;           // [N, 4] R1..R4 team sums (optional: may be null)
  float* reward_shares = nullptr;          // [N, L] each agent's share of Eq. 15 (optional)
  float* collision_terms = nullptr;        // [N, L] R3_i of each agent (optional)
  float* target_distances = nullptr;       // [N, L] d_i, AUV i to the target [m] (optional)
  float* nearest_auv_distances = nullptr;  // [N, L] to the nearest other AUV [m], +inf if L = 1
};

// Owns buffers of the right size, for callers that do not bring their own.
struct OwnedVectorEnvBuffers {
  std::vector<float> observations, states, rewards, terminations, truncations, final_observations,
      final_states, reward_terms, reward_shares, collision_terms, target_distances,
      nearest_auv_distances;
  VectorEnvBuffers view();
};

class VectorEnv {
 public:
  // Bounds of the constructor's arguments: num_envs in [1, kMaxEnvs], num_threads in
  // [1, kMaxThreads] (more threads than copies run as many threads as copies).
  static constexpr int kMaxEnvs = 1 << 20;
  static constexpr int kMaxThreads = 256;

  // Copy k starts its episodes from seeds drawn from a stream seeded with
  // derive_seed(seed, k): results depend on (seed, k) only, never on num_threads. Throws
  // std::invalid_argument naming the argument and its range when one is out of bounds.
  VectorEnv(const Scenario& scenario, int num_envs, std::uint64_t seed, int num_threads = 1);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_agents() const { return envs_.front().num_agents(); }
  int observation_size() const { return envs_.front().observation_size(); }
  int state_size() const { return envs_.front().state_size(); }
  int action_size() const { return envs_.front().action_size(); }  // per agent
  const TrackingEnv& env(int k) const { return envs_[k]; }
  OwnedVectorEnvBuffers allocate_buffers() const;

  void bind(const VectorEnvBuffers& buffers);  // required before reset()/step()
  void reset();                                // new episodes in every copy
  // actions: [N, L, action_size]: yaw rates [rad/s] (and surge speeds [m/s], commanded surge).
  // Copies whose episode ended are reset afterwards: `observations` then holds the new episode's
  // first observation, `final_observations` the ended episode's last one, and finished_episode(k)
  // its metrics.
  void step(const float* actions);

  // Metrics of the episode copy k finished in the last step(), if it finished one.
  const std::optional<EpisodeMetrics>& finished_episode(int k) const { return finished_[k]; }
  // Episode seed copy k is currently running (for replaying it alone).
  std::uint64_t episode_seed(int k) const { return episode_seeds_[k]; }

  // Where every copy's seed stream stands, for checkpoints. restore() puts each copy at
  // the start of its current episode (re-reset with its episode seed) and rewrites the
  // observation buffers; an episode in progress when the state was taken starts over.
  struct SeedState {
    std::vector<std::array<std::uint64_t, 4>> streams;
    std::vector<std::uint64_t> episode_seeds;
  };
  SeedState seed_state() const;
  void restore(const SeedState& state);

 private:
  void reset_copy(int k);
  void write_outputs(int k, float* observations, float* states) const;

  std::vector<TrackingEnv> envs_;
  std::vector<Rng> seed_streams_;
  std::vector<std::uint64_t> episode_seeds_;
  std::vector<std::optional<EpisodeMetrics>> finished_;
  std::unique_ptr<ThreadPool> pool_;
  VectorEnvBuffers buffers_;
  bool bound_ = false;
};

}  // namespace auvtrack
