// libFuzzer target of the NetCDF reader (io/netcdf_current_reader.h, docs/reliability.md): each
// input is a file's bytes, read in memory (nc_open_mem) as a gridded current, with a memory
// budget of 64 MiB. The seeds are valid classic, 64-bit offset, CDF5 and netCDF-4 files made by
// the build (fuzz/netcdf_seeds/*.cdl through ncgen), so that mutations reach the header walk,
// the library's parsers and every check of the reader. Only NetcdfError is documented.
#include <netcdf.h>
#include <netcdf_mem.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "io/netcdf_current_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // One in-memory file kept open for the whole run: the library allocates its table of open
  // files (512 KiB, zeroed) when the first file opens and frees it when the last one closes,
  // which under ASan cost most of each execution.
  static const int kept_open = [] {
    int id = -1;
    if (nc_create_mem("kept-open.nc", NC_CLOBBER, 1024, &id) != NC_NOERR) std::abort();
    return id;
  }();
  (void)kept_open;
  auvtrack::GriddedCurrentRequest request;
  request.path = "input.nc";
  request.arena_half_width_m = 10.0;
  request.duration_s = 50.0;
  request.max_bytes = std::size_t{64} << 20;
  try {
    const auvtrack::CurrentGrid grid =
        auvtrack::read_current_grid(std::span<const unsigned char>(data, size), request);
    // A grid that was accepted keeps the reader's promises.
    if (grid.x_m.size() < 2 || grid.y_m.size() < 2 ||
        grid.u_mps.size() != grid.x_m.size() * grid.y_m.size() * grid.frames() ||
        !(grid.max_speed_mps <= 200.0)) {
      __builtin_trap();
    }
  } catch (const auvtrack::NetcdfError&) {
  }
  return 0;
}
