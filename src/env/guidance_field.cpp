#include "env/guidance_field.h"

#include <array>
#include <cmath>
#include <utility>

namespace auvtrack {

Vec2 lyapunov_guidance_field(Vec2 relative_m, double radius_m, double direction) {
  const double x = relative_m.x, y = relative_m.y;
  const double r2 = x * x + y * y;
  const double r = std::sqrt(r2);
  if (r == 0.0) return {1.0, 0.0};
  const double rd2 = radius_m * radius_m;
  const double k = -1.0 / (r * (r2 + rd2));
  const double cross = 2.0 * direction * r * radius_m;
  return {k * (x * (r2 - rd2) + cross * y), k * (y * (r2 - rd2) - cross * x)};
}

bool orbit_heads_into_edge(std::span<const VehicleState> auvs, Vec2 target_m, double half_width_m,
                           double standoff_m, double reverse_distance_m, double direction) {
  if (reverse_distance_m <= 0.0) return false;
  for (const VehicleState& auv : auvs) {
    const Vec2 rel = auv.position_m - target_m;
    const double r = norm(rel);
    if (r == 0.0 || r > standoff_m + kOrbitNeighbourhoodM) continue;  // not orbiting yet
    const Vec2 tangent = (direction / r) * Vec2{-rel.y, rel.x};
    const Vec2 q = auv.position_m;
    // The four edges: outward normal and the AUV's clearance to the edge.
    const std::array<std::pair<Vec2, double>, 4> edges{{{{1.0, 0.0}, half_width_m - q.x},
                                                        {{-1.0, 0.0}, half_width_m + q.x},
                                                        {{0.0, 1.0}, half_width_m - q.y},
                                                        {{0.0, -1.0}, half_width_m + q.y}}};
    for (const auto& [outward, clearance] : edges) {
      if (clearance < reverse_distance_m && dot(tangent, outward) > kTowardEdgeCos) return true;
    }
  }
  return false;
}

double orbit_direction_at_edge(std::span<const VehicleState> auvs, Vec2 target_m,
                               double half_width_m, double standoff_m, double reverse_distance_m,
                               double direction) {
  const auto blocked = [&](double s) {
    return orbit_heads_into_edge(auvs, target_m, half_width_m, standoff_m, reverse_distance_m, s);
  };
  return blocked(direction) && !blocked(-direction) ? -direction : direction;
}

}  // namespace auvtrack
