// The layout of a classic NetCDF file (CDF-1 classic, CDF-2 64-bit offset, CDF-5) checked
// against its size before the NetCDF library opens it: the library trusts the header's counts
// (an attribute declaring 2^31 values in a 2 KB file makes it allocate them) and reads the data
// of a truncated file as zeros. The format: https://docs.unidata.ucar.edu/netcdf-c/current/
// file_format_specifications.html
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>

namespace auvtrack {

// Reads `size` bytes at `offset` into `out`; false when they cannot be read.
using ByteReader = std::function<bool(std::uint64_t offset, std::size_t size, unsigned char* out)>;

// True when the first bytes are a classic NetCDF magic ("CDF" and version 1, 2 or 5).
bool is_classic_netcdf(std::string_view first_bytes);

// Walks the header of a classic file of `file_size` bytes: every count must fit in what is
// left of the file, every name and attribute value must lie inside it, and every variable's
// data (the fixed-size ones, and the records the header declares) must end within the file.
// Throws NetcdfError("<what>: ...") saying what does not fit (a truncated file names the
// variable whose data it cuts off).
void check_classic_layout(const ByteReader& read, std::uint64_t file_size, std::string_view what);

}  // namespace auvtrack
