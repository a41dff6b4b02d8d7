// The Lyapunov guidance vector field of standoff tracking (Frew, Lawrence & Morris, JGCD
// 31(2), 2008): pure geometry, shared by the LGVF controller (control/lgvf.h) and the
// optional guidance observation (ObservationConfig::guidance).
#pragma once

#include "core/vec2.h"

namespace auvtrack {

// Unit direction f of the field at the target-relative position `relative_m` (q − p_T) for an
// orbit of radius `radius_m` (> 0) and direction s = ±1 (+1 counter-clockwise):
//   f = −1/(r(r² + r0²))·[x(r² − r0²) + 2 s r r0 y,  y(r² − r0²) − 2 s r r0 x].
// |f| = 1 everywhere; on r = r0 it is the orbit tangent; far away it points at the target.
// At r = 0 it returns (1, 0) (any direction leaves the target).
Vec2 lyapunov_guidance_field(Vec2 relative_m, double radius_m, double direction);

}  // namespace auvtrack
