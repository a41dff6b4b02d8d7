// The reward the learners optimise, made from the env's buffers. The env always reports the
// paper's reward (Eq. 15); this adds the learner-side shaping of TrainConfig and the reward
// scale, in one place for the off-policy trainer and MAPPO.
#pragma once

#include "config/scenario.h"
#include "config/train_config.h"
#include "env/vector_env.h"

namespace auvtrack {

// Learning rewards of env copy k after a step: `heads` = 1 writes one team value,
// heads = L one value per agent (RewardDecomposition::kPerAgent). out has `heads` floats.
//   team:      s·(R + Σ_i shaping_i)
//   per agent: s·(share_i + shaping_i)
//   shaping_i = (m−1)·w3·R3_i − k_s·|d_i − r0| − k_p·max(0, 1 − n_i/D) + b·[d_i in band]
//               − P·[the episode ended by termination in this step]
// with s = reward_scale, m = collision_penalty_multiplier, k_s = standoff_penalty_per_m,
// k_p = separation_penalty, D = separation_distance_m, n_i = distance to the nearest AUV,
// b = band_bonus, the band the open interval (success.band_inner_m, band_outer_m) and
// P = termination_penalty.
void learning_rewards(const TrainConfig& train, const Scenario& scenario,
                      const OwnedVectorEnvBuffers& buffers, int k, int agents, int heads,
                      float* out);

}  // namespace auvtrack
