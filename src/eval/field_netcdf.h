// The ocean current of a scenario sampled on a square lattice over time, written as a CF-1.8
// NetCDF file (`auvtrack field --format netcdf`) that `current.source = "netcdf"` reads back
// (docs/currents.md#export).
#pragma once

#include <filesystem>

#include "config/scenario.h"

namespace auvtrack {

// Time steps of one export, and the most nodes (grid² × time steps) one file may hold
// (2e8 nodes: 4.8 GB of u, v and vorticity as doubles).
inline constexpr int kMaxFieldTimeSteps = 100000;
inline constexpr double kMaxFieldNodes = 2e8;

struct FieldExport {
  int grid = 2;              // points per side, arena edges included
  double start_time_s = 0;   // time of the first step [s]
  int time_steps = 1;        // samples in time
  double time_step_s = 1.0;  // between them [s] (used when time_steps > 1)
};

// Writes u, v (eastward/northward_sea_water_velocity, m s-1) and the vorticity on x, y in
// metres (grid × grid points from −h to h) at time_steps times start + k·step, with
// `time` in seconds since 1970-01-01 00:00:00 (the episode's t, so that the file's first time
// is its t = 0 when read back), to `path` atomically: a temporary file beside it, renamed
// when complete. Throws std::invalid_argument naming the value for a grid outside
// [kMinFieldGrid, kMaxFieldGrid], times that are not finite and >= 0, time_steps outside
// [1, kMaxFieldTimeSteps] or more than kMaxFieldNodes nodes; std::runtime_error naming the
// path when the file cannot be written.
void write_field_netcdf(const std::filesystem::path& path, const Scenario& scenario,
                        const FieldExport& request);

}  // namespace auvtrack
