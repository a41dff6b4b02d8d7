#include "eval/field_netcdf.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "eval/field_table.h"
#include "io/cf_time.h"
#include "io/field_netcdf_writer.h"
#include "sim/current_field.h"

namespace auvtrack {

void write_field_netcdf(const std::filesystem::path& path, const Scenario& scenario,
                        const FieldExport& request) {
  const int grid = request.grid;
  if (grid < kMinFieldGrid || grid > kMaxFieldGrid) {
    throw std::invalid_argument(
        fmt::format("field grid: must be in [{}, {}] points per side (got {})", kMinFieldGrid,
                    kMaxFieldGrid, grid));
  }
  if (!std::isfinite(request.start_time_s) || request.start_time_s < 0.0) {
    throw std::invalid_argument(
        fmt::format("field time: must be finite and >= 0 s (got {})", request.start_time_s));
  }
  if (request.time_steps < 1 || request.time_steps > kMaxFieldTimeSteps) {
    throw std::invalid_argument(fmt::format("field time steps: must be in [1, {}] (got {})",
                                            kMaxFieldTimeSteps, request.time_steps));
  }
  if (request.time_steps > 1 &&
      (!std::isfinite(request.time_step_s) || !(request.time_step_s > 0.0))) {
    throw std::invalid_argument(
        fmt::format("field time step: must be finite and > 0 s (got {})", request.time_step_s));
  }
  const double last_time_s = request.start_time_s + request.time_step_s * (request.time_steps - 1);
  if (!std::isfinite(last_time_s)) {
    throw std::invalid_argument(
        fmt::format("field times: the last, {} s, is not finite", last_time_s));
  }
  const double nodes = static_cast<double>(grid) * grid * request.time_steps;
  if (nodes > kMaxFieldNodes) {
    throw std::invalid_argument(
        fmt::format("field: {} × {} points × {} time steps is more than {:g} nodes", grid, grid,
                    request.time_steps, kMaxFieldNodes));
  }

  const CurrentField field(scenario);
  const double h = scenario.arena_half_width_m;
  std::vector<double> axis(grid);
  for (int k = 0; k < grid; ++k) axis[k] = -h + 2.0 * h * k / (grid - 1);
  std::vector<double> times(request.time_steps);
  for (int k = 0; k < request.time_steps; ++k) {
    times[k] = request.start_time_s + request.time_step_s * k;
  }

  // What the reader would make of these times (seconds since 1970, the first as t = 0): two
  // times that round to one double, or a last time beyond the range of doubles, are refused
  // here rather than written into a file that cannot be read back.
  try {
    episode_times(times, CfTimeUnits{}, std::numeric_limits<double>::quiet_NaN(), "field times");
  } catch (const NetcdfError& e) {
    throw std::invalid_argument(fmt::format(
        "{} (--time {} s, --time-step-s {} s: the time steps are lost in the rounding of times "
        "this large)",
        e.what(), request.start_time_s, request.time_step_s));
  }

  CurrentField::Snapshot snapshot = field.at(times[0]);
  write_field_lattice(
      path,
      {.axis_m = axis,
       .times_s = times,
       .title = fmt::format("Ocean current of scenario '{}'", scenario.name)},
      [&](std::size_t f, std::span<double> u, std::span<double> v, std::span<double> w) {
        field.update(snapshot, times[f]);
        for (int row = 0; row < grid; ++row) {
          for (int col = 0; col < grid; ++col) {
            const Vec2 p{axis[col], axis[row]};
            const std::size_t k = static_cast<std::size_t>(row) * grid + col;
            const Vec2 velocity = snapshot.velocity(p);
            u[k] = velocity.x;
            v[k] = velocity.y;
            w[k] = snapshot.vorticity(p);
          }
        }
      });
}

}  // namespace auvtrack
