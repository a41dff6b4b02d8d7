// Pure pursuit of the standoff circle: every AUV turns, as fast as its yaw-rate limits allow, to
// head for the point of the circle of radius r0 around the target (as the team knows it) nearest
// to itself. No orbit direction, spacing, current compensation or avoidance: the naive controller
// that the guidance laws (control/lgvf.h) and the learners are measured against.
#pragma once

#include "control/policy.h"

namespace auvtrack {

class PursuitPolicy final : public Policy {
 public:
  void reset(const TrackingEnv&, std::uint64_t) override {}
  void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) override;
};

}  // namespace auvtrack
