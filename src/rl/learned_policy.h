// A trained decentralised policy (the deterministic mean action of each agent's actor),
// loaded from a run directory's config.toml and policy.pt; usable wherever a built-in
// policy is (eval, simulate, Python's load_policy).
#pragma once

#include <filesystem>
#include <memory>

#include "config/train_config_loader.h"
#include "control/policy.h"
#include "core/run_file_names.h"
#include "rl/networks.h"

namespace auvtrack::rl {

// Maps a normalised action u ∈ [−1, 1] onto [lo, hi] (and back).
inline double denormalise_action(double u, double lo, double hi) {
  return 0.5 * (lo + hi) + 0.5 * (hi - lo) * u;
}
// Maps `count` normalised action elements, agent by agent (auv.action_size() per agent), onto
// their bounds: element 0 of each agent onto [ω_min, ω_max], element 1 onto [surge_min,
// surge_max].
void denormalise_actions(const AuvConfig& auv, const float* normalised, std::size_t count,
                         float* out);

class LearnedPolicy final : public Policy {
 public:
  // Throws std::runtime_error with a clear message when the directory, its config.toml or
  // the policy file (policy.pt, or best_policy.pt) is missing, damaged, or does not match the
  // scenario.
  static std::unique_ptr<LearnedPolicy> load(const std::filesystem::path& run_dir,
                                             const std::string& policy_file = kPolicyFile);
  // The policy of `actor` as it is at each call (an actor in training, evaluated between
  // updates): for agents and observations of run.scenario.
  static std::unique_ptr<LearnedPolicy> of_actor(RunConfig run, MultiAgentActor actor);

  // Throws std::invalid_argument when env's agents or observation size are not the ones the
  // policy was trained on (an env of another scenario, or without the run's learner-side
  // observation elements: evaluate on run().scenario).
  void reset(const TrackingEnv& env, std::uint64_t seed) override;
  void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) override;
  // The surge speeds of the last act() when the policy commands surge (trained with
  // auv.surge = "commanded"); else every AUV holds the env's auv.speed_mps.
  void act_surge(const TrackingEnv& env, std::span<double> surge_mps) override;
  // observations [n, L, obs] (row-major) → actions [n, L, action_size]: yaw rates [rad/s] (and
  // surge speeds [m/s]).
  void act_batch(const float* observations, int n, float* actions);

  const RunConfig& run() const { return run_; }
  int num_agents() const { return num_agents_; }
  int observation_size() const { return observation_size_; }
  int action_size() const { return action_size_; }

 private:
  LearnedPolicy(RunConfig run, MultiAgentActor actor, int num_agents, int observation_size);
  void check_env(const TrackingEnv& env) const;
  RunConfig run_;
  MultiAgentActor actor_;
  int num_agents_;
  int observation_size_;
  int action_size_;
  std::vector<float> observation_scratch_;
  std::vector<float> action_scratch_;  // the last act()'s actions [L, action_size]
};

}  // namespace auvtrack::rl
