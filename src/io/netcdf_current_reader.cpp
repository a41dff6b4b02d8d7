#include "io/netcdf_current_reader.h"

#include <fmt/format.h>
#include <netcdf.h>
#include <netcdf_mem.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <list>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <system_error>
#include <tuple>

#include "core/limits.h"
#include "core/text.h"
#include "io/cf_time.h"
#include "io/classic_layout.h"

namespace auvtrack {

namespace {

constexpr double kEarthRadiusM = 6371000.0;  // mean radius (IUGG) of the tangent-plane map
constexpr double kDegree = kPi / 180.0;

class NcReader {
 public:
  // The file at `path`: a regular file, its classic header checked against its size.
  explicit NcReader(std::string path) : path_(std::move(path)) {
    std::error_code error;
    const auto status = std::filesystem::status(path_, error);
    if (error || !std::filesystem::exists(status)) {
      fail(fmt::format("cannot open: {}", error ? error.message() : "no such file"));
    }
    if (!std::filesystem::is_regular_file(status)) fail("cannot open: not a regular file");
    std::ifstream file(path_, std::ios::binary);
    const std::uint64_t size = std::filesystem::file_size(path_, error);
    if (!file || error) fail("cannot open: cannot read the file");
    std::array<char, 4> magic{};
    file.read(magic.data(), magic.size());
    if (is_classic_netcdf(
            std::string_view(magic.data(), static_cast<std::size_t>(file.gcount())))) {
      check_classic_layout(
          [&](std::uint64_t offset, std::size_t n, unsigned char* out) {
            file.clear();
            file.seekg(static_cast<std::streamoff>(offset));
            file.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
            return file.gcount() == static_cast<std::streamsize>(n);
          },
          size, path_);
    }
    check(nc_open(path_.c_str(), NC_NOWRITE, &id_), "cannot open as NetCDF");
  }
  // A file's bytes (kept by the caller while the reader lives); `name` stands for the file.
  NcReader(std::span<const unsigned char> bytes, std::string name) : path_(std::move(name)) {
    const std::string_view first(reinterpret_cast<const char*>(bytes.data()),
                                 std::min<std::size_t>(bytes.size(), 4));
    if (is_classic_netcdf(first)) {
      check_classic_layout(
          [&](std::uint64_t offset, std::size_t n, unsigned char* out) {
            if (offset > bytes.size() || n > bytes.size() - offset) return false;
            std::copy_n(bytes.data() + offset, n, out);
            return true;
          },
          bytes.size(), path_);
    }
    // The library reads an in-memory file without writing to it (NC_NOWRITE) but wants a
    // mutable pointer; a private copy keeps the caller's bytes const.
    memory_.assign(bytes.begin(), bytes.end());
    check(nc_open_mem(path_.c_str(), NC_NOWRITE, memory_.size(), memory_.data(), &id_),
          "cannot open as NetCDF");
  }
  ~NcReader() {
    if (id_ >= 0) nc_close(id_);
  }
  NcReader(const NcReader&) = delete;
  NcReader& operator=(const NcReader&) = delete;

  [[noreturn]] void fail(std::string_view message) const {
    throw NetcdfError(fmt::format("{}: {}", path_, message));
  }
  void check(int status, std::string_view what) const {
    if (status != NC_NOERR) fail(fmt::format("{}: {}", what, nc_strerror(status)));
  }

  std::optional<int> variable(const std::string& name) const {
    int var = -1;
    if (nc_inq_varid(id_, name.c_str(), &var) != NC_NOERR) return std::nullopt;
    return var;
  }
  std::string variable_name(int var) const {
    std::array<char, NC_MAX_NAME + 1> name{};
    check(nc_inq_varname(id_, var, name.data()), "reading a variable name");
    return name.data();
  }
  int variable_count() const {
    int count = 0;
    check(nc_inq_nvars(id_, &count), "listing the variables");
    return count;
  }
  std::optional<std::string> text_attribute(int var, const char* name) const {
    nc_type type = NC_NAT;
    std::size_t length = 0;
    if (nc_inq_att(id_, var, name, &type, &length) != NC_NOERR) return std::nullopt;
    if (type == NC_CHAR) {
      std::string value(length, '\0');
      check(nc_get_att_text(id_, var, name, value.data()), fmt::format("reading {}", name));
      while (!value.empty() && value.back() == '\0') value.pop_back();
      return value;
    }
    if (type == NC_STRING && length == 1) {
      char* value = nullptr;
      check(nc_get_att_string(id_, var, name, &value), fmt::format("reading {}", name));
      std::string out = value ? value : "";
      nc_free_string(1, &value);
      return out;
    }
    return std::nullopt;
  }
  std::vector<double> number_attribute(int var, const char* name) const {
    nc_type type = NC_NAT;
    std::size_t length = 0;
    if (nc_inq_att(id_, var, name, &type, &length) != NC_NOERR) return {};
    if (type == NC_CHAR || type == NC_STRING) {
      fail(fmt::format("variable '{}': attribute {} is text, not a number", variable_name(var),
                       name));
    }
    std::vector<double> values(length);
    check(nc_get_att_double(id_, var, name, values.data()),
          fmt::format("variable '{}': reading attribute {}", variable_name(var), name));
    return values;
  }
  std::vector<int> dimensions(int var) const {
    int count = 0;
    check(nc_inq_varndims(id_, var, &count), "reading dimensions");
    std::vector<int> dims(count);
    if (count > 0) check(nc_inq_vardimid(id_, var, dims.data()), "reading dimensions");
    return dims;
  }
  std::string dimension_name(int dim) const {
    std::array<char, NC_MAX_NAME + 1> name{};
    check(nc_inq_dimname(id_, dim, name.data()), "reading a dimension name");
    return name.data();
  }
  std::size_t dimension_length(int dim) const {
    std::size_t length = 0;
    check(nc_inq_dimlen(id_, dim, &length), "reading a dimension length");
    return length;
  }
  nc_type type(int var) const {
    nc_type t = NC_NAT;
    check(nc_inq_vartype(id_, var, &t), "reading a variable type");
    return t;
  }
  // The values of a hyperslab as doubles; the caller has checked the count against the
  // request's memory budget (read_budget below).
  std::vector<double> read(int var, const std::vector<std::size_t>& start,
                           const std::vector<std::size_t>& count) const {
    std::size_t total = 1;
    for (std::size_t c : count) {
      if (__builtin_mul_overflow(total, c, &total)) {
        fail(fmt::format("variable '{}': more values than can be counted", variable_name(var)));
      }
    }
    std::vector<double> values(total);
    check(nc_get_vara_double(id_, var, start.data(), count.data(), values.data()),
          fmt::format("reading variable '{}'", variable_name(var)));
    return values;
  }
  // The value marking unwritten data when there is no _FillValue attribute: the library's own
  // default for the variable's type (nc_inq_var_fill), none for a variable without fill.
  std::vector<double> default_fill(int var) const {
    int no_fill = 0;
    std::array<unsigned char, 8> raw{};
    const nc_type t = type(var);
    if (t == NC_CHAR || t == NC_STRING || t > NC_STRING) return {};  // not numbers: refused on read
    check(nc_inq_var_fill(id_, var, &no_fill, raw.data()),
          fmt::format("variable '{}': reading its fill value", variable_name(var)));
    auto as = [&]<typename T>(T) {
      T value{};
      std::memcpy(&value, raw.data(), sizeof(T));
      return std::vector<double>{static_cast<double>(value)};
    };
    switch (t) {
      case NC_BYTE:
        return as(static_cast<signed char>(0));
      case NC_UBYTE:
        return as(static_cast<unsigned char>(0));
      case NC_SHORT:
        return as(static_cast<short>(0));
      case NC_USHORT:
        return as(static_cast<unsigned short>(0));
      case NC_INT:
        return as(0);
      case NC_UINT:
        return as(0u);
      case NC_INT64:
        return as(static_cast<long long>(0));
      case NC_UINT64:
        return as(static_cast<unsigned long long>(0));
      case NC_FLOAT:
        return as(0.0f);
      case NC_DOUBLE:
        return as(0.0);
      default:
        return {};
    }
  }
  const std::string& path() const { return path_; }
  int id() const { return id_; }

 private:
  std::string path_;
  std::vector<unsigned char> memory_;
  int id_ = -1;
};

enum class Axis { kX, kY, kZ, kT, kNone };

constexpr std::array<std::string_view, 4> kEastNames{
    "eastward_sea_water_velocity", "surface_eastward_sea_water_velocity",
    "baroclinic_eastward_sea_water_velocity", "barotropic_eastward_sea_water_velocity"};
constexpr std::array<std::string_view, 4> kNorthNames{
    "northward_sea_water_velocity", "surface_northward_sea_water_velocity",
    "baroclinic_northward_sea_water_velocity", "barotropic_northward_sea_water_velocity"};

// The velocity component: the configured name, else the one variable with a CF standard name
// of the component, else the first of the common names present.
int find_velocity(const NcReader& nc, const std::string& configured, std::string_view key,
                  std::span<const std::string_view> standard_names,
                  std::span<const std::string_view> common_names) {
  if (!configured.empty()) {
    const std::optional<int> var = nc.variable(configured);
    if (!var) nc.fail(fmt::format("no variable '{}' (current.{})", configured, key));
    return *var;
  }
  std::vector<int> found;
  for (int var = 0; var < nc.variable_count(); ++var) {
    const std::optional<std::string> name = nc.text_attribute(var, "standard_name");
    if (name &&
        std::find(standard_names.begin(), standard_names.end(), *name) != standard_names.end()) {
      found.push_back(var);
    }
  }
  if (found.size() > 1) {
    nc.fail(fmt::format("variables '{}' and '{}' both have standard_name {}: set current.{}",
                        nc.variable_name(found[0]), nc.variable_name(found[1]),
                        standard_names.front(), key));
  }
  if (found.size() == 1) return found[0];
  for (std::string_view name : common_names) {
    if (const std::optional<int> var = nc.variable(std::string(name))) return *var;
  }
  nc.fail(
      fmt::format("no variable has standard_name {} and none is named {}, {} or {}: set "
                  "current.{}",
                  standard_names.front(), common_names[0], common_names[1], common_names[2], key));
}

bool one_of(const std::string& value, std::initializer_list<std::string_view> names) {
  return std::find(names.begin(), names.end(), value) != names.end();
}

Axis axis_of(const NcReader& nc, int coordinate, const std::string& dim_name) {
  const std::string axis = ascii_lower(nc.text_attribute(coordinate, "axis").value_or(""));
  if (axis == "x") return Axis::kX;
  if (axis == "y") return Axis::kY;
  if (axis == "z") return Axis::kZ;
  if (axis == "t") return Axis::kT;
  const std::string standard =
      ascii_lower(nc.text_attribute(coordinate, "standard_name").value_or(""));
  const std::string units = ascii_lower(nc.text_attribute(coordinate, "units").value_or(""));
  const std::string name = ascii_lower(dim_name);
  if (one_of(standard, {"longitude", "projection_x_coordinate", "grid_longitude"}) ||
      one_of(name, {"lon", "longitude", "x", "nav_lon"})) {
    return Axis::kX;
  }
  if (one_of(standard, {"latitude", "projection_y_coordinate", "grid_latitude"}) ||
      one_of(name, {"lat", "latitude", "y", "nav_lat"})) {
    return Axis::kY;
  }
  if (one_of(standard, {"time"}) || units.find(" since ") != std::string::npos ||
      one_of(name, {"time", "t"})) {
    return Axis::kT;
  }
  if (one_of(standard, {"depth", "altitude", "height", "ocean_sigma_coordinate",
                        "ocean_s_coordinate", "ocean_s_coordinate_g1", "ocean_s_coordinate_g2"}) ||
      nc.text_attribute(coordinate, "positive") ||
      one_of(name, {"depth", "z", "lev", "level", "deptht", "depthu", "depthv", "s_rho"})) {
    return Axis::kZ;
  }
  return Axis::kNone;
}

// Metres per unit of a horizontal axis, or 0 for degrees.
double horizontal_units(const NcReader& nc, int coordinate, Axis axis) {
  const std::string name = nc.variable_name(coordinate);
  const std::optional<std::string> units = nc.text_attribute(coordinate, "units");
  if (!units) {
    nc.fail(fmt::format("axis variable '{}' has no units (expected {} or m)", name,
                        axis == Axis::kX ? "degrees_east" : "degrees_north"));
  }
  const std::string u = ascii_lower(trim_space(*units));
  if (one_of(u, {"m", "meter", "meters", "metre", "metres"})) return 1.0;
  if (one_of(u, {"km", "kilometer", "kilometers", "kilometre", "kilometres"})) return 1000.0;
  if (axis == Axis::kX && one_of(u, {"degrees_east", "degree_east", "degrees_e", "degree_e",
                                     "degreese", "degreee", "degrees", "degree"})) {
    return 0.0;
  }
  if (axis == Axis::kY && one_of(u, {"degrees_north", "degree_north", "degrees_n", "degree_n",
                                     "degreesn", "degreen", "degrees", "degree"})) {
    return 0.0;
  }
  nc.fail(fmt::format("axis variable '{}': unknown units '{}' (expected {} or m)", name, *units,
                      axis == Axis::kX ? "degrees_east" : "degrees_north"));
}

// m/s per unit of a velocity variable.
double velocity_units(const NcReader& nc, int var) {
  const std::string name = nc.variable_name(var);
  const std::optional<std::string> units = nc.text_attribute(var, "units");
  if (!units) nc.fail(fmt::format("variable '{}' has no units (expected m/s)", name));
  std::string u = ascii_lower(trim_space(*units));
  if (one_of(u, {"m/s", "m s-1", "m s^-1", "m.s-1", "m s**-1", "ms-1", "meter/second",
                 "meters/second", "metre/second", "metres/second", "meter second-1",
                 "meters second-1", "meters per second", "metres per second"})) {
    return 1.0;
  }
  if (one_of(u, {"cm/s", "cm s-1", "cm s^-1", "cm.s-1", "centimeters/second"})) return 0.01;
  nc.fail(fmt::format("variable '{}': unknown units '{}' (expected m/s or cm/s)", name, *units));
}

CurrentGrid read_grid(const NcReader& nc, const GriddedCurrentRequest& request) {
  const int u_var = find_velocity(nc, request.u_variable, "u_variable", kEastNames,
                                  std::array<std::string_view, 3>{"u", "uo", "water_u"});
  const int v_var = find_velocity(nc, request.v_variable, "v_variable", kNorthNames,
                                  std::array<std::string_view, 3>{"v", "vo", "water_v"});
  const std::string u_name = nc.variable_name(u_var);
  const std::string v_name = nc.variable_name(v_var);
  const std::vector<int> dims = nc.dimensions(u_var);
  if (nc.dimensions(v_var) != dims) {
    nc.fail(fmt::format("variables '{}' and '{}' have different dimensions", u_name, v_name));
  }

  // Which dimension is which axis.
  std::array<int, 4> where{-1, -1, -1, -1};  // position in dims of X, Y, Z, T
  std::array<int, 4> coordinate{-1, -1, -1, -1};
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const std::string dim_name = nc.dimension_name(dims[k]);
    const std::size_t length = nc.dimension_length(dims[k]);
    const std::optional<int> coord = nc.variable(dim_name);
    if (coord && nc.dimensions(*coord) != std::vector<int>{dims[k]}) {
      nc.fail(
          fmt::format("coordinate variable '{}' must be 1-D along its dimension (2-D "
                      "longitudes/latitudes are not supported)",
                      dim_name));
    }
    const Axis axis = coord ? axis_of(nc, *coord, dim_name) : Axis::kNone;
    if (axis == Axis::kNone) {
      if (length == 1) continue;  // a singleton dimension selects itself
      nc.fail(fmt::format(
          "variable '{}': cannot tell which axis dimension '{}' is ({}; expected x/lon, y/lat, "
          "depth or time with an 'axis' attribute X, Y, Z or T)",
          u_name, dim_name,
          coord ? "its coordinate variable says neither"
                : "no coordinate "
                  "variable"));
    }
    const int slot = static_cast<int>(axis);
    if (where[slot] >= 0) {
      nc.fail(fmt::format("variable '{}': dimensions '{}' and '{}' are the same axis", u_name,
                          nc.dimension_name(dims[where[slot]]), dim_name));
    }
    where[slot] = static_cast<int>(k);
    coordinate[slot] = *coord;
  }
  if (where[0] < 0 || where[1] < 0) {
    nc.fail(fmt::format("variable '{}' has no {} dimension (it needs x/lon and y/lat)", u_name,
                        where[0] < 0 ? "x/lon" : "y/lat"));
  }

  // The memory the read takes, checked before anything is allocated (sizes that overflow
  // size_t are refused too): both axes and the time axis, the raw values of one component
  // (the depth level and singleton dimensions selected) and both components' node values.
  {
    std::size_t axis_values = 0, raw_values = 1, node_values = 1;
    bool overflow = false;
    for (std::size_t k = 0; k < dims.size(); ++k) {
      const std::size_t length = nc.dimension_length(dims[k]);
      const bool kept = static_cast<int>(k) == where[0] || static_cast<int>(k) == where[1] ||
                        static_cast<int>(k) == where[3];
      if (!kept) continue;
      overflow |= __builtin_add_overflow(axis_values, length, &axis_values);
      overflow |= __builtin_mul_overflow(raw_values, length, &raw_values);
      overflow |= __builtin_mul_overflow(node_values, length, &node_values);
    }
    std::size_t bytes = 0;
    overflow |= __builtin_mul_overflow(node_values, std::size_t{2}, &node_values);
    overflow |= __builtin_add_overflow(raw_values, node_values, &bytes);
    overflow |= __builtin_add_overflow(bytes, axis_values, &bytes);
    overflow |= __builtin_mul_overflow(bytes, sizeof(double), &bytes);
    if (overflow || bytes > request.max_bytes) {
      std::string sizes;
      for (const int dim : dims) {
        sizes += fmt::format("{}{} = {}", sizes.empty() ? "" : ", ", nc.dimension_name(dim),
                             nc.dimension_length(dim));
      }
      nc.fail(fmt::format(
          "variables '{}' and '{}' ({}) need {} of memory, more than current.max_memory_mib = {} "
          "allows (cut the file down to the region and times needed, or raise the key)",
          u_name, v_name, sizes,
          overflow ? std::string("more than 2^64 bytes") : fmt::format("{} MiB", bytes >> 20),
          request.max_bytes >> 20));
    }
  }

  // Horizontal axes in metres on the tangent plane about the origin.
  const double lon0 = request.origin_lon_lat_deg.x;
  const double lat0 = request.origin_lon_lat_deg.y;
  std::array<std::vector<double>, 2> axes;
  std::array<double, 2> scale{};
  for (int a = 0; a < 2; ++a) {
    const int var = coordinate[a];
    const std::size_t length = nc.dimension_length(dims[where[a]]);
    scale[a] = horizontal_units(nc, var, a == 0 ? Axis::kX : Axis::kY);
    if (length < 2) {
      nc.fail(fmt::format("axis '{}' has {} point(s); interpolation needs at least 2",
                          nc.variable_name(var), length));
    }
    axes[a] = nc.read(var, {0}, {length});
  }
  if ((scale[0] == 0.0) != (scale[1] == 0.0)) {
    nc.fail(fmt::format("axes '{}' and '{}' mix degrees and metres",
                        nc.variable_name(coordinate[0]), nc.variable_name(coordinate[1])));
  }
  const bool degrees = scale[0] == 0.0;
  for (int a = 0; a < 2; ++a) {
    for (double& value : axes[a]) {
      if (!degrees) {
        value *= scale[a];
      } else if (a == 0) {
        value = kEarthRadiusM * std::cos(lat0 * kDegree) * std::remainder(value - lon0, 360.0) *
                kDegree;
      } else {
        value = kEarthRadiusM * (value - lat0) * kDegree;
      }
    }
  }
  // Strictly monotonic; a descending axis is reversed (with the data, below).
  std::array<bool, 2> descending{};
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& axis = axes[a];
    const std::string name = nc.variable_name(coordinate[a]);
    descending[a] = axis[1] < axis[0];
    for (std::size_t k = 0; k < axis.size(); ++k) {
      if (!std::isfinite(axis[k])) nc.fail(fmt::format("axis '{}' has a non-finite value", name));
      if (k > 0 && !(descending[a] ? axis[k] < axis[k - 1] : axis[k] > axis[k - 1])) {
        nc.fail(
            fmt::format("axis '{}' is not strictly monotonic (at index {}{})", name, k,
                        degrees && a == 0 ? ", after mapping longitudes about the origin" : ""));
      }
    }
    if (descending[a]) std::reverse(axes[a].begin(), axes[a].end());
  }
  const double h = request.arena_half_width_m;
  const double slack = 1e-9 * std::max(1.0, h);
  if (axes[0].front() > -h + slack || axes[0].back() < h - slack || axes[1].front() > -h + slack ||
      axes[1].back() < h - slack) {
    nc.fail(fmt::format(
        "the grid covers x in [{:.6g}, {:.6g}] m, y in [{:.6g}, {:.6g}] m{}, which does not "
        "contain the arena |x|, |y| <= {} m",
        axes[0].front(), axes[0].back(), axes[1].front(), axes[1].back(),
        degrees ? fmt::format(" (lon/lat about current.origin_lon_lat_deg = [{}, {}])", lon0, lat0)
                : "",
        h));
  }

  // Depth.
  std::vector<std::size_t> start(dims.size(), 0), count(dims.size(), 1);
  count[where[0]] = axes[0].size();
  count[where[1]] = axes[1].size();
  if (where[2] >= 0) {
    const std::size_t levels = nc.dimension_length(dims[where[2]]);
    if (request.depth_index < 0 || static_cast<std::size_t>(request.depth_index) >= levels) {
      nc.fail(fmt::format("current.depth_index = {} but depth axis '{}' has {} level(s)",
                          request.depth_index, nc.variable_name(coordinate[2]), levels));
    }
    start[where[2]] = static_cast<std::size_t>(request.depth_index);
  } else if (request.depth_index != 0) {
    nc.fail(fmt::format("current.depth_index = {} but variable '{}' has no depth axis",
                        request.depth_index, u_name));
  }

  // Time: file times in seconds since the episode's t = 0.
  std::vector<double> times;
  if (where[3] >= 0) {
    const int var = coordinate[3];
    const std::string name = nc.variable_name(var);
    const std::optional<std::string> units = nc.text_attribute(var, "units");
    if (!units) nc.fail(fmt::format("time axis '{}' has no units", name));
    const std::string calendar =
        ascii_lower(nc.text_attribute(var, "calendar").value_or("standard"));
    if (!one_of(calendar, {"standard", "gregorian", "proleptic_gregorian"})) {
      nc.fail(
          fmt::format("time axis '{}': calendar '{}' is not supported (standard, gregorian "
                      "or proleptic_gregorian)",
                      name, calendar));
    }
    CfTimeUnits unit;
    try {
      unit = parse_cf_time_units(*units);
    } catch (const NetcdfError& e) {
      nc.fail(fmt::format("time axis '{}': {}", name, e.what()));
    }
    const std::size_t length = nc.dimension_length(dims[where[3]]);
    if (length == 0) nc.fail(fmt::format("time axis '{}' is empty", name));
    double start_s = std::numeric_limits<double>::quiet_NaN();  // the file's first time
    if (!request.start_time.empty()) {
      try {
        start_s = parse_cf_datetime(request.start_time);
      } catch (const NetcdfError& e) {
        nc.fail(fmt::format("current.start_time: {}", e.what()));
      }
    }
    try {
      times = episode_times(nc.read(var, {0}, {length}), unit, start_s,
                            fmt::format("time axis '{}'", name));
    } catch (const NetcdfError& e) {
      nc.fail(e.what());
    }
    if (times.size() > 1 && (times.front() > 0.0 || times.back() < request.duration_s)) {
      nc.fail(fmt::format(
          "time axis '{}' covers [{:.6g}, {:.6g}] s about current.start_time, which does not "
          "contain the episode [0, {}] s",
          name, times.front(), times.back(), request.duration_s));
    }
    count[where[3]] = length;
    if (times.size() == 1) times.clear();  // one time: a steady field
  } else if (!request.start_time.empty()) {
    nc.fail(fmt::format("current.start_time is set but variable '{}' has no time axis", u_name));
  }

  // Node values, unpacked, land as NaN, reordered to [frame][j][i] ascending.
  const std::size_t nx = axes[0].size(), ny = axes[1].size();
  const std::size_t frames = where[3] >= 0 ? count[where[3]] : 1;
  auto read_component = [&](int var) {
    const std::string name = nc.variable_name(var);
    const std::vector<double> raw = nc.read(var, start, count);
    auto one = [&](const char* attribute, double fallback) {
      const std::vector<double> values = nc.number_attribute(var, attribute);
      if (values.size() > 1) {
        nc.fail(fmt::format("variable '{}': attribute {} has {} values, not one", name, attribute,
                            values.size()));
      }
      return values.empty() ? fallback : values[0];
    };
    const double scale_factor = one("scale_factor", 1.0);
    const double add_offset = one("add_offset", 0.0);
    std::vector<double> missing = nc.number_attribute(var, "missing_value");
    std::vector<double> fill = nc.number_attribute(var, "_FillValue");
    if (fill.empty()) fill = nc.default_fill(var);
    missing.insert(missing.end(), fill.begin(), fill.end());
    std::vector<double> valid = nc.number_attribute(var, "valid_range");
    double valid_min = -std::numeric_limits<double>::infinity();
    double valid_max = std::numeric_limits<double>::infinity();
    if (valid.size() == 2) {
      valid_min = valid[0];
      valid_max = valid[1];
    }
    if (const auto v = nc.number_attribute(var, "valid_min"); v.size() == 1) valid_min = v[0];
    if (const auto v = nc.number_attribute(var, "valid_max"); v.size() == 1) valid_max = v[0];
    const double units = velocity_units(nc, var);

    std::vector<std::size_t> stride(dims.size(), 1);
    for (std::size_t k = dims.size(); k-- > 1;) stride[k - 1] = stride[k] * count[k];
    std::vector<double> out(nx * ny * frames);
    for (std::size_t f = 0; f < frames; ++f) {
      for (std::size_t j = 0; j < ny; ++j) {
        for (std::size_t i = 0; i < nx; ++i) {
          const std::size_t fi = descending[0] ? nx - 1 - i : i;
          const std::size_t fj = descending[1] ? ny - 1 - j : j;
          std::size_t at = fi * stride[where[0]] + fj * stride[where[1]];
          if (where[3] >= 0) at += f * stride[where[3]];
          const double value = raw[at];
          const bool is_missing = std::isnan(value) || value < valid_min || value > valid_max ||
                                  std::find(missing.begin(), missing.end(), value) != missing.end();
          out[(f * ny + j) * nx + i] = is_missing ? std::numeric_limits<double>::quiet_NaN()
                                                  : units * (value * scale_factor + add_offset);
          if (!is_missing && !std::isfinite(out[(f * ny + j) * nx + i])) {
            nc.fail(fmt::format("variable '{}' has a non-finite velocity", name));
          }
        }
      }
    }
    return out;
  };
  std::vector<double> u = read_component(u_var);
  std::vector<double> v = read_component(v_var);
  // Water velocities within the bound of background_mps (land, a node without water in some
  // frame, gets zero velocity whatever the other component holds).
  for (std::size_t n = 0; n < nx * ny; ++n) {
    bool land = false;
    for (std::size_t f = 0; f < frames; ++f) {
      land |= std::isnan(u[f * nx * ny + n]) || std::isnan(v[f * nx * ny + n]);
    }
    if (land) continue;
    for (std::size_t f = 0; f < frames; ++f) {
      for (const auto& [values, name] : {std::pair{&u, u_name}, std::pair{&v, v_name}}) {
        const double speed = (*values)[f * nx * ny + n];
        if (!(std::abs(speed) <= kMaxSpeedMps)) {
          const std::size_t i = descending[0] ? nx - 1 - n % nx : n % nx;
          const std::size_t j = descending[1] ? ny - 1 - n / nx : n / nx;
          nc.fail(fmt::format(
              "variable '{}': the velocity {} m/s at x index {}, y index {}{} is out of range "
              "(|u|, |v| <= {} m/s, the bound of current.background_mps)",
              name, speed, i, j, where[3] >= 0 ? fmt::format(", time index {}", f) : "",
              kMaxSpeedMps));
        }
      }
    }
  }
  try {
    return make_current_grid(std::move(axes[0]), std::move(axes[1]), std::move(times), std::move(u),
                             std::move(v), fmt::format("{} ({}, {})", nc.path(), u_name, v_name));
  } catch (const std::invalid_argument& e) {
    nc.fail(e.what());  // not expected: every rule was checked above, with its variable named
  }
}
}  // namespace

namespace {

// The library is not thread-safe: every call into it in this process goes through this lock.
std::mutex& netcdf_mutex() {
  static std::mutex mutex;
  return mutex;
}

// True when the file is HDF5 (netCDF-4): its signature at offset 0, 512, 1024, 2048, ...
bool is_hdf5_file(const std::string& path) {
  constexpr std::string_view kSignature("\x89HDF\r\n\x1a\n", 8);
  std::ifstream file(path, std::ios::binary);
  for (std::uint64_t offset = 0; offset <= (std::uint64_t{1} << 30);
       offset = offset ? 2 * offset : 512) {
    std::array<char, 8> bytes{};
    file.clear();
    file.seekg(static_cast<std::streamoff>(offset));
    if (!file.read(bytes.data(), bytes.size())) return false;
    if (std::string_view(bytes.data(), bytes.size()) == kSignature) return true;
  }
  return false;
}

void append_raw(std::string& out, const void* data, std::size_t size) {
  if (size > 0) out.append(static_cast<const char*>(data), size);
}
void append_size(std::string& out, std::size_t n) { append_raw(out, &n, sizeof n); }
template <typename T>
void append_vector(std::string& out, const std::vector<T>& values) {
  append_size(out, values.size());
  append_raw(out, values.data(), values.size() * sizeof(T));
}
void append_string(std::string& out, const std::string& text) {
  append_size(out, text.size());
  out += text;
}

// Reads back what the child wrote; false when the bytes are short.
class Unpacker {
 public:
  explicit Unpacker(std::string_view bytes) : bytes_(bytes) {}
  bool raw(void* out, std::size_t size) {
    if (size > bytes_.size() - at_) return false;
    if (size == 0) return true;  // an empty vector's data() may be null
    std::memcpy(out, bytes_.data() + at_, size);
    at_ += size;
    return true;
  }
  bool size(std::size_t& n) { return raw(&n, sizeof n); }
  template <typename T>
  bool vector(std::vector<T>& values) {
    std::size_t n = 0;
    if (!size(n) || n > (bytes_.size() - at_) / sizeof(T)) return false;
    values.resize(n);
    return raw(values.data(), n * sizeof(T));
  }
  bool string(std::string& text) {
    std::size_t n = 0;
    if (!size(n) || n > bytes_.size() - at_) return false;
    text.assign(bytes_.substr(at_, n));
    at_ += n;
    return true;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t at_ = 0;
};

// A netCDF-4 file is read in a child process: Debian's HDF5 1.10.8 loops forever on some
// malformed files (a corrupt global heap reached through a dimension scale's attribute; ncdump
// hangs on them too, found by the fuzz target), and a child can be stopped where a thread
// inside the library cannot. The child sends the grid (or the NetcdfError's message) through a
// pipe; it is killed after request.max_read_s. The parent's memory is the child's by
// copy-on-write, so nothing is reloaded.
CurrentGrid read_in_child(const GriddedCurrentRequest& request) {
  int fds[2];
  if (::pipe(fds) != 0) {
    throw NetcdfError(fmt::format("{}: cannot read: pipe: {}", request.path, std::strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw NetcdfError(fmt::format("{}: cannot read: fork: {}", request.path, std::strerror(errno)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    std::string out;
    try {
      const NcReader nc(request.path);
      const CurrentGrid g = read_grid(nc, request);
      out = "G";
      append_vector(out, g.x_m);
      append_vector(out, g.y_m);
      append_vector(out, g.times_s);
      append_vector(out, g.u_mps);
      append_vector(out, g.v_mps);
      append_vector(out, g.land_nodes);
      append_raw(out, &g.land_radius_m, sizeof g.land_radius_m);
      append_raw(out, &g.max_speed_mps, sizeof g.max_speed_mps);
      append_string(out, g.description);
    } catch (const NetcdfError& e) {
      out = std::string("E") + e.what();
    } catch (const std::exception& e) {
      out = std::string("X") + e.what();
    }
    const char* at = out.data();
    std::size_t left = out.size();
    while (left > 0) {
      const ssize_t n = ::write(fds[1], at, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) ::_exit(3);
      at += n;
      left -= static_cast<std::size_t>(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string bytes;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(request.max_read_s);
  bool timed_out = false;
  std::array<char, 1 << 16> buffer{};
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fds[0], buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buffer.data(), static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    throw NetcdfError(fmt::format(
        "{}: the NetCDF/HDF5 library did not finish reading it within {} s (a malformed "
        "netCDF-4 file makes HDF5 loop; `ncdump -h` shows whether the library can read it)",
        request.path, request.max_read_s));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.empty()) {
    throw NetcdfError(
        fmt::format("{}: the NetCDF/HDF5 library failed reading it ({}; a malformed netCDF-4 file)",
                    request.path,
                    WIFSIGNALED(status) ? fmt::format("signal {}", WTERMSIG(status))
                                        : fmt::format("exit status {}", WEXITSTATUS(status))));
  }
  if (bytes[0] == 'E') throw NetcdfError(bytes.substr(1));
  if (bytes[0] == 'X') {
    throw NetcdfError(fmt::format("{}: cannot read: {}", request.path, bytes.substr(1)));
  }
  CurrentGrid g;
  Unpacker in(std::string_view(bytes).substr(1));
  if (!in.vector(g.x_m) || !in.vector(g.y_m) || !in.vector(g.times_s) || !in.vector(g.u_mps) ||
      !in.vector(g.v_mps) || !in.vector(g.land_nodes) ||
      !in.raw(&g.land_radius_m, sizeof g.land_radius_m) ||
      !in.raw(&g.max_speed_mps, sizeof g.max_speed_mps) || !in.string(g.description) ||
      !in.done()) {
    throw NetcdfError(
        fmt::format("{}: cannot read: the reading process's answer is incomplete", request.path));
  }
  return g;
}

}  // namespace

CurrentGrid read_current_grid(const GriddedCurrentRequest& request) {
  CurrentGrid grid;
  {
    const std::lock_guard lock(netcdf_mutex());
    if (is_hdf5_file(request.path)) {
      grid = read_in_child(request);
    } else {
      const NcReader nc(request.path);
      grid = read_grid(nc, request);
    }
  }
  // The checksum of the bytes the reader accepted (a file replaced meanwhile fails a later
  // comparison, it cannot pass one).
  std::ifstream file(request.path, std::ios::binary);
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<char> buffer(1 << 16);
  while (file) {
    file.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = file.gcount();
    if (n > 0) {
      crc = crc32(crc, reinterpret_cast<const Bytef*>(buffer.data()), static_cast<uInt>(n));
    }
  }
  if (!file.eof()) throw NetcdfError(fmt::format("{}: cannot read the file", request.path));
  grid.checksum = fmt::format("crc32:{:08x}", crc);
  return grid;
}

CurrentGrid read_current_grid(std::span<const unsigned char> bytes,
                              const GriddedCurrentRequest& request) {
  CurrentGrid grid;
  {
    const std::lock_guard lock(netcdf_mutex());
    const NcReader nc(bytes, request.path);
    grid = read_grid(nc, request);
  }
  grid.checksum =
      fmt::format("crc32:{:08x}", crc32_z(crc32(0L, Z_NULL, 0), bytes.data(), bytes.size()));
  return grid;
}

bool operator==(const GriddedCurrentRequest& a, const GriddedCurrentRequest& b) {
  // Exact comparisons: a request is reused only when every value is the same.
  return a.path == b.path && a.u_variable == b.u_variable && a.v_variable == b.v_variable &&
         a.origin_lon_lat_deg.x == b.origin_lon_lat_deg.x &&
         a.origin_lon_lat_deg.y == b.origin_lon_lat_deg.y && a.depth_index == b.depth_index &&
         a.start_time == b.start_time && a.duration_s == b.duration_s &&
         a.arena_half_width_m == b.arena_half_width_m && a.max_bytes == b.max_bytes;
}

std::shared_ptr<const CurrentGrid> load_current_grid(const GriddedCurrentRequest& request) {
  struct Entry {
    GriddedCurrentRequest request;
    std::uintmax_t size;
    std::filesystem::file_time_type modified;
    std::shared_ptr<const CurrentGrid> grid;
  };
  // A few entries: a process works with one or a handful of scenarios.
  constexpr std::size_t kEntries = 4;
  static std::mutex mutex;
  static std::list<Entry> entries;  // most recently used first
  std::error_code size_error, time_error;
  const std::uintmax_t size = std::filesystem::file_size(request.path, size_error);
  const auto modified = std::filesystem::last_write_time(request.path, time_error);
  const bool identified = !size_error && !time_error;
  if (identified) {
    const std::lock_guard lock(mutex);
    for (auto it = entries.begin(); it != entries.end(); ++it) {
      if (it->request == request && it->size == size && it->modified == modified) {
        entries.splice(entries.begin(), entries, it);
        return entries.front().grid;
      }
    }
  }
  // Read outside the cache's lock: a large file does not hold up other scenarios' lookups (the
  // library's own calls are serialised by netcdf_mutex).
  auto grid = std::make_shared<const CurrentGrid>(read_current_grid(request));
  if (identified) {
    const std::lock_guard lock(mutex);
    entries.push_front({request, size, modified, grid});
    if (entries.size() > kEntries) entries.pop_back();
  }
  return grid;
}

}  // namespace auvtrack
