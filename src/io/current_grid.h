// A gridded current as plain data: axes, node velocities and the land mask, as the NetCDF
// reader (io/netcdf_current_reader.h) delivers it and sim/gridded_current.h interpolates it.
#pragma once

#include <string>
#include <vector>

#include "core/vec2.h"

namespace auvtrack {

struct CurrentGrid {
  std::vector<double> x_m, y_m;  // strictly increasing, >= 2 points each [m]
  std::vector<double> times_s;   // strictly increasing; empty = steady [s]
  // Node velocities indexed [(frame·ny + j)·nx + i]; zero at land nodes [m/s].
  std::vector<double> u_mps, v_mps;
  // The land mask: the nodes without water in some frame (fill or missing values), in index
  // order, and the radius of the obstacle disk each one is (half the largest spacing).
  std::vector<Vec2> land_nodes;
  double land_radius_m = 0.0;
  // max over nodes and frames of ‖(u, v)‖, a bound on every interpolated speed [m/s].
  double max_speed_mps = 0.0;
  std::string description;  // "file (u, v)" or what the values came from
  std::string checksum;     // "crc32:<8 hex digits>" of the file read ("" for grids made in code)
  int frames() const { return times_s.empty() ? 1 : static_cast<int>(times_s.size()); }
};

// A grid from node values, NaN (or inf) marking land: the axes must be finite and strictly
// increasing (x, y with >= 2 points), u and v hold nx·ny·frames values each, and every water
// value has |u|, |v| <= kMaxSpeedMps (core/limits.h). Land nodes get zero velocity in every
// frame. Throws std::invalid_argument saying which rule is broken.
CurrentGrid make_current_grid(std::vector<double> x_m, std::vector<double> y_m,
                              std::vector<double> times_s, std::vector<double> u_mps,
                              std::vector<double> v_mps, std::string description);

}  // namespace auvtrack
