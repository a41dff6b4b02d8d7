#include "env/metrics.h"

#include <cmath>
#include <limits>

namespace auvtrack {

void MetricsAccumulator::reset(const Scenario& scenario) {
  num_auvs_ = scenario.num_auvs();
  horizon_ = scenario.time.max_decisions;
  band_inner_ = scenario.success.band_inner_m;
  band_outer_ = scenario.success.band_outer_m;
  formation_distance_ = scenario.formation_distance();
  step_ = 0;
  system_first_contact_ = -1;
  system_success_steps_ = 0;
  formation_error_sum_ = 0.0;
  formation_steps_ = 0;
  estimation_error_sq_sum_ = 0.0;
  first_contact_.assign(num_auvs_, -1);
  success_steps_.assign(num_auvs_, 0);
  collided_ever_.assign(num_auvs_, false);
  in_contact_before_.assign(num_auvs_, false);
  collisions_.assign(num_auvs_, 0);
  collision_steps_.assign(num_auvs_, 0);
}

void MetricsAccumulator::record(const MetricStep& s) {
  ++step_;
  estimation_error_sq_sum_ += s.estimation_error_sq_m2;
  bool any_success = false;
  for (int i = 0; i < num_auvs_; ++i) {
    const double d = s.distance_to_target_m[i];
    const bool in_band = d > band_inner_ && d < band_outer_;
    if (s.in_contact[i]) {
      ++collision_steps_[i];
      if (!in_contact_before_[i]) ++collisions_[i];
      collided_ever_[i] = true;
    }
    in_contact_before_[i] = s.in_contact[i];
    if (in_band && first_contact_[i] < 0) first_contact_[i] = step_;
    // Criteria (a) and (b) of Section IV: in the band, and no collision so far.
    const bool success = in_band && !collided_ever_[i];
    if (success) ++success_steps_[i];
    any_success = any_success || success;
    if (first_contact_[i] > 0 && (system_first_contact_ < 0)) system_first_contact_ = step_;
  }
  if (system_first_contact_ > 0) {
    if (any_success) ++system_success_steps_;
    if (num_auvs_ >= 2) {
      double sum = 0.0;
      int pairs = 0;
      for (int i = 0; i < num_auvs_; ++i) {
        for (int j = i + 1; j < num_auvs_; ++j) {
          sum += std::abs(s.pair_distance_m[pairs] - formation_distance_);
          ++pairs;
        }
      }
      formation_error_sum_ += sum / pairs;
      ++formation_steps_;
    }
  }
}

EpisodeMetrics MetricsAccumulator::finish(bool left_arena) const {
  EpisodeMetrics m;
  m.num_decisions = step_;
  m.horizon = horizon_;
  m.left_arena = left_arena;
  m.first_contact_step = first_contact_;
  m.collisions = collisions_;
  m.collision_steps = collision_steps_;
  m.per_auv_success.assign(num_auvs_, 0.0);
  for (int i = 0; i < num_auvs_; ++i) {
    if (first_contact_[i] > 0) {
      // Success steps can only occur from first contact on; the denominator runs to the
      // horizon so that an early end counts its missing steps as failures.
      m.per_auv_success[i] =
          static_cast<double>(success_steps_[i]) / (horizon_ - first_contact_[i] + 1);
    }
  }
  if (system_first_contact_ > 0) {
    m.system_success =
        static_cast<double>(system_success_steps_) / (horizon_ - system_first_contact_ + 1);
  }
  m.formation_error_m = formation_steps_ > 0 ? formation_error_sum_ / formation_steps_
                                             : std::numeric_limits<double>::quiet_NaN();
  m.estimation_rmse_m = step_ > 0 ? std::sqrt(estimation_error_sq_sum_ / step_) : 0.0;
  return m;
}

}  // namespace auvtrack
