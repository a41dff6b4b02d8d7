// The Lyapunov guidance vector field of standoff tracking (Frew, Lawrence & Morris, JGCD
// 31(2), 2008) and the team's orbit reversal at the arena edge: pure geometry, shared by the
// LGVF controller (control/lgvf.h) and the optional guidance observation
// (ObservationConfig::guidance).
#pragma once

#include <array>
#include <span>

#include "config/scenario.h"
#include "core/vec2.h"
#include "sim/world.h"

namespace auvtrack {

// Unit direction f of the field at the target-relative position `relative_m` (q − p_T) for an
// orbit of radius `radius_m` (> 0) and direction s = ±1 (+1 counter-clockwise):
//   f = −1/(r(r² + r0²))·[x(r² − r0²) + 2 s r r0 y,  y(r² − r0²) − 2 s r r0 x].
// |f| = 1 everywhere; on r = r0 it is the orbit tangent; far away it points at the target.
// At r = 0 it returns (1, 0) (any direction leaves the target).
Vec2 lyapunov_guidance_field(Vec2 relative_m, double radius_m, double direction);

// One edge of the arena |x|, |y| ≤ H seen from a point q: the edge's inward (free-side) unit
// normal and q's clearance to it [m] (negative outside).
struct ArenaEdge {
  Vec2 inward;
  double clearance_m;
};
// The four edges, in the order −x facing (east edge), +x facing (west), −y facing (north),
// +y facing (south).
std::array<ArenaEdge, 4> arena_edges(double half_width_m, Vec2 q);

// Only AUVs within this of the standoff circle count for the orbit reversal [m].
inline constexpr double kOrbitNeighbourhoodM = 1.0;
// "Toward the edge": the orbit tangent's component along the edge's outward normal exceeds
// this [-].
inline constexpr double kTowardEdgeCos = 0.25;
// Default edge distance below which an orbit heading into the edge is reversed [m]: 8 turning
// radii of the paper's AUV (v/ω_max = 0.095 m), room for the U-turn of the reversal.
inline constexpr double kDefaultReverseDistanceM = 0.8;

// Whether the orbit of direction s (±1) around `target_m` heads into the arena edge (square
// |x|, |y| ≤ half_width_m): some AUV within r0 + kOrbitNeighbourhoodM of the target and
// closer than reverse_distance_m to an edge has its orbit tangent pointing into that edge.
bool orbit_heads_into_edge(std::span<const VehicleState> auvs, Vec2 target_m, double half_width_m,
                           double standoff_m, double reverse_distance_m, double direction);

// The team's orbit direction after the edge check: −s when the orbit of direction s heads
// into the edge and the reversed one does not (so the AUVs turn back along the inside of the
// edge and keep their order on the circle); s otherwise.
double orbit_direction_at_edge(std::span<const VehicleState> auvs, Vec2 target_m,
                               double half_width_m, double standoff_m, double reverse_distance_m,
                               double direction);

// Bends the unit direction d away from a surface whose free-side unit normal is `out`, at the
// given clearance [m]: below `influence` a d that points into the surface turns toward the
// surface's tangent on d's side (ties: tie_sign's side), fully at `margin`; below `margin` an
// outward push of `push`·(margin − clearance)/margin is added. Returns whether d changed.
bool bend_around_surface(Vec2 out, double clearance, double influence, double margin, double push,
                         double tie_sign, Vec2& d);

// Defaults of that avoidance (the lgvf controller's gains and the avoiding guidance
// observation) [m, m, -]: obstacles (clearance = distance to the surface minus the AUV's
// safety radius) and arena edges (clearance = distance of the AUV's centre to the edge).
inline constexpr double kObstacleInfluenceM = 1.5;
inline constexpr double kObstacleMarginM = 0.4;
inline constexpr double kSurfacePush = 1.0;
inline constexpr double kEdgeInfluenceM = 0.5;
inline constexpr double kEdgeMarginM = 0.15;

// Pushes the unit direction d of AUV i away from the AUVs closer than repulsion_distance_m:
// each adds its unit offset (q_i − q_j)/|q_i − q_j| with weight 1 at contact_distance_m,
// falling linearly to 0 at repulsion_distance_m; d ← normalise(d + gain·Σ). Returns whether
// d changed.
bool repel_from_auvs(std::span<const VehicleState> auvs, int i, double contact_distance_m,
                     double repulsion_distance_m, double gain, Vec2& d);
// Defaults (the lgvf controller's, the avoiding guidance observation's) [m, -]: 4 safety
// radii of the paper's AUV (contact is at 2), and a push twice the unit direction at contact.
inline constexpr double kAuvRepulsionDistanceM = 0.4;
inline constexpr double kAuvRepulsionGain = 2.0;

struct SurfaceAvoidance {
  double obstacle_influence_m = kObstacleInfluenceM;
  double obstacle_margin_m = kObstacleMarginM;
  double edge_influence_m = kEdgeInfluenceM;
  double edge_margin_m = kEdgeMarginM;
  double push = kSurfacePush;
};

// Land of a gridded current counts as one surface around the AUV: the up to this many
// nearest land disks whose clearance is below the obstacle influence, with the outward normal
// their unit offsets weighted by (influence − clearance) and the clearance of the nearest. One
// surface, not a disk each: along a coast or around a patch the blended normal turns with the
// AUV's position the way a round obstacle's does, where the nearest disk's alone would flip
// between neighbouring nodes.
inline constexpr int kAvoidedLandDisks = 8;

// bend_around_surface for every obstacle (at its position at time_s [s]: Obstacle::centre_at),
// then for the land of `land` (null or without land: none; docs/currents.md), then for every
// edge of the arena |x|, |y| ≤ half_width_m, at the AUV position q. Returns whether d changed.
bool bend_around_obstacles_and_edges(const SurfaceAvoidance& gains,
                                     std::span<const Obstacle> obstacles, double time_s,
                                     const GriddedCurrent* land, double safety_radius_m,
                                     double half_width_m, Vec2 q, double tie_sign, Vec2& d);

}  // namespace auvtrack
