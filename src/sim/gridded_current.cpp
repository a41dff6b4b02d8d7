#include "sim/gridded_current.h"

#include <fmt/format.h>
#include <netcdf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <system_error>

namespace auvtrack {

namespace {

constexpr double kEarthRadiusM = 6371000.0;  // mean radius (IUGG) of the tangent-plane map
constexpr double kDegree = kPi / 180.0;
// The most node values one variable may bring (as doubles, 2 GiB): a larger file is a request
// for a subset, not for memory.
constexpr std::size_t kMaxValues = std::size_t{1} << 28;

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  return text;
}

// Days from 1970-01-01 to y-m-d in the proleptic Gregorian calendar (H. Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

bool leap(std::int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

// Reads digits at `at` into `value`; false when there are none.
bool read_int(std::string_view text, std::size_t& at, std::int64_t& value, int max_digits) {
  const std::size_t start = at;
  while (at < text.size() && at - start < static_cast<std::size_t>(max_digits) &&
         std::isdigit(static_cast<unsigned char>(text[at]))) {
    ++at;
  }
  if (at == start) return false;
  std::from_chars(text.data() + start, text.data() + at, value);
  return true;
}

}  // namespace

double parse_cf_datetime(std::string_view original) {
  const std::string_view text = trim(original);
  auto bad = [&](std::string_view why) {
    return GriddedCurrentError(fmt::format(
        "'{}' is not a date and time ({}; expected e.g. 2024-01-01, 2024-01-01 06:00:00 or "
        "2024-01-01T06:00:00Z)",
        original, why));
  };
  std::size_t at = 0;
  std::int64_t year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
  bool negative_year = false;
  if (at < text.size() && text[at] == '-') {
    negative_year = true;
    ++at;
  }
  if (!read_int(text, at, year, 6) || at >= text.size() || text[at++] != '-' ||
      !read_int(text, at, month, 2) || at >= text.size() || text[at++] != '-' ||
      !read_int(text, at, day, 2)) {
    throw bad("no year-month-day");
  }
  if (negative_year) year = -year;
  const std::array<int, 12> month_days{31, leap(year) ? 29 : 28, 31, 30, 31, 30, 31, 31, 30, 31, 30,
                                       31};
  if (month < 1 || month > 12) throw bad("month out of range");
  if (day < 1 || day > month_days[month - 1]) throw bad("day out of range");
  if (at < text.size() && (text[at] == 'T' || text[at] == ' ')) {
    ++at;
    while (at < text.size() && text[at] == ' ') ++at;
    if (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at]))) {
      if (!read_int(text, at, hour, 2) || at >= text.size() || text[at++] != ':' ||
          !read_int(text, at, minute, 2)) {
        throw bad("time of day is not hh:mm[:ss]");
      }
      if (at < text.size() && text[at] == ':') {
        ++at;
        const std::size_t start = at;
        while (at < text.size() &&
               (std::isdigit(static_cast<unsigned char>(text[at])) || text[at] == '.')) {
          ++at;
        }
        const auto [end, error] = std::from_chars(text.data() + start, text.data() + at, second);
        if (error != std::errc() || end != text.data() + at) throw bad("seconds are not a number");
      }
      if (hour > 24 || minute > 59 || !(second < 61.0)) throw bad("time of day out of range");
    }
  }
  while (at < text.size() && text[at] == ' ') ++at;
  double offset_s = 0.0;
  const std::string zone = lower(text.substr(at));
  if (zone == "z" || zone == "utc" || zone == "gmt" || zone.empty()) {
  } else if (zone[0] == '+' || zone[0] == '-') {
    std::size_t z = 1;
    std::int64_t zh = 0, zm = 0;
    if (!read_int(zone, z, zh, 2)) throw bad("time zone offset is not ±hh[:mm]");
    if (z < zone.size() && zone[z] == ':') ++z;
    if (z < zone.size() && !read_int(zone, z, zm, 2)) throw bad("time zone offset is not ±hh:mm");
    if (z != zone.size()) throw bad("unexpected text after the time zone");
    offset_s = (zone[0] == '+' ? 1.0 : -1.0) * static_cast<double>(zh * 3600 + zm * 60);
  } else {
    throw bad(fmt::format("unexpected text '{}'", text.substr(at)));
  }
  const std::int64_t days =
      days_from_civil(year, static_cast<unsigned>(month), static_cast<unsigned>(day));
  return static_cast<double>(days * 86400 + hour * 3600 + minute * 60) + second - offset_s;
}

CfTimeUnits parse_cf_time_units(std::string_view units) {
  const std::string text = lower(trim(units));
  const std::size_t since = text.find(" since ");
  if (since == std::string::npos) {
    throw GriddedCurrentError(fmt::format(
        "time units '{}' are not '<unit> since <date>' (e.g. 'hours since 2024-01-01')", units));
  }
  const std::string unit(trim(std::string_view(text).substr(0, since)));
  double seconds = 0.0;
  if (unit == "seconds" || unit == "second" || unit == "secs" || unit == "sec" || unit == "s") {
    seconds = 1.0;
  } else if (unit == "minutes" || unit == "minute" || unit == "mins" || unit == "min") {
    seconds = 60.0;
  } else if (unit == "hours" || unit == "hour" || unit == "hrs" || unit == "hr" || unit == "h") {
    seconds = 3600.0;
  } else if (unit == "days" || unit == "day" || unit == "d") {
    seconds = 86400.0;
  } else {
    throw GriddedCurrentError(
        fmt::format("time units '{}': unknown unit '{}' (expected seconds, minutes, hours or days)",
                    units, unit));
  }
  // The date keeps its original case (a 'T' separator).
  const std::string_view date = trim(units).substr(since + 7);
  try {
    return {seconds, parse_cf_datetime(date)};
  } catch (const GriddedCurrentError& e) {
    throw GriddedCurrentError(fmt::format("time units '{}': {}", units, e.what()));
  }
}

// ---------------------------------------------------------------------------------------------
// The grid

GriddedCurrent::GriddedCurrent(std::vector<double> x_m, std::vector<double> y_m,
                               std::vector<double> times_s, std::vector<double> u_mps,
                               std::vector<double> v_mps, std::string description)
    : x_(std::move(x_m)),
      y_(std::move(y_m)),
      times_(std::move(times_s)),
      u_(std::move(u_mps)),
      v_(std::move(v_mps)),
      description_(std::move(description)) {
  auto increasing = [](const std::vector<double>& axis) {
    for (std::size_t k = 0; k < axis.size(); ++k) {
      if (!std::isfinite(axis[k]) || (k > 0 && !(axis[k] > axis[k - 1]))) return false;
    }
    return true;
  };
  if (x_.size() < 2 || y_.size() < 2 || !increasing(x_) || !increasing(y_) || !increasing(times_)) {
    throw std::invalid_argument(
        "GriddedCurrent: axes must be finite and strictly increasing, x and y with >= 2 points");
  }
  frames_ = std::max<int>(1, static_cast<int>(times_.size()));
  const std::size_t nodes = x_.size() * y_.size();
  if (u_.size() != nodes * frames_ || v_.size() != u_.size()) {
    throw std::invalid_argument("GriddedCurrent: u and v must hold nx·ny·frames values");
  }
  double max_dx = 0.0, max_dy = 0.0;
  for (std::size_t i = 1; i < x_.size(); ++i) max_dx = std::max(max_dx, x_[i] - x_[i - 1]);
  for (std::size_t j = 1; j < y_.size(); ++j) max_dy = std::max(max_dy, y_[j] - y_[j - 1]);
  land_radius_m_ = 0.5 * std::max(max_dx, max_dy);
  // A node without water in any frame is land in all of them, with zero velocity.
  for (std::size_t n = 0; n < nodes; ++n) {
    bool land = false;
    for (int f = 0; f < frames_; ++f) {
      const std::size_t k = f * nodes + n;
      if (!std::isfinite(u_[k]) || !std::isfinite(v_[k])) land = true;
    }
    if (land) {
      for (int f = 0; f < frames_; ++f) u_[f * nodes + n] = v_[f * nodes + n] = 0.0;
      land_nodes_.push_back({x_[n % x_.size()], y_[n / x_.size()]});
    }
  }
  for (std::size_t k = 0; k < u_.size(); ++k) {
    max_speed_mps_ = std::max(max_speed_mps_, std::hypot(u_[k], v_[k]));
  }
  index_land();
}

void GriddedCurrent::index_land() {
  land_bucket_start_.clear();
  land_bucket_nodes_.clear();
  land_buckets_x_ = land_buckets_y_ = 0;
  if (land_nodes_.empty()) return;
  // Every spacing is at most 2·land_radius, so a bucket holds at most 3 × 3 nodes and there are
  // at most about a quarter as many buckets as grid nodes.
  land_bucket_m_ = 4.0 * land_radius_m_;
  Vec2 low = land_nodes_.front(), high = low;
  for (const Vec2 node : land_nodes_) {
    low = {std::min(low.x, node.x), std::min(low.y, node.y)};
    high = {std::max(high.x, node.x), std::max(high.y, node.y)};
  }
  land_origin_ = low;
  land_buckets_x_ = static_cast<int>((high.x - low.x) / land_bucket_m_) + 1;
  land_buckets_y_ = static_cast<int>((high.y - low.y) / land_bucket_m_) + 1;
  const auto bucket_of = [&](Vec2 node) {
    const int bx =
        std::min(static_cast<int>((node.x - low.x) / land_bucket_m_), land_buckets_x_ - 1);
    const int by =
        std::min(static_cast<int>((node.y - low.y) / land_bucket_m_), land_buckets_y_ - 1);
    return static_cast<std::size_t>(by) * land_buckets_x_ + bx;
  };
  // Counting sort of the node indices by bucket (ascending indices within each bucket).
  land_bucket_start_.assign(static_cast<std::size_t>(land_buckets_x_) * land_buckets_y_ + 1, 0);
  for (const Vec2 node : land_nodes_) ++land_bucket_start_[bucket_of(node) + 1];
  for (std::size_t b = 1; b < land_bucket_start_.size(); ++b) {
    land_bucket_start_[b] += land_bucket_start_[b - 1];
  }
  land_bucket_nodes_.resize(land_nodes_.size());
  std::vector<int> next(land_bucket_start_.begin(), land_bucket_start_.end() - 1);
  for (int k = 0; k < static_cast<int>(land_nodes_.size()); ++k) {
    land_bucket_nodes_[next[bucket_of(land_nodes_[k])]++] = k;
  }
}

int GriddedCurrent::nearest_land_nodes(Vec2 p, double max_distance_m, std::span<int> out) const {
  const int want = static_cast<int>(std::min<std::size_t>(out.size(), kMaxNearestLandNodes));
  if (want == 0 || land_nodes_.empty() || !std::isfinite(p.x) || !std::isfinite(p.y) ||
      !(max_distance_m >= 0.0)) {
    return 0;
  }
  // p's bucket (bx, by), possibly outside the bucket grid (kept in range of an int64).
  const double side = land_bucket_m_;
  constexpr double kFar = 1e15;
  const auto bucket_coordinate = [&](double value, double origin) {
    return static_cast<std::int64_t>(std::floor(std::clamp((value - origin) / side, -kFar, kFar)));
  };
  const std::int64_t bx = bucket_coordinate(p.x, land_origin_.x);
  const std::int64_t by = bucket_coordinate(p.y, land_origin_.y);
  const std::int64_t nx = land_buckets_x_, ny = land_buckets_y_;
  // The buckets at Chebyshev distance k from (bx, by) form ring k; rings below `first` miss
  // the bucket grid, rings above `last` too.
  const std::int64_t first = std::max({std::int64_t{0}, -bx, bx - (nx - 1), -by, by - (ny - 1)});
  const std::int64_t last = std::max({bx, nx - 1 - bx, by, ny - 1 - by});
  const double max_squared = max_distance_m * max_distance_m;
  // The best so far in out[0 … found), their squared distances in d2s; sorted by (squared
  // distance, index).
  int found = 0;
  std::array<double, kMaxNearestLandNodes> d2s{};
  const auto consider = [&](int k) {
    const double d2 = norm_squared(land_nodes_[k] - p);
    if (d2 > max_squared) return;
    const auto before = [&](int n) { return d2 < d2s[n] || (d2 == d2s[n] && k < out[n]); };
    if (found == want && !before(want - 1)) return;
    int n = found < want ? found++ : want - 1;
    for (; n > 0 && before(n - 1); --n) {
      d2s[n] = d2s[n - 1];
      out[n] = out[n - 1];
    }
    d2s[n] = d2;
    out[n] = k;
  };
  const auto visit = [&](std::int64_t x, std::int64_t y) {
    if (x < 0 || x >= nx || y < 0 || y >= ny) return;
    const std::size_t b = static_cast<std::size_t>(y * nx + x);
    for (int n = land_bucket_start_[b]; n < land_bucket_start_[b + 1]; ++n) {
      consider(land_bucket_nodes_[n]);
    }
  };
  for (std::int64_t k = first; k <= last; ++k) {
    if (k > 0) {
      // A node in ring k or beyond lies outside the square of the rings below k: at least
      // this far from p (less a rounding allowance).
      const double inner = static_cast<double>(k - 1);
      const double reach =
          std::min({p.x - (land_origin_.x + (static_cast<double>(bx) - inner) * side),
                    land_origin_.x + (static_cast<double>(bx) + inner + 1.0) * side - p.x,
                    p.y - (land_origin_.y + (static_cast<double>(by) - inner) * side),
                    land_origin_.y + (static_cast<double>(by) + inner + 1.0) * side - p.y});
      const double bound = std::max(0.0, reach - 1e-9 * side);
      if (bound > max_distance_m) break;
      if (found == want && bound * bound > d2s[want - 1]) break;
    }
    const std::int64_t x0 = std::max(bx - k, std::int64_t{0}), x1 = std::min(bx + k, nx - 1);
    for (std::int64_t x = x0; x <= x1; ++x) {
      visit(x, by - k);
      if (k > 0) visit(x, by + k);
    }
    const std::int64_t y0 = std::max(by - k + 1, std::int64_t{0});
    const std::int64_t y1 = std::min(by + k - 1, ny - 1);
    for (std::int64_t y = y0; y <= y1; ++y) {
      visit(bx - k, y);
      if (k > 0) visit(bx + k, y);
    }
  }
  return found;
}

GriddedCurrent::TimeWeights GriddedCurrent::at_time(double time_s) const {
  if (frames_ <= 1 || !(time_s > times_.front())) return {0, 0, 0.0};
  if (!(time_s < times_.back())) return {frames_ - 1, frames_ - 1, 0.0};
  const int k1 =
      static_cast<int>(std::upper_bound(times_.begin(), times_.end(), time_s) - times_.begin());
  const int k0 = k1 - 1;
  return {k0, k1, (time_s - times_[k0]) / (times_[k1] - times_[k0])};
}

GriddedCurrent::Cell GriddedCurrent::locate(Vec2 p) const {
  auto axis_cell = [](const std::vector<double>& axis, double value, int& cell, double& t) {
    const double clamped = std::clamp(value, axis.front(), axis.back());
    const auto upper = std::upper_bound(axis.begin() + 1, axis.end() - 1, clamped);
    cell = static_cast<int>(upper - axis.begin()) - 1;
    t = (clamped - axis[cell]) / (axis[cell + 1] - axis[cell]);
  };
  Cell c{};
  axis_cell(x_, std::isnan(p.x) ? x_.front() : p.x, c.i, c.tx);
  axis_cell(y_, std::isnan(p.y) ? y_.front() : p.y, c.j, c.ty);
  return c;
}

Vec2 GriddedCurrent::velocity(Vec2 p, const TimeWeights& w) const {
  const Cell c = locate(p);
  auto bilinear = [&](const std::vector<double>& f, int frame) {
    const double a = f[index(frame, c.j, c.i)], b = f[index(frame, c.j, c.i + 1)];
    const double d = f[index(frame, c.j + 1, c.i)], e = f[index(frame, c.j + 1, c.i + 1)];
    return (1.0 - c.ty) * ((1.0 - c.tx) * a + c.tx * b) + c.ty * ((1.0 - c.tx) * d + c.tx * e);
  };
  Vec2 out{bilinear(u_, w.frame0), bilinear(v_, w.frame0)};
  if (w.weight1 != 0.0) {
    const Vec2 later{bilinear(u_, w.frame1), bilinear(v_, w.frame1)};
    out = (1.0 - w.weight1) * out + w.weight1 * later;
  }
  return out;
}

double GriddedCurrent::vorticity(Vec2 p, const TimeWeights& w) const {
  const Cell c = locate(p);
  const double dx = x_[c.i + 1] - x_[c.i];
  const double dy = y_[c.j + 1] - y_[c.j];
  auto curl = [&](int frame) {
    auto at = [&](const std::vector<double>& f, int dj, int di) {
      return f[index(frame, c.j + dj, c.i + di)];
    };
    const double dv_dx =
        ((1.0 - c.ty) * (at(v_, 0, 1) - at(v_, 0, 0)) + c.ty * (at(v_, 1, 1) - at(v_, 1, 0))) / dx;
    const double du_dy =
        ((1.0 - c.tx) * (at(u_, 1, 0) - at(u_, 0, 0)) + c.tx * (at(u_, 1, 1) - at(u_, 0, 1))) / dy;
    return dv_dx - du_dy;
  };
  const double first = curl(w.frame0);
  return w.weight1 == 0.0 ? first : (1.0 - w.weight1) * first + w.weight1 * curl(w.frame1);
}

// ---------------------------------------------------------------------------------------------
// Reading NetCDF

namespace {

class NcReader {
 public:
  explicit NcReader(std::string path) : path_(std::move(path)) {
    std::error_code error;
    const auto status = std::filesystem::status(path_, error);
    if (error || !std::filesystem::exists(status)) {
      fail(fmt::format("cannot open: {}", error ? error.message() : "no such file"));
    }
    if (!std::filesystem::is_regular_file(status)) fail("cannot open: not a regular file");
    check(nc_open(path_.c_str(), NC_NOWRITE, &id_), "cannot open as NetCDF");
  }
  ~NcReader() { nc_close(id_); }
  NcReader(const NcReader&) = delete;
  NcReader& operator=(const NcReader&) = delete;

  [[noreturn]] void fail(std::string_view message) const {
    throw GriddedCurrentError(fmt::format("{}: {}", path_, message));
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
  std::vector<double> read(int var, const std::vector<std::size_t>& start,
                           const std::vector<std::size_t>& count) const {
    std::size_t total = 1;
    for (std::size_t c : count) total *= c;
    if (total > kMaxValues) {
      fail(
          fmt::format("variable '{}': {} values are more than the {} read at most (cut the "
                      "file down to the region and times needed)",
                      variable_name(var), total, kMaxValues));
    }
    std::vector<double> values(total);
    check(nc_get_vara_double(id_, var, start.data(), count.data(), values.data()),
          fmt::format("reading variable '{}'", variable_name(var)));
    return values;
  }
  const std::string& path() const { return path_; }
  int id() const { return id_; }

 private:
  std::string path_;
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
  const std::string axis = lower(nc.text_attribute(coordinate, "axis").value_or(""));
  if (axis == "x") return Axis::kX;
  if (axis == "y") return Axis::kY;
  if (axis == "z") return Axis::kZ;
  if (axis == "t") return Axis::kT;
  const std::string standard = lower(nc.text_attribute(coordinate, "standard_name").value_or(""));
  const std::string units = lower(nc.text_attribute(coordinate, "units").value_or(""));
  const std::string name = lower(dim_name);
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
  const std::string u = lower(trim(*units));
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
  std::string u = lower(trim(*units));
  if (one_of(u, {"m/s", "m s-1", "m s^-1", "m.s-1", "m s**-1", "ms-1", "meter/second",
                 "meters/second", "metre/second", "metres/second", "meter second-1",
                 "meters second-1", "meters per second", "metres per second"})) {
    return 1.0;
  }
  if (one_of(u, {"cm/s", "cm s-1", "cm s^-1", "cm.s-1", "centimeters/second"})) return 0.01;
  nc.fail(fmt::format("variable '{}': unknown units '{}' (expected m/s or cm/s)", name, *units));
}

}  // namespace

std::shared_ptr<const GriddedCurrent> GriddedCurrent::load(const GriddedCurrentRequest& request) {
  const NcReader nc(request.path);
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
    const std::string calendar = lower(nc.text_attribute(var, "calendar").value_or("standard"));
    if (!one_of(calendar, {"standard", "gregorian", "proleptic_gregorian"})) {
      nc.fail(
          fmt::format("time axis '{}': calendar '{}' is not supported (standard, gregorian "
                      "or proleptic_gregorian)",
                      name, calendar));
    }
    CfTimeUnits unit;
    try {
      unit = parse_cf_time_units(*units);
    } catch (const GriddedCurrentError& e) {
      nc.fail(fmt::format("time axis '{}': {}", name, e.what()));
    }
    const std::size_t length = nc.dimension_length(dims[where[3]]);
    if (length == 0) nc.fail(fmt::format("time axis '{}' is empty", name));
    times = nc.read(var, {0}, {length});
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (!std::isfinite(times[k]) || (k > 0 && !(times[k] > times[k - 1]))) {
        nc.fail(fmt::format("time axis '{}' is not strictly increasing (at index {})", name, k));
      }
    }
    for (double& t : times) t = unit.reference_s + t * unit.seconds_per_unit;
    double start_s = times.front();
    if (!request.start_time.empty()) {
      try {
        start_s = parse_cf_datetime(request.start_time);
      } catch (const GriddedCurrentError& e) {
        nc.fail(fmt::format("current.start_time: {}", e.what()));
      }
    }
    for (double& t : times) t -= start_s;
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
    if (fill.empty()) {
      // The library's default fill value of the type marks unwritten values.
      switch (nc.type(var)) {
        case NC_BYTE:
          fill = {NC_FILL_BYTE};
          break;
        case NC_SHORT:
          fill = {NC_FILL_SHORT};
          break;
        case NC_INT:
          fill = {NC_FILL_INT};
          break;
        case NC_FLOAT:
          fill = {NC_FILL_FLOAT};
          break;
        case NC_DOUBLE:
          fill = {NC_FILL_DOUBLE};
          break;
        default:
          break;
      }
    }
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
  auto grid = std::make_shared<GriddedCurrent>(
      std::move(axes[0]), std::move(axes[1]), std::move(times), std::move(u), std::move(v),
      fmt::format("{} ({}, {})", request.path, u_name, v_name));
  // Land beyond the margin around the arena cannot touch a vehicle that is still inside.
  const double reach = h + request.land_margin_m + grid->land_radius_m_;
  std::erase_if(grid->land_nodes_,
                [&](Vec2 p) { return std::abs(p.x) > reach || std::abs(p.y) > reach; });
  grid->index_land();
  return grid;
}

}  // namespace auvtrack
