#include "sim/instance_feasibility.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/current_field.h"

namespace auvtrack {

std::string current_infeasibility(const Scenario& s) {
  const CurrentField field(s);
  const double duration = s.decision_dt_s() * s.time.max_decisions;
  const bool straight = s.target.motion == TargetMotion::kStraight;
  const Vec2 heading{std::cos(s.target.heading_rad), std::sin(s.target.heading_rad)};
  double weakest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kCurrentCheckPoints; ++k) {
    const double t = duration * k / (kCurrentCheckPoints - 1);
    const Vec2 p =
        straight ? s.target.start_m + (s.target.speed_mps * t) * heading : s.target.start_m;
    weakest = std::min(weakest, norm(field.drift(field.velocity(p, t))));
    if (weakest < s.auv.speed_mps) return {};
  }
  return fmt::format(
      "random.current_weaker_than_auv: the drift along the target's {} is at least {:.3g} m/s "
      "everywhere, not weaker than the AUVs' speed {} m/s",
      straight ? "path" : "start", weakest, s.auv.speed_mps);
}

}  // namespace auvtrack
