// Writing a current sampled on a square lattice over time as a CF-1.8 NetCDF file (64-bit offset
// format): the layout `auvtrack field --format netcdf` writes (docs/currents.md#export) and the
// reader (io/netcdf_current_reader.h) reads back. The sampling is the caller's.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace auvtrack {

struct FieldLattice {
  std::vector<double> axis_m;   // x and y of the square lattice, strictly increasing [m]
  std::vector<double> times_s;  // seconds since 1970-01-01 00:00:00, strictly increasing [s]
  std::string title;            // the global attribute `title`
};

// Fills one frame's u, v and vorticity, each axis² values in rows of constant y.
using FieldSampler = std::function<void(std::size_t frame, std::span<double> u, std::span<double> v,
                                        std::span<double> vorticity)>;

// Writes time, y, x and u, v (eastward/northward_sea_water_velocity, m s-1) and the vorticity
// (s-1) on (time, y, x) to `path` atomically: a temporary file beside it, renamed when complete
// (memory for one frame only). Throws std::runtime_error naming `path` when it cannot be written.
void write_field_lattice(const std::filesystem::path& path, const FieldLattice& lattice,
                         const FieldSampler& sample);

}  // namespace auvtrack
