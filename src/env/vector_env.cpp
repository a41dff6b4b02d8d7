#include "env/vector_env.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace auvtrack {

VectorEnvBuffers OwnedVectorEnvBuffers::view() {
  return {observations.data(),    states.data(),           rewards.data(),
          terminations.data(),    truncations.data(),      final_observations.data(),
          final_states.data(),    reward_terms.data(),     reward_shares.data(),
          collision_terms.data(), target_distances.data(), nearest_auv_distances.data()};
}

VectorEnv::VectorEnv(const Scenario& scenario, int num_envs, std::uint64_t seed, int num_threads) {
  if (num_envs < 1 || num_envs > kMaxEnvs) {
    throw std::invalid_argument(
        fmt::format("VectorEnv: num_envs must be in [1, {}] (got {})", kMaxEnvs, num_envs));
  }
  if (num_threads < 1 || num_threads > kMaxThreads) {
    throw std::invalid_argument(fmt::format("VectorEnv: num_threads must be in [1, {}] (got {})",
                                            kMaxThreads, num_threads));
  }
  envs_.reserve(num_envs);
  for (int k = 0; k < num_envs; ++k) {
    envs_.emplace_back(scenario);
    seed_streams_.emplace_back(derive_seed(seed, static_cast<std::uint64_t>(k)));
  }
  episode_seeds_.assign(num_envs, 0);
  finished_.assign(num_envs, std::nullopt);
  pool_ = std::make_unique<ThreadPool>(std::min(num_threads, num_envs));
}

OwnedVectorEnvBuffers VectorEnv::allocate_buffers() const {
  const std::size_t n = envs_.size();
  const std::size_t obs = n * num_agents() * observation_size();
  OwnedVectorEnvBuffers b;
  b.observations.assign(obs, 0.0f);
  b.final_observations.assign(obs, 0.0f);
  b.states.assign(n * state_size(), 0.0f);
  b.final_states.assign(n * state_size(), 0.0f);
  b.rewards.assign(n * num_agents(), 0.0f);
  b.terminations.assign(n, 0.0f);
  b.truncations.assign(n, 0.0f);
  b.reward_terms.assign(n * kNumRewardTerms, 0.0f);
  b.reward_shares.assign(n * num_agents(), 0.0f);
  b.collision_terms.assign(n * num_agents(), 0.0f);
  b.target_distances.assign(n * num_agents(), 0.0f);
  b.nearest_auv_distances.assign(n * num_agents(), 0.0f);
  return b;
}

void VectorEnv::bind(const VectorEnvBuffers& buffers) {
  if (!buffers.observations || !buffers.states || !buffers.rewards || !buffers.terminations ||
      !buffers.truncations || !buffers.final_observations) {
    throw std::invalid_argument(
        "VectorEnv::bind: observations, states, rewards, terminations, truncations and "
        "final_observations are required");
  }
  buffers_ = buffers;
  bound_ = true;
}

void VectorEnv::write_outputs(int k, float* observations, float* states) const {
  const std::ptrdiff_t obs_stride = static_cast<std::ptrdiff_t>(num_agents()) * observation_size();
  envs_[k].write_observations(observations + k * obs_stride);
  if (states) envs_[k].write_state(states + static_cast<std::ptrdiff_t>(k) * state_size());
}

void VectorEnv::reset_copy(int k) {
  episode_seeds_[k] = seed_streams_[k].next_u64();
  envs_[k].reset(episode_seeds_[k]);
  write_outputs(k, buffers_.observations, buffers_.states);
}

void VectorEnv::reset() {
  if (!bound_) throw std::logic_error("VectorEnv::reset: bind() buffers first");
  pool_->parallel_for(num_envs(), [this](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      finished_[k].reset();
      buffers_.terminations[k] = 0.0f;
      buffers_.truncations[k] = 0.0f;
      reset_copy(k);
    }
  });
}

VectorEnv::SeedState VectorEnv::seed_state() const {
  SeedState state;
  for (const Rng& rng : seed_streams_) state.streams.push_back(rng.state());
  state.episode_seeds = episode_seeds_;
  return state;
}

void VectorEnv::restore(const SeedState& state) {
  if (!bound_) throw std::logic_error("VectorEnv::restore: bind() buffers first");
  if (state.streams.size() != envs_.size() || state.episode_seeds.size() != envs_.size()) {
    throw std::invalid_argument(fmt::format("VectorEnv::restore: state is for {} copies, not {}",
                                            state.streams.size(), envs_.size()));
  }
  for (int k = 0; k < num_envs(); ++k) {
    seed_streams_[k].set_state(state.streams[k]);
    episode_seeds_[k] = state.episode_seeds[k];
    envs_[k].reset(episode_seeds_[k]);
    finished_[k].reset();
    buffers_.terminations[k] = 0.0f;
    buffers_.truncations[k] = 0.0f;
    write_outputs(k, buffers_.observations, buffers_.states);
  }
}

void VectorEnv::step(const float* actions) {
  if (!bound_) throw std::logic_error("VectorEnv::step: bind() buffers first");
  const int agents = num_agents();
  const int per_env = agents * action_size();
  pool_->parallel_for(num_envs(), [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      TrackingEnv& env = envs_[k];
      env.step(std::span<const float>(actions + static_cast<std::ptrdiff_t>(k) * per_env, per_env));
      const std::span<const double> r = env.rewards();
      for (int i = 0; i < agents; ++i) buffers_.rewards[k * agents + i] = static_cast<float>(r[i]);
      if (buffers_.reward_shares) {
        for (int i = 0; i < agents; ++i) {
          buffers_.reward_shares[k * agents + i] = static_cast<float>(env.reward_shares()[i]);
        }
      }
      if (buffers_.collision_terms) {
        for (int i = 0; i < agents; ++i) {
          buffers_.collision_terms[k * agents + i] = static_cast<float>(env.collision_terms()[i]);
        }
      }
      if (buffers_.target_distances) {
        for (int i = 0; i < agents; ++i) {
          buffers_.target_distances[k * agents + i] =
              static_cast<float>(env.distances_to_target()[i]);
        }
      }
      if (buffers_.nearest_auv_distances) {
        float* nearest = buffers_.nearest_auv_distances + static_cast<std::ptrdiff_t>(k) * agents;
        std::fill(nearest, nearest + agents, std::numeric_limits<float>::infinity());
        const std::span<const double> pairs = env.pair_distances();
        int pair = 0;
        for (int i = 0; i < agents; ++i) {
          for (int j = i + 1; j < agents; ++j, ++pair) {
            const auto d = static_cast<float>(pairs[pair]);
            nearest[i] = std::min(nearest[i], d);
            nearest[j] = std::min(nearest[j], d);
          }
        }
      }
      if (buffers_.reward_terms) {
        const RewardTerms& t = env.reward_terms();
        float* out = buffers_.reward_terms + static_cast<std::ptrdiff_t>(k) * kNumRewardTerms;
        out[0] = static_cast<float>(t.approach);
        out[1] = static_cast<float>(t.follow);
        out[2] = static_cast<float>(t.collision);
        out[3] = static_cast<float>(t.formation);
      }
      buffers_.terminations[k] = env.terminated() ? 1.0f : 0.0f;
      buffers_.truncations[k] = env.truncated() ? 1.0f : 0.0f;
      if (env.done()) {
        write_outputs(k, buffers_.final_observations, buffers_.final_states);
        finished_[k] = env.metrics();
        reset_copy(k);
      } else {
        finished_[k].reset();
        write_outputs(k, buffers_.observations, buffers_.states);
      }
    }
  });
}

}  // namespace auvtrack
