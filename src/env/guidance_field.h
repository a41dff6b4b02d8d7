// The Lyapunov guidance vector field of standoff tracking (Frew, Lawrence & Morris, JGCD
// 31(2), 2008) and the team's orbit reversal at the arena edge: pure geometry, shared by the
// LGVF controller (control/lgvf.h) and the optional guidance observation
// (ObservationConfig::guidance).
#pragma once

#include <span>

#include "core/vec2.h"
#include "sim/world.h"

namespace auvtrack {

// Unit direction f of the field at the target-relative position `relative_m` (q − p_T) for an
// orbit of radius `radius_m` (> 0) and direction s = ±1 (+1 counter-clockwise):
//   f = −1/(r(r² + r0²))·[x(r² − r0²) + 2 s r r0 y,  y(r² − r0²) − 2 s r r0 x].
// |f| = 1 everywhere; on r = r0 it is the orbit tangent; far away it points at the target.
// At r = 0 it returns (1, 0) (any direction leaves the target).
Vec2 lyapunov_guidance_field(Vec2 relative_m, double radius_m, double direction);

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

}  // namespace auvtrack
