#include "env/guidance_field.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "sim/gridded_current.h"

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

std::array<ArenaEdge, 4> arena_edges(double half_width_m, Vec2 q) {
  return {ArenaEdge{{-1.0, 0.0}, half_width_m - q.x}, ArenaEdge{{1.0, 0.0}, half_width_m + q.x},
          ArenaEdge{{0.0, -1.0}, half_width_m - q.y}, ArenaEdge{{0.0, 1.0}, half_width_m + q.y}};
}

bool orbit_heads_into_edge(std::span<const VehicleState> auvs, Vec2 target_m, double half_width_m,
                           double standoff_m, double reverse_distance_m, double direction) {
  if (reverse_distance_m <= 0.0) return false;
  for (const VehicleState& auv : auvs) {
    const Vec2 rel = auv.position_m - target_m;
    const double r = norm(rel);
    if (r == 0.0 || r > standoff_m + kOrbitNeighbourhoodM) continue;  // not orbiting yet
    const Vec2 tangent = (direction / r) * Vec2{-rel.y, rel.x};
    for (const ArenaEdge& edge : arena_edges(half_width_m, auv.position_m)) {
      if (edge.clearance_m < reverse_distance_m && dot(tangent, edge.inward) < -kTowardEdgeCos) {
        return true;
      }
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

bool bend_around_surface(Vec2 out, double clearance, double influence, double margin, double push,
                         double tie_sign, Vec2& d) {
  if (clearance >= influence) return false;
  bool modified = false;
  if (dot(d, out) < 0.0) {
    const double span = influence - margin;
    const double weight = span > 0.0 ? std::clamp((influence - clearance) / span, 0.0, 1.0) : 1.0;
    Vec2 tangent{-out.y, out.x};
    const double side = dot(tangent, d);
    if (side < 0.0 || (side == 0.0 && tie_sign < 0.0)) tangent = -1.0 * tangent;
    d = normalized_or((1.0 - weight) * d + weight * tangent, tangent);
    modified = true;
  }
  if (clearance < margin && margin > 0.0 && push > 0.0) {
    const double lack = (margin - clearance) / margin;
    d = normalized_or(d + (push * lack) * out, out);
    modified = true;
  }
  return modified;
}

bool repel_from_auvs(std::span<const VehicleState> auvs, int i, double contact_distance_m,
                     double repulsion_distance_m, double gain, Vec2& d) {
  Vec2 push{};
  const double span = repulsion_distance_m - contact_distance_m;
  const Vec2 q = auvs[i].position_m;
  for (int j = 0; j < static_cast<int>(auvs.size()); ++j) {
    if (j == i) continue;
    const Vec2 offset = q - auvs[j].position_m;
    const double dist = norm(offset);
    if (dist >= repulsion_distance_m) continue;
    const double weight =
        span > 0.0 ? std::clamp((repulsion_distance_m - dist) / span, 0.0, 1.0) : 1.0;
    push += weight * normalized_or(offset, Vec2{i < j ? 1.0 : -1.0, 0.0});
  }
  if (norm_squared(push) == 0.0) return false;
  d = normalized_or(d + gain * push, d);
  return true;
}

bool bend_around_obstacles_and_edges(const SurfaceAvoidance& gains,
                                     std::span<const Obstacle> obstacles, double time_s,
                                     const GriddedCurrent* land, double safety_radius_m,
                                     double half_width_m, Vec2 q, double tie_sign, Vec2& d) {
  bool modified = false;
  for (const Obstacle& ob : obstacles) {
    const Vec2 offset = q - ob.centre_at(time_s);
    const double clearance = norm(offset) - ob.radius_m - safety_radius_m;
    modified |= bend_around_surface(normalized_or(offset, Vec2{1.0, 0.0}), clearance,
                                    gains.obstacle_influence_m, gains.obstacle_margin_m, gains.push,
                                    tie_sign, d);
  }
  if (land != nullptr && !land->land_nodes().empty()) {
    const double radius = land->land_radius_m();
    std::array<int, kAvoidedLandDisks> nearest{};
    const int count =
        land->nearest_land_nodes(q, radius + safety_radius_m + gains.obstacle_influence_m, nearest);
    Vec2 normal{};
    Vec2 nearest_normal{1.0, 0.0};
    double clearance = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count; ++k) {
      const Vec2 offset = q - land->land_nodes()[nearest[k]];
      const double c = norm(offset) - radius - safety_radius_m;
      if (!(c < gains.obstacle_influence_m)) continue;
      const Vec2 unit = normalized_or(offset, Vec2{1.0, 0.0});
      if (c < clearance) {
        clearance = c;
        nearest_normal = unit;
      }
      normal += (gains.obstacle_influence_m - c) * unit;
    }
    if (clearance < gains.obstacle_influence_m) {
      modified |= bend_around_surface(normalized_or(normal, nearest_normal), clearance,
                                      gains.obstacle_influence_m, gains.obstacle_margin_m,
                                      gains.push, tie_sign, d);
    }
  }
  for (const ArenaEdge& edge : arena_edges(half_width_m, q)) {
    modified |= bend_around_surface(edge.inward, edge.clearance_m, gains.edge_influence_m,
                                    gains.edge_margin_m, gains.push, tie_sign, d);
  }
  return modified;
}

}  // namespace auvtrack
