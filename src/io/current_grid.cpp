#include "io/current_grid.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/limits.h"

namespace auvtrack {

CurrentGrid make_current_grid(std::vector<double> x_m, std::vector<double> y_m,
                              std::vector<double> times_s, std::vector<double> u_mps,
                              std::vector<double> v_mps, std::string description) {
  auto increasing = [](const std::vector<double>& axis) {
    for (std::size_t k = 0; k < axis.size(); ++k) {
      if (!std::isfinite(axis[k]) || (k > 0 && !(axis[k] > axis[k - 1]))) return false;
    }
    return true;
  };
  if (x_m.size() < 2 || y_m.size() < 2 || !increasing(x_m) || !increasing(y_m) ||
      !increasing(times_s)) {
    throw std::invalid_argument(
        "GriddedCurrent: axes must be finite and strictly increasing, x and y with >= 2 points");
  }
  CurrentGrid g;
  g.x_m = std::move(x_m);
  g.y_m = std::move(y_m);
  g.times_s = std::move(times_s);
  g.u_mps = std::move(u_mps);
  g.v_mps = std::move(v_mps);
  g.description = std::move(description);
  const std::size_t frames = static_cast<std::size_t>(g.frames());
  const std::size_t nodes = g.x_m.size() * g.y_m.size();
  if (g.u_mps.size() / frames != nodes || g.u_mps.size() % frames != 0 ||
      g.v_mps.size() != g.u_mps.size()) {
    throw std::invalid_argument("GriddedCurrent: u and v must hold nx·ny·frames values");
  }
  double max_dx = 0.0, max_dy = 0.0;
  for (std::size_t i = 1; i < g.x_m.size(); ++i) max_dx = std::max(max_dx, g.x_m[i] - g.x_m[i - 1]);
  for (std::size_t j = 1; j < g.y_m.size(); ++j) max_dy = std::max(max_dy, g.y_m[j] - g.y_m[j - 1]);
  g.land_radius_m = 0.5 * std::max(max_dx, max_dy);
  // A node without water in any frame is land in all of them, with zero velocity.
  for (std::size_t n = 0; n < nodes; ++n) {
    bool land = false;
    for (std::size_t f = 0; f < frames; ++f) {
      const std::size_t k = f * nodes + n;
      if (!std::isfinite(g.u_mps[k]) || !std::isfinite(g.v_mps[k])) land = true;
    }
    if (land) {
      for (std::size_t f = 0; f < frames; ++f)
        g.u_mps[f * nodes + n] = g.v_mps[f * nodes + n] = 0.0;
      g.land_nodes.push_back({g.x_m[n % g.x_m.size()], g.y_m[n / g.x_m.size()]});
    }
  }
  for (std::size_t k = 0; k < g.u_mps.size(); ++k) {
    if (std::abs(g.u_mps[k]) > kMaxSpeedMps || std::abs(g.v_mps[k]) > kMaxSpeedMps) {
      throw std::invalid_argument(fmt::format(
          "GriddedCurrent: the velocity ({}, {}) m/s at value {} exceeds {} m/s in a component",
          g.u_mps[k], g.v_mps[k], k, kMaxSpeedMps));
    }
    g.max_speed_mps = std::max(g.max_speed_mps, std::hypot(g.u_mps[k], g.v_mps[k]));
  }
  return g;
}

}  // namespace auvtrack
