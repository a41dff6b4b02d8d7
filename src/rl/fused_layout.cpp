#include "rl/fused_layout.h"

#include <algorithm>
#include <cstddef>

namespace auvtrack::rl {

void CriticLayout::fill_input(int samples, const float* observations, const float* actions,
                              float* input) const {
  const int agents = num_agents;
  const int obs = observation_size;
  const int per_sample = rows_per_sample();
  const auto width = static_cast<std::size_t>(input_size());
  for (int b = 0; b < samples; ++b) {
    const float* sample_obs = observations + static_cast<std::size_t>(b * agents) * obs;
    const float* sample_actions = actions + static_cast<std::size_t>(b) * agents;
    for (int r = 0; r < per_sample; ++r) {
      float* row = input + static_cast<std::size_t>(b * per_sample + r) * width;
      for (int k = 0; k < agents; ++k) {
        const int agent = (r + k) % agents;
        std::copy(sample_obs + static_cast<std::size_t>(agent) * obs,
                  sample_obs + static_cast<std::size_t>(agent + 1) * obs,
                  row + static_cast<std::size_t>(k) * obs);
        row[agents * obs + k] = sample_actions[agent];
      }
    }
  }
}

void CriticLayout::values(int samples, const float* output, float* q) const {
  if (view == CriticView::kJoint) {
    std::copy(output, output + static_cast<std::size_t>(samples) * reward_heads, q);
    return;
  }
  const int agents = num_agents;
  for (int b = 0; b < samples; ++b) {
    const float* rows = output + static_cast<std::size_t>(b) * agents;
    if (reward_heads == agents) {
      std::copy(rows, rows + agents, q + static_cast<std::size_t>(b) * agents);
    } else {
      float sum = 0.0F;
      for (int i = 0; i < agents; ++i) sum += rows[i];
      q[b] = sum / static_cast<float>(agents);
    }
  }
}

void CriticLayout::output_gradient(int samples, const float* d_q, float* d_output) const {
  if (view == CriticView::kJoint || reward_heads == num_agents) {
    std::copy(d_q, d_q + static_cast<std::size_t>(samples) * reward_heads, d_output);
    return;
  }
  const int agents = num_agents;
  for (int b = 0; b < samples; ++b) {
    for (int i = 0; i < agents; ++i) d_output[b * agents + i] = d_q[b] / static_cast<float>(agents);
  }
}

void CriticLayout::add_action_gradient(int samples, const float* d_input, float* d_action) const {
  const int agents = num_agents;
  const int per_sample = rows_per_sample();
  for (int b = 0; b < samples; ++b) {
    for (int r = 0; r < per_sample; ++r) {
      const float* row = d_input + static_cast<std::size_t>(b * per_sample + r) * agents;
      // Joint: column j is agent j. Agent-centred row i: column k is agent (i + k) mod L.
      for (int k = 0; k < agents; ++k) d_action[b * agents + (r + k) % agents] += row[k];
    }
  }
}

void ActorLayout::fill_input(int network, int samples, const float* observations, int width,
                             float* input) const {
  const int agents = num_agents;
  const int obs = observation_size;
  if (shared) {
    // Rows (b, i) in batch order; with the agent index, one-hot i after the observation.
    for (int b = 0; b < samples; ++b) {
      for (int i = 0; i < agents; ++i) {
        float* row = input + static_cast<std::size_t>(b * agents + i) * width;
        const float* source = observations + static_cast<std::size_t>(b * agents + i) * obs;
        std::copy(source, source + obs, row);
        if (agent_index) {
          std::fill(row + obs, row + width, 0.0F);
          row[obs + i] = 1.0F;
        }
      }
    }
    return;
  }
  // Agent g's network on its own observations, rows b.
  for (int b = 0; b < samples; ++b) {
    const float* source = observations + static_cast<std::size_t>(b * agents) * obs +
                          static_cast<std::size_t>(network) * obs;
    std::copy(source, source + obs, input + static_cast<std::size_t>(b) * obs);
  }
}

}  // namespace auvtrack::rl
