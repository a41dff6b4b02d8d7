// The batch layouts the fused updates (masac_fused.h, deterministic_fused.h) share: how the
// actors' and the central critics' input rows are built from a batch's observations and
// actions, how a critic's outputs become the Q values of the reward heads, and how gradients
// flow back through those layouts. Each is the hand-written twin of what networks.cpp does with
// tensors (MultiAgentActorImpl::heads, CentralCriticImpl::joint_input and evaluate).
#pragma once

#include <cstdint>
#include <vector>

#include "config/train_config.h"

namespace auvtrack::rl {

// out[k] = the sum over the shards, in shard order, of (shard.*share)[k] for k < size: the
// gradient shares of a fused update added the same way on one thread or two.
template <class Shard>
void add_shard_shares(float* out, std::int64_t size, const std::vector<Shard>& shards,
                      std::vector<float> Shard::*share) {
  for (std::int64_t k = 0; k < size; ++k) {
    float sum = 0.0F;
    for (const Shard& shard : shards) sum += (shard.*share)[static_cast<std::size_t>(k)];
    out[k] = sum;
  }
}

struct CriticLayout {
  int num_agents = 1;
  int observation_size = 1;
  int reward_heads = 1;
  CriticView view = CriticView::kJoint;

  // L rows per sample (agent-centred) or 1 (joint).
  int rows_per_sample() const { return view == CriticView::kAgentCentred ? num_agents : 1; }
  // Every observation, then every action (one per agent).
  int input_size() const { return num_agents * (observation_size + 1); }
  // Rows [samples · rows_per_sample, input_size] from observations [samples, L, obs] and actions
  // [samples, L]: row r of a sample lists the agents from agent r on.
  void fill_input(int samples, const float* observations, const float* actions, float* input) const;
  // q [samples, heads] from the critic's output rows (agent-centred: Q_i is row i's output, one
  // team head their mean).
  void values(int samples, const float* output, float* q) const;
  // ∂loss/∂output rows from ∂loss/∂q.
  void output_gradient(int samples, const float* d_q, float* d_output) const;
  // Adds to d_action [samples, L] the input gradient of the action columns, d_input [critic
  // rows, L], summed over the rows that hold each agent's action.
  void add_action_gradient(int samples, const float* d_input, float* d_action) const;
};

struct ActorLayout {
  int num_agents = 1;
  int observation_size = 1;
  bool shared = true;        // one network for every agent (else one per agent)
  bool agent_index = false;  // a shared network also reads the agent's one-hot index

  int networks() const { return shared ? 1 : num_agents; }
  // The rows network g runs on for `samples` samples: (b, i) pairs (shared) or b.
  int rows(int samples) const { return shared ? samples * num_agents : samples; }
  // The (b, i) index b·L + i of network g's row r.
  int agent_entry(int network, int row) const { return shared ? row : row * num_agents + network; }
  // Network g's input rows [rows, width] from observations [samples, L, obs].
  void fill_input(int network, int samples, const float* observations, int width,
                  float* input) const;
};

}  // namespace auvtrack::rl
