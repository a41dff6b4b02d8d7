#include "eval/field_table.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <stdexcept>

#include "sim/current_field.h"

namespace auvtrack {

void write_field_csv(std::ostream& out, const Scenario& scenario, double time_s, int grid) {
  if (grid < kMinFieldGrid || grid > kMaxFieldGrid) {
    throw std::invalid_argument(
        fmt::format("field grid: must be in [{}, {}] points per side (got {})", kMinFieldGrid,
                    kMaxFieldGrid, grid));
  }
  if (!std::isfinite(time_s) || time_s < 0.0) {
    throw std::invalid_argument(
        fmt::format("field time: must be finite and >= 0 s (got {})", time_s));
  }
  const CurrentField field(scenario);
  const CurrentField::Snapshot snapshot = field.at(time_s);
  const double h = scenario.arena_half_width_m;
  out << "x,y,u,v,speed,vorticity\n";
  for (int row = 0; row < grid; ++row) {
    const double y = -h + 2.0 * h * row / (grid - 1);
    for (int col = 0; col < grid; ++col) {
      const double x = -h + 2.0 * h * col / (grid - 1);
      const Vec2 u = snapshot.velocity({x, y});
      fmt::print(out, "{},{},{},{},{},{}\n", x, y, u.x, u.y, norm(u), snapshot.vorticity({x, y}));
    }
  }
}

}  // namespace auvtrack
