// Regression tests of the NetCDF reader against malformed files (issue 27's reproductions): every
// file is made by the test, from CDL text through ncgen, byte edits or the NetCDF C API.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "../sim/netcdf_fixtures.h"
#include "config/scenario_loader.h"
#include "core/subprocess.h"
#include "io/cf_time.h"
#include "io/netcdf_current_reader.h"
#include "sim/current_field.h"
#include "sim/gridded_current.h"

namespace auvtrack {
namespace {

// base.nc of the issue: time = 2 (0 and 100000 s since 2024-01-01), x = y = 6 (−25 … 25 m),
// u = 0.01 m/s, v = 0; TYPE, FILL and the u values replaceable.
std::string repeated(std::string_view value) {
  std::string out(value);
  for (int k = 1; k < 72; ++k) out += ", " + std::string(value);
  return out;
}

std::string base_cdl(std::string_view type = "double", std::string_view u_values = "0.01",
                     std::string_view u_attributes = "",
                     std::string_view time_units = "seconds since 2024-01-01",
                     std::string_view times = "0, 100000") {
  return fmt::format(
      R"(netcdf base {{
dimensions:
  time = 2 ;
  y = 6 ;
  x = 6 ;
variables:
  double time(time) ;
    time:units = "{}" ;
  double y(y) ;
    y:units = "m" ;
  double x(x) ;
    x:units = "m" ;
  {} u(time, y, x) ;
    u:units = "m/s" ;{}
  double v(time, y, x) ;
    v:units = "m/s" ;
data:
  time = {} ;
  y = -25, -15, -5, 5, 15, 25 ;
  x = -25, -15, -5, 5, 15, 25 ;
  u = {} ;
  v = {} ;
}}
)",
      time_units, type, u_attributes, times,
      u_values.find(',') == std::string_view::npos ? repeated(u_values) : std::string(u_values),
      repeated("0"));
}

constexpr std::string_view kScenario = R"([time]
max_decisions = 50
[auv]
starts_m = [[0.0, 5.0], [-5.0, 0.0]]
[current]
source = "netcdf"
file = "base.nc"
)";

class NetcdfReaderTest : public test::NetcdfFiles {
 protected:
  // ncgen -k KIND.
  std::filesystem::path ncgen_kind(std::string_view name, std::string_view cdl,
                                   std::string_view kind) {
    const std::filesystem::path source = dir_ / (std::string(name) + ".cdl");
    const std::filesystem::path out = dir_ / (std::string(name) + ".nc");
    std::ofstream(source) << cdl;
    const int status =
        ChildProcess::start({"ncgen", "-k", std::string(kind), "-o", out.string(), source.string()},
                            dir_ / "ncgen.log")
            .wait();
    EXPECT_EQ(status, 0) << test::read_text(dir_ / "ncgen.log");
    return out;
  }
  std::string bytes_of(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  void write_bytes(const std::filesystem::path& path, std::string_view bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  }
  std::string scenario_error(std::string_view extra = "") {
    return load_error(std::string(kScenario) + std::string(extra));
  }
};

// Defect 1: dimensions whose product overflows size_t (2^22 · 2^21 · 2^21 = 2^64 wraps to 0)
// are refused by the memory bound, computed without overflow, before anything is read.
TEST_F(NetcdfReaderTest, Defect1_DimensionProductThatOverflowsIsRefused) {
  const std::string path = (dir_ / "base.nc").string();
  int id = -1;
  ASSERT_EQ(nc_create(path.c_str(), NC_NETCDF4 | NC_CLOBBER, &id), NC_NOERR);
  int dims[3];
  ASSERT_EQ(nc_def_dim(id, "time", std::size_t{1} << 22, &dims[0]), NC_NOERR);
  ASSERT_EQ(nc_def_dim(id, "y", std::size_t{1} << 21, &dims[1]), NC_NOERR);
  ASSERT_EQ(nc_def_dim(id, "x", std::size_t{1} << 21, &dims[2]), NC_NOERR);
  const char* names[3] = {"time", "y", "x"};
  const char* units[3] = {"seconds since 2024-01-01", "m", "m"};
  int coords[3];
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(nc_def_var(id, names[k], NC_DOUBLE, 1, &dims[k], &coords[k]), NC_NOERR);
    ASSERT_EQ(nc_put_att_text(id, coords[k], "units", std::strlen(units[k]), units[k]), NC_NOERR);
  }
  for (const char* name : {"u", "v"}) {
    int var = -1;
    ASSERT_EQ(nc_def_var(id, name, NC_BYTE, 3, dims, &var), NC_NOERR);
    ASSERT_EQ(nc_put_att_text(id, var, "units", 3, "m/s"), NC_NOERR);
  }
  ASSERT_EQ(nc_enddef(id), NC_NOERR);
  for (int k = 0; k < 3; ++k) {  // the coordinates written: strictly increasing, covering all
    std::size_t n = 0;
    ASSERT_EQ(nc_inq_dimlen(id, dims[k], &n), NC_NOERR);
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = k == 0 ? 1.0 * i : -1e6 + 1.0 * i;
    ASSERT_EQ(nc_put_var_double(id, coords[k], values.data()), NC_NOERR);
  }
  ASSERT_EQ(nc_close(id), NC_NOERR);
  const std::string error = scenario_error();
  EXPECT_NE(error.find("current.file"), std::string::npos) << error;
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("more than 2^64 bytes"), std::string::npos) << error;
  EXPECT_NE(error.find("current.max_memory_mib"), std::string::npos) << error;
}

// Defect 2: a truncated classic file is refused (never read with zeros for the missing data),
// naming the variable it cuts off.
TEST_F(NetcdfReaderTest, Defect2_TruncatedClassicFileIsRefused) {
  const std::filesystem::path file = ncgen_kind("base", base_cdl(), "classic");
  const std::string whole = bytes_of(file);
  ASSERT_GT(whole.size(), 874u);
  EXPECT_EQ(scenario_error(), "");
  for (const std::size_t size : {whole.size() - 1, std::size_t{874}, std::size_t{600},
                                 std::size_t{500}, std::size_t{100}, std::size_t{10}}) {
    write_bytes(file, std::string_view(whole).substr(0, size));
    const std::string error = scenario_error();
    EXPECT_NE(error.find(file.string()), std::string::npos) << size << ": " << error;
    EXPECT_EQ(error.find("monotonic"), std::string::npos) << size << ": " << error;
    EXPECT_TRUE(error.find("truncated") != std::string::npos ||
                error.find("the header ends") != std::string::npos ||
                error.find("left in the file") != std::string::npos)
        << size << ": " << error;
  }
  write_bytes(file, std::string_view(whole).substr(0, 874));
  EXPECT_NE(scenario_error().find("variable 'u'"), std::string::npos) << scenario_error();
}

// Defect 3: the library's default fill of every integer type marks land, not a velocity.
TEST_F(NetcdfReaderTest, Defect3_DefaultFillOfEveryTypeIsLand) {
  // 28 of 36 values per frame written; the other 8 (the top row and two more) unwritten.
  std::string values;
  for (int frame = 0; frame < 2; ++frame) {
    for (int k = 0; k < 36; ++k) {
      values += (values.empty() ? "" : ", ") + std::string(k < 28 ? "100" : "_");
    }
  }
  for (const char* type :
       {"byte", "short", "int", "ubyte", "ushort", "uint", "int64", "uint64", "float", "double"}) {
    ncgen_kind("base", base_cdl(type, values, "\n    u:scale_factor = 1e-4 ;"), "netCDF-4");
    const Scenario s = load(kScenario);
    const CurrentField field(s);
    EXPECT_EQ(field.grid()->land_nodes().size(), 8u) << type;
    EXPECT_NEAR(field.grid()->max_speed_mps(), 0.01, 1e-12) << type;
  }
}

// Defect 4: gridded velocities are bounded like background_mps (|u|, |v| <= 100 m/s).
TEST_F(NetcdfReaderTest, Defect4_VelocitiesBeyondTheBoundAreRefused) {
  for (const char* u : {"1e300", "1e10", "100.5"}) {
    ncgen_kind("base", base_cdl("double", u), "classic");
    const std::string error = scenario_error();
    EXPECT_NE(error.find("variable 'u'"), std::string::npos) << u << ": " << error;
    EXPECT_NE(error.find("100 m/s"), std::string::npos) << u << ": " << error;
  }
  // One node alone.
  std::string values = "1e300";
  for (int k = 1; k < 72; ++k) values += ", 0.01";
  ncgen_kind("base", base_cdl("double", values), "classic");
  EXPECT_NE(scenario_error().find("x index 0, y index 0, time index 0"), std::string::npos)
      << scenario_error();
  ncgen_kind("base", base_cdl("double", "100"), "classic");
  EXPECT_EQ(scenario_error(), "");  // the bound itself is allowed
}

// Defect 6: header counts larger than the file, and grids beyond current.max_memory_mib, are
// refused before anything is allocated.
TEST_F(NetcdfReaderTest, Defect6_HugeDeclaredSizesAreRefusedBeforeAllocating) {
  const std::filesystem::path file =
      ncgen_kind("base", base_cdl("double", "0.01", "\n    u:_FillValue = -999. ;"), "classic");
  std::string bytes = bytes_of(file);
  // "_FillValue" padded to 12 bytes, then its type (4 bytes) and its count (4 bytes).
  const std::size_t at = bytes.find("_FillValue");
  ASSERT_NE(at, std::string::npos);
  const std::size_t count = at + 12 + 4;
  ASSERT_EQ(bytes.substr(count, 4), std::string("\0\0\0\1", 4));
  bytes.replace(count, 4, "\x7f\xff\xff\xff");
  write_bytes(file, bytes);
  std::string error = scenario_error();
  EXPECT_NE(error.find("attribute '_FillValue' of variable 'u' declares 2147483647 values"),
            std::string::npos)
      << error;
  // A 137 KB netCDF-4 file with an unwritten 8192² grid (and 16384², the old cap): refused at
  // once by the default bound of 1024 MiB, accepted under a larger one only if it fits.
  for (const int n : {8192, 16384}) {
    const std::string cdl = fmt::format(R"(netcdf big {{
dimensions:
  y = {0} ;
  x = {0} ;
variables:
  double y(y) ;
    y:units = "m" ;
  double x(x) ;
    x:units = "m" ;
  float u(y, x) ;
    u:units = "m/s" ;
  float v(y, x) ;
    v:units = "m/s" ;
}}
)",
                                        n);
    ncgen_kind("base", cdl, "netCDF-4");
    error = scenario_error();
    EXPECT_NE(error.find(fmt::format("y = {0}, x = {0}", n)), std::string::npos) << error;
    EXPECT_NE(error.find("more than current.max_memory_mib = 1024"), std::string::npos) << error;
  }
  error = scenario_error("max_memory_mib = 1\n");
  EXPECT_NE(error.find("current.max_memory_mib = 1 "), std::string::npos) << error;
}

// Defect 8: a time axis that overflows when converted names the file, the variable and the
// index.
TEST_F(NetcdfReaderTest, Defect8_TimeOverflowIsNamed) {
  ncgen_kind("base", base_cdl("double", "0.01", "", "days since 2024-01-01", "0, 1e305"),
             "classic");
  const std::string error = scenario_error();
  EXPECT_NE(error.find("time axis 'time'"), std::string::npos) << error;
  EXPECT_NE(error.find("index 1"), std::string::npos) << error;
  EXPECT_NE(error.find("base.nc"), std::string::npos) << error;
  EXPECT_EQ(error.find("GriddedCurrent:"), std::string::npos) << error;
}

// Defect 9: UTC offsets beyond ±23:59 are refused, in start_time and in time units.
TEST_F(NetcdfReaderTest, Defect9_OutOfRangeUtcOffsetsAreRefused) {
  for (const char* bad : {"2024-01-01T00:00:00+25:00", "2024-01-01T00:00:00+99:99",
                          "2024-01-01T00:00:00-00:61", "2024-01-01 00:00 +24:00"}) {
    EXPECT_THROW(parse_cf_datetime(bad), NetcdfError) << bad;
  }
  EXPECT_DOUBLE_EQ(parse_cf_datetime("1970-01-01T00:00:00+23:59"), -(23 * 3600.0 + 59 * 60.0));
  EXPECT_DOUBLE_EQ(parse_cf_datetime("1970-01-01T00:00:00-00:30"), 1800.0);
  EXPECT_THROW(parse_cf_time_units("hours since 2024-01-01 00:00 +99:99"), NetcdfError);
  ncgen_kind("base", base_cdl(), "classic");
  const std::string error = scenario_error("start_time = \"2024-01-01T00:00:00+25:00\"\n");
  EXPECT_NE(error.find("current.start_time"), std::string::npos) << error;
  EXPECT_NE(error.find("time zone offset out of range"), std::string::npos) << error;
}

// Defect 5 (the reference a run keeps): the checksum of the file is recorded and checked, so
// that a scenario (a run's config.toml) never meets another file under the same path.
TEST_F(NetcdfReaderTest, Defect5_TheFileChecksumIsRecordedAndChecked) {
  ncgen_kind("base", base_cdl(), "classic");
  const Scenario s = load(kScenario);
  EXPECT_EQ(s.current.file_checksum.rfind("crc32:", 0), 0u) << s.current.file_checksum;
  // Written and read back (a run's config.toml): the same scenario, the grid found again.
  const Scenario again = parse_scenario(scenario_to_toml(s), "config.toml");
  EXPECT_EQ(again.current.file_checksum, s.current.file_checksum);
  EXPECT_TRUE(CurrentField(again).grid());
  // The file replaced: refused, naming the key.
  ncgen_kind("base", base_cdl("double", "0.02"), "classic");
  const std::string error =
      test::config_error_message([&] { parse_scenario(scenario_to_toml(s), "config.toml"); });
  EXPECT_NE(error.find("current.file_checksum"), std::string::npos) << error;
  EXPECT_NE(error.find("the file changed"), std::string::npos) << error;
  EXPECT_THROW(CurrentField{again}, ConfigError);
}

// The fuzz target's finding: Debian's HDF5 1.10.8 loops forever on this 8 KB netCDF-4 file
// (ncdump -h hangs on it too). netCDF-4 files are read in a child process that is stopped after
// max_read_s: an error naming the file, not a hang.
TEST_F(NetcdfReaderTest, FuzzFinding_AnHdf5FileThatHangsTheLibraryIsStopped) {
  GriddedCurrentRequest request;
  request.path = (test::repository_root() / "tests/data/hdf5-global-heap-loop.nc").string();
  request.arena_half_width_m = 10.0;
  request.duration_s = 50.0;
  request.max_read_s = 2.0;
  try {
    read_current_grid(request);
    ADD_FAILURE() << "read";
  } catch (const NetcdfError& e) {
    EXPECT_NE(std::string(e.what()).find(request.path + ": the NetCDF/HDF5 library did not "
                                                        "finish reading it within 2 s"),
              std::string::npos)
        << e.what();
  }
  // The same library reads far out of bounds on this one (ASan: memcpy of 0x9e00... bytes in
  // H5HG_read): in the child that is a crash, here an error naming the file.
  request.path = (test::repository_root() / "tests/data/hdf5-global-heap-overflow.nc").string();
  try {
    read_current_grid(request);
    ADD_FAILURE() << "read";
  } catch (const NetcdfError& e) {
    EXPECT_NE(std::string(e.what()).find(request.path + ": the NetCDF/HDF5 library failed"),
              std::string::npos)
        << e.what();
  }
}

// The in-memory entry (the fuzz target's) reads what the file entry reads, in every format.
TEST_F(NetcdfReaderTest, EveryFormatReadsTheSameFromMemory) {
  GriddedCurrentRequest request;
  request.arena_half_width_m = 20.0;
  request.duration_s = 100.0;
  for (const char* kind : {"classic", "64-bit offset", "cdf5", "netCDF-4"}) {
    const std::filesystem::path file = ncgen_kind("base", base_cdl(), kind);
    request.path = file.string();
    const CurrentGrid from_file = read_current_grid(request);
    const std::string bytes = bytes_of(file);
    const CurrentGrid from_memory = read_current_grid(
        std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()), request);
    EXPECT_EQ(from_file.u_mps, from_memory.u_mps) << kind;
    EXPECT_EQ(from_file.times_s, from_memory.times_s) << kind;
    EXPECT_EQ(from_file.checksum, from_memory.checksum) << kind;
    EXPECT_EQ(from_file.u_mps.size(), 72u) << kind;
  }
}

}  // namespace
}  // namespace auvtrack
