// Episodes of a policy in the env: the one loop that evaluation, training-time evaluation and
// `simulate` run (below rl/ and eval/, which both use it).
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <vector>

#include "config/scenario.h"
#include "control/policy.h"
#include "env/metrics.h"
#include "env/tracking_env.h"

namespace auvtrack {

// Evaluation episode seeds live in their own domain, disjoint from training's streams.
std::uint64_t evaluation_episode_seed(std::uint64_t seed, int episode);

struct EvaluationResult {
  std::vector<EpisodeMetrics> episodes;
  std::vector<double> returns;  // team return (agent 0's), unscaled
  // The instances the episodes ran on (config/scenario_distribution.h): the split, the number
  // of distinct instance seeds (1 for a fixed scenario) and the draws made (rejections
  // included; equal to the episodes when none was rejected).
  InstanceSplit split = InstanceSplit::kTest;
  int distinct_instances = 1;
  long long instance_draws = 0;
};

// Called after each finished episode with the number of episodes this call has finished.
using EpisodeProgress = std::function<void(int episodes_done)>;

// Runs evaluation episodes first_episode .. first_episode + episodes − 1 of `seed`; when
// `trajectory` is given, the first of them is written to it (CSV rows without header:
// step,t,vehicle,x,y,heading). Episode k is the same whichever call runs it. A distribution
// draws each episode's instance from `split` (held-out test instances by default).
EvaluationResult evaluate_policy(const Scenario& scenario, Policy& policy, int episodes,
                                 std::uint64_t seed, std::ostream* trajectory = nullptr,
                                 int first_episode = 0, const EpisodeProgress& on_episode = {},
                                 InstanceSplit split = InstanceSplit::kTest);

void write_trajectory_header(std::ostream& out);
void write_trajectory_rows(std::ostream& out, const TrackingEnv& env);

// One episode of `simulate`: the env is reset with `seed` itself (not an evaluation seed).
struct SimulatedEpisode {
  EpisodeMetrics metrics;
  double return_agent0 = 0.0;
  RewardTerms reward_term_sums;  // each term summed over the episode's decisions
};
// Writes the trajectory (CSV rows without header, as evaluate_policy) when given.
SimulatedEpisode simulate_episode(const Scenario& scenario, Policy& policy, std::uint64_t seed,
                                  std::ostream* trajectory = nullptr,
                                  InstanceSplit split = InstanceSplit::kTest);
}  // namespace auvtrack
