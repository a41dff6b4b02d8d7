// Success metrics of Section IV as docs/model.md#success-metrics reads them, accumulated step by
// step. The one metrics implementation: the simulator CLI, training, evaluation and the Python
// bindings all read episodes through it.
#pragma once

#include <vector>

#include "config/scenario.h"

namespace auvtrack {

struct EpisodeMetrics {
  int num_decisions = 0;                // decisions actually run
  int horizon = 0;                      // max_decisions of the scenario
  std::vector<double> per_auv_success;  // fraction of post-contact steps successful, [0, 1]
  double system_success = 0.0;          // fraction of post-contact steps with ≥ 1 AUV successful
  std::vector<int> first_contact_step;  // 1-based decision of first d_i in band; −1 = never
  std::vector<int> collisions;          // collision onsets of each AUV (any body)
  std::vector<int> collision_steps;     // decisions in which each AUV was in contact
  double formation_error_m = 0.0;       // mean |d_ij − d0| after first contact; NaN if none
  // √(mean over the decisions of |p̂_T − p_T|²), the team's target estimate against the truth
  // after each decision (docs/model.md#sensing); 0 with perfect sensing or before a decision.
  double estimation_rmse_m = 0.0;
  bool left_arena = false;
};

// What the metrics need from one decision (its post-step state).
struct MetricStep {
  const double* distance_to_target_m;   // d_i, one per AUV
  const double* pair_distance_m;        // d_ij for i < j in row-major pair order
  const unsigned char* in_contact;      // AUV i touched anything during the decision (0/1)
  double estimation_error_sq_m2 = 0.0;  // |p̂_T − p_T|² after the decision
};

class MetricsAccumulator {
 public:
  void reset(const Scenario& scenario);
  void record(const MetricStep& step);
  // Closes the episode. Steps between the last recorded one and the horizon (an early
  // end by leaving the arena) count as unsuccessful.
  EpisodeMetrics finish(bool left_arena) const;

 private:
  int num_auvs_ = 0;
  int horizon_ = 0;
  double band_inner_ = 0.0;
  double band_outer_ = 0.0;
  double formation_distance_ = 0.0;
  int step_ = 0;
  int system_first_contact_ = -1;
  int system_success_steps_ = 0;
  double formation_error_sum_ = 0.0;
  int formation_steps_ = 0;
  double estimation_error_sq_sum_ = 0.0;
  std::vector<int> first_contact_;
  std::vector<int> success_steps_;
  std::vector<bool> collided_ever_;
  std::vector<bool> in_contact_before_;
  std::vector<int> collisions_;
  std::vector<int> collision_steps_;
};

}  // namespace auvtrack
