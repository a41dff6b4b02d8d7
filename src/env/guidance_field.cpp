#include "env/guidance_field.h"

#include <cmath>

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

}  // namespace auvtrack
