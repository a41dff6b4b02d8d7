#include "rl/learning_reward.h"

#include <algorithm>
#include <cmath>

namespace auvtrack {

void learning_rewards(const TrainConfig& train, const Scenario& scenario,
                      const OwnedVectorEnvBuffers& buffers, int k, int agents, int heads,
                      float* out) {
  const double extra_collision =
      (train.collision_penalty_multiplier - 1.0) * scenario.reward.weight_collision;
  const double r0 = scenario.reward.standoff_radius_m;
  const float* shares = &buffers.reward_shares[k * agents];
  const float* r3 = &buffers.collision_terms[k * agents];
  const float* d = &buffers.target_distances[k * agents];
  const float* nearest = &buffers.nearest_auv_distances[k * agents];
  const double reach = train.separation_distance_m;
  const double band_inner = scenario.success.band_inner_m;
  const double band_outer = scenario.success.band_outer_m;
  const auto shaping = [&](int i) {
    const double crowding = std::max(0.0, 1.0 - static_cast<double>(nearest[i]) / reach);
    const bool in_band = d[i] > band_inner && d[i] < band_outer;
    return extra_collision * r3[i] - train.standoff_penalty_per_m * std::abs(d[i] - r0) -
           train.separation_penalty * crowding + (in_band ? train.band_bonus : 0.0);
  };
  const double ended = buffers.terminations[k] != 0.0f ? train.termination_penalty : 0.0;
  if (heads == 1) {
    double team = buffers.rewards[k * agents] - agents * ended;
    for (int i = 0; i < agents; ++i) team += shaping(i);
    out[0] = static_cast<float>(train.reward_scale * team);
  } else {
    for (int i = 0; i < agents; ++i) {
      out[i] = static_cast<float>(train.reward_scale * (shares[i] + shaping(i) - ended));
    }
  }
}

}  // namespace auvtrack
