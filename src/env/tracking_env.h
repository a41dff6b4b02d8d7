// The multi-AUV tracking MDP on top of the world: observations
// (docs/model.md#observed-quantities), rewards (Eq. 11–15, docs/model.md#reward-signs),
// terminations (docs/model.md#arena-exit) and metrics (docs/model.md#success-metrics).
// One agent per AUV; the action of agent i is its yaw rate ω_i [rad/s], and with
// auv.surge = "commanded" also its surge speed through the water u_i [m/s]: (ω_i, u_i).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "config/scenario_distribution.h"
#include "env/metrics.h"
#include "env/observation_layout.h"
#include "env/target_estimator.h"
#include "sim/world.h"

namespace auvtrack {

// Unweighted team sums of the four reward terms of one decision.
struct RewardTerms {
  double approach = 0.0;   // R1 = −Σ d_i (Eq. 11)
  double follow = 0.0;     // Σ_i R2_i (Eq. 12)
  double collision = 0.0;  // Σ_i R3_i (Eq. 13)
  double formation = 0.0;  // Σ_{i<j} R4_ij (Eq. 14, as a penalty)
};
inline constexpr int kNumRewardTerms = 4;

class TrackingEnv {
 public:
  // A fixed scenario, or a distribution (config/scenario_distribution.h): then every reset(seed)
  // draws the instance of `split` for that seed (the same seed, the same instance). Throws
  // std::invalid_argument when a drawn instance's observation or agents differ from the first's.
  explicit TrackingEnv(Scenario scenario, InstanceSplit split = InstanceSplit::kTrain);

  int num_agents() const { return num_auvs_; }
  int observation_size() const { return observation_layout_.size(); }  // per agent
  int state_size() const { return state_size_; }                       // global state
  // Numbers per agent in an action: 1 (ω), or 2 (ω, u) with commanded surge.
  int action_size() const { return action_size_; }
  // Bounds of action element `dim` (0 = ω [rad/s], 1 = u [m/s]).
  double action_low(int dim = 0) const { return model_.scenario.auv.action_low(dim); }
  double action_high(int dim = 0) const { return model_.scenario.auv.action_high(dim); }
  // The instance of the current episode (the scenario itself when it is fixed).
  const Scenario& scenario() const { return model_.scenario; }
  // What the env was made with: the fixed scenario or the distribution.
  const Scenario& source_scenario() const { return source_; }
  InstanceSplit split() const { return split_; }
  // The instance stream of the following resets.
  void set_split(InstanceSplit split) { split_ = split; }
  // Draws the instance of the last reset made (1 for a fixed scenario).
  int instance_attempts() const { return instance_attempts_; }
  const WorldModel& model() const { return model_; }
  const WorldState& world() const { return world_; }
  // The world as the AUVs' own sensors read it: the world itself, but with every AUV's heading
  // plus auv.heading_bias_rad when that is not 0. Observations and the built-in controllers
  // (all but mpc-oracle) see this.
  const WorldState& sensed_world() const {
    return model_.scenario.auv.heading_bias_rad == 0.0 ? world_ : sensed_world_;
  }
  // Names of the observation elements, in order (docs/reference/observation.md explains
  // each segment).
  std::vector<std::string> observation_labels() const;
  const ObservationLayout& observation_layout() const { return observation_layout_; }

  void reset(std::uint64_t seed);
  // One decision for all agents: num_agents × action_size numbers, agent by agent (ω_0, [u_0,]
  // ω_1, ...). Throws std::invalid_argument on a wrong count or a non-finite action; finite
  // actions are clipped to their bounds (the AUV's limits).
  void step(std::span<const float> actions);
  void step(std::span<const double> actions);
  // The surge speeds [m/s] the AUVs were commanded in the last step (auv.speed_mps each with
  // held surge).
  std::span<const double> surge_commands() const { return surge_; }

  // Outputs of the last reset/step.
  void write_observations(float* out) const;                    // [num_agents × observation_size]
  void write_state(float* out) const;                           // [state_size]
  std::span<const double> rewards() const { return rewards_; }  // one per agent
  const RewardTerms& reward_terms() const { return terms_; }
  // Each agent's share of Eq. 15 (own R1, R2, R3 terms and half of each R4 pair it is in,
  // weighted); the shares sum to the team reward. `individual` mode rewards are these.
  std::span<const double> reward_shares() const { return reward_shares_; }
  // R3_i of each agent (unweighted, Eq. 13).
  std::span<const double> collision_terms() const { return collision_terms_; }
  // Orbit direction s (±1) of the guidance observation now (it changes only with
  // GuidanceObservation::kReversing); 0 when the guidance is not observed.
  double guidance_direction() const { return guidance_direction_; }
  bool terminated() const { return terminated_; }  // left the arena (or collision if set)
  bool truncated() const { return truncated_; }    // reached max_decisions
  bool done() const { return terminated_ || truncated_; }
  std::span<const double> distances_to_target() const { return distance_; }  // true d_i
  // What the team believes about the target (docs/model.md#sensing): position, velocity and
  // covariance; with perfect sensing the true position and ground velocity, zero covariance.
  // Observations and the classical controllers use it; rewards and metrics use the truth.
  const TargetEstimate& target_estimate() const { return target_estimate_; }
  // The sonar and estimator; nullptr with perfect sensing.
  const TargetSensing* sensing() const { return sensing_ ? &*sensing_ : nullptr; }
  // d_ij [m] for i < j in row-major pair order (0-1, 0-2, ..., 1-2, ...).
  std::span<const double> pair_distances() const { return pair_distance_; }
  // Metrics of the episode so far (final once done()).
  EpisodeMetrics metrics() const { return metrics_.finish(world_.left_arena); }

 private:
  void load_instance(Scenario instance);
  template <class T>
  void step_actions(std::span<const T> actions);
  void step_clipped();
  void compute_geometry();
  void update_estimate(bool reset, std::uint64_t seed);
  void compute_rewards();

  Scenario source_;
  InstanceSplit split_ = InstanceSplit::kTrain;
  int instance_attempts_ = 1;
  WorldModel model_;
  WorldState world_;
  WorldState sensed_world_;  // kept only with a heading bias (sensed_world())
  int num_auvs_ = 0;
  ObservationLayout observation_layout_;
  double guidance_direction_ = 0.0;          // s of the guidance observation now; 0 = not observed
  double initial_guidance_direction_ = 0.0;  // s at reset
  bool guidance_reverses_ = false;           // kReversing or kReversingAvoiding
  bool guidance_avoids_ = false;             // kReversingAvoiding
  int state_size_ = 0;
  double formation_distance_ = 0.0;
  int action_size_ = 1;
  std::vector<double> yaw_rates_;
  std::vector<double> surge_;     // commanded surge speeds (auv.speed_mps with held surge)
  std::vector<double> distance_;  // d_i
  std::vector<double> estimated_distance_;  // |p̂_T − q_i|, the observations' d_i
  std::optional<TargetSensing> sensing_;    // absent with perfect sensing
  TargetEstimate target_estimate_;
  std::vector<double> pair_distance_;  // d_ij, i < j
  std::vector<Vec2> heading_;          // (cos φ_i, sin φ_i), for observations and the state
  std::vector<double> rewards_;
  std::vector<unsigned char> in_contact_;  // per AUV, for the metrics
  std::vector<double> formation_of_auv_;   // Σ_j R4_ij per AUV
  std::vector<double> reward_shares_;
  std::vector<double> collision_terms_;
  RewardTerms terms_;
  bool terminated_ = false;
  bool truncated_ = false;
  MetricsAccumulator metrics_;
};

}  // namespace auvtrack
