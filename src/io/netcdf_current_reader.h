// Reading a gridded current from a NetCDF file (classic, 64-bit offset, CDF5 or netCDF-4;
// docs/currents.md): the velocity variables found by name or CF standard name, CF axes,
// units, packing, fill and missing values as land, a depth level and the episode's times.
//
// Untrusted input: the memory a read may take is bounded by the request (refused before
// allocating, with sizes computed without overflow), a classic file's header is checked
// against the file's size before the library opens it (a declared attribute of 2^31 values in
// a 2 KB file, data cut off by truncation), every library call's status is checked, and every
// node velocity is bounded by kMaxSpeedMps (core/limits.h). Each error is a NetcdfError naming
// the file, the variable and what is wrong.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "core/vec2.h"
#include "io/current_grid.h"
#include "io/netcdf_error.h"

namespace auvtrack {

// The default of current.max_memory_mib: the most memory one grid load may take.
inline constexpr int kDefaultGridMemoryMib = 1024;

// What to read from a NetCDF file and how to place it (the [current] keys, docs/currents.md).
struct GriddedCurrentRequest {
  std::string path;
  std::string u_variable;           // "" = by standard_name, then the common names u, uo, water_u
  std::string v_variable;           // "" = by standard_name, then v, vo, water_v
  Vec2 origin_lon_lat_deg{};        // tangent-plane origin for lon/lat axes [deg]
  int depth_index = 0;              // level of a depth axis
  std::string start_time;           // the file time of t = 0 ("" = the first time of the file)
  double duration_s = 0.0;          // the file must hold the current over [t = 0, duration] [s]
  double arena_half_width_m = 0.0;  // the grid must cover |x|, |y| <= this [m]
  // The most bytes the values read may take (axes, the raw values of one component and both
  // components' node values): a file needing more is refused before anything is allocated.
  std::size_t max_bytes = static_cast<std::size_t>(kDefaultGridMemoryMib) << 20;
  // A netCDF-4 (HDF5) file is read in a child process stopped after this long [s]: HDF5 can
  // loop forever on a malformed file.
  double max_read_s = 300.0;
};
bool operator==(const GriddedCurrentRequest& a, const GriddedCurrentRequest& b);

// Reads request.path (a netCDF-4 file in a child process, see max_read_s). Throws NetcdfError
// for every malformed case.
CurrentGrid read_current_grid(const GriddedCurrentRequest& request);
// The same from a file's bytes (request.path names it in messages); the fuzz target's entry.
CurrentGrid read_current_grid(std::span<const unsigned char> bytes,
                              const GriddedCurrentRequest& request);

// read_current_grid through a small process-wide cache: the scenario loader validates a
// scenario by reading its file, and every world model built from that scenario later asks for
// the same grid; the cache answers them without reading the file again. An entry is reused
// only for an equal request and a file of the same size and modification time (a file
// replaced in between is read again); the last few entries are kept. Thread-safe.
std::shared_ptr<const CurrentGrid> load_current_grid(const GriddedCurrentRequest& request);

}  // namespace auvtrack
