// The error of the data-I/O layer (src/io/): a NetCDF file that cannot be read as asked, or a
// CF time text that is not one; what() names the file, the variable and what is wrong.
#pragma once

#include <stdexcept>

namespace auvtrack {

class NetcdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The name under which the gridded current's readers and tests know it.
using GriddedCurrentError = NetcdfError;

}  // namespace auvtrack
