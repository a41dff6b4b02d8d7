#include "control/rollout.h"

#include <fmt/ostream.h>

#include <algorithm>

#include "core/rng.h"

namespace auvtrack {

std::uint64_t evaluation_episode_seed(std::uint64_t seed, int episode) {
  constexpr std::uint64_t kEvaluationDomain = 0x6576616c75617465ULL;  // "evaluate"
  return derive_seed(seed ^ kEvaluationDomain, static_cast<std::uint64_t>(episode));
}

void write_trajectory_header(std::ostream& out) { out << "step,t,vehicle,x,y,heading\n"; }

void write_trajectory_rows(std::ostream& out, const TrackingEnv& env) {
  const WorldState& w = env.world();
  fmt::print(out, "{},{},target,{},{},{}\n", w.decision_step, w.time_s, w.target.position_m.x,
             w.target.position_m.y, w.target.heading_rad);
  for (std::size_t i = 0; i < w.auvs.size(); ++i) {
    fmt::print(out, "{},{},auv{},{},{},{}\n", w.decision_step, w.time_s, i, w.auvs[i].position_m.x,
               w.auvs[i].position_m.y, w.auvs[i].heading_rad);
  }
}

EvaluationResult evaluate_policy(const Scenario& scenario, Policy& policy, int episodes,
                                 std::uint64_t seed, std::ostream* trajectory, int first_episode,
                                 const EpisodeProgress& on_episode, InstanceSplit split) {
  EvaluationResult result;
  result.split = split;
  TrackingEnv env(scenario, split);
  PolicyActions actions;
  for (int e = 0; e < episodes; ++e) {
    const std::uint64_t episode_seed = evaluation_episode_seed(seed, first_episode + e);
    env.reset(episode_seed);
    result.instance_draws += env.instance_attempts();
    policy.reset(env, episode_seed);
    std::ostream* out = e == 0 ? trajectory : nullptr;
    if (out) write_trajectory_rows(*out, env);
    double team_return = 0.0;
    while (!env.done()) {
      env.step(actions(policy, env));
      team_return += env.rewards()[0];
      if (out) write_trajectory_rows(*out, env);
    }
    result.episodes.push_back(env.metrics());
    result.returns.push_back(team_return);
    if (on_episode) on_episode(e + 1);
  }
  // Distinct instance seeds: one per episode seed for a distribution (equal episode seeds give
  // equal instances).
  if (is_distribution(scenario)) {
    std::vector<std::uint64_t> seeds;
    for (int e = 0; e < episodes; ++e) {
      seeds.push_back(instance_seed(split, evaluation_episode_seed(seed, first_episode + e)));
    }
    std::sort(seeds.begin(), seeds.end());
    result.distinct_instances =
        static_cast<int>(std::unique(seeds.begin(), seeds.end()) - seeds.begin());
  }
  return result;
}

SimulatedEpisode simulate_episode(const Scenario& scenario, Policy& policy, std::uint64_t seed,
                                  std::ostream* trajectory, InstanceSplit split) {
  TrackingEnv env(scenario, split);
  env.reset(seed);
  policy.reset(env, seed);
  if (trajectory) write_trajectory_rows(*trajectory, env);
  PolicyActions actions;
  SimulatedEpisode episode;
  RewardTerms& sums = episode.reward_term_sums;
  while (!env.done()) {
    env.step(actions(policy, env));
    episode.return_agent0 += env.rewards()[0];
    const RewardTerms& t = env.reward_terms();
    sums.approach += t.approach;
    sums.follow += t.follow;
    sums.collision += t.collision;
    sums.formation += t.formation;
    if (trajectory) write_trajectory_rows(*trajectory, env);
  }
  episode.metrics = env.metrics();
  return episode;
}

}  // namespace auvtrack
