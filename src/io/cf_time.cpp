#include "io/cf_time.h"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>

#include "core/text.h"

namespace auvtrack {

namespace {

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
  const std::string_view text = trim_space(original);
  auto bad = [&](std::string_view why) {
    return NetcdfError(fmt::format(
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
  const std::string zone = ascii_lower(text.substr(at));
  if (zone == "z" || zone == "utc" || zone == "gmt" || zone.empty()) {
  } else if (zone[0] == '+' || zone[0] == '-') {
    std::size_t z = 1;
    std::int64_t zh = 0, zm = 0;
    if (!read_int(zone, z, zh, 2)) throw bad("time zone offset is not ±hh[:mm]");
    if (z < zone.size() && zone[z] == ':') ++z;
    if (z < zone.size() && !read_int(zone, z, zm, 2)) throw bad("time zone offset is not ±hh:mm");
    if (z != zone.size()) throw bad("unexpected text after the time zone");
    if (zh > 23 || zm > 59) throw bad("time zone offset out of range (hours <= 23, minutes <= 59)");
    offset_s = (zone[0] == '+' ? 1.0 : -1.0) * static_cast<double>(zh * 3600 + zm * 60);
  } else {
    throw bad(fmt::format("unexpected text '{}'", text.substr(at)));
  }
  const std::int64_t days =
      days_from_civil(year, static_cast<unsigned>(month), static_cast<unsigned>(day));
  return static_cast<double>(days * 86400 + hour * 3600 + minute * 60) + second - offset_s;
}

CfTimeUnits parse_cf_time_units(std::string_view units) {
  const std::string text = ascii_lower(trim_space(units));
  const std::size_t since = text.find(" since ");
  if (since == std::string::npos) {
    throw NetcdfError(fmt::format(
        "time units '{}' are not '<unit> since <date>' (e.g. 'hours since 2024-01-01')", units));
  }
  const std::string unit(trim_space(std::string_view(text).substr(0, since)));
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
    throw NetcdfError(
        fmt::format("time units '{}': unknown unit '{}' (expected seconds, minutes, hours or days)",
                    units, unit));
  }
  // The date keeps its original case (a 'T' separator).
  const std::string_view date = trim_space(units).substr(since + 7);
  try {
    return {seconds, parse_cf_datetime(date)};
  } catch (const NetcdfError& e) {
    throw NetcdfError(fmt::format("time units '{}': {}", units, e.what()));
  }
}

std::vector<double> episode_times(const std::vector<double>& values, const CfTimeUnits& unit,
                                  double start_s, std::string_view what) {
  auto check = [&](const std::vector<double>& times, std::string_view as) {
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (!std::isfinite(times[k])) {
        throw NetcdfError(fmt::format("{} is not finite at index {}{}", what, k, as));
      }
      if (k > 0 && !(times[k] > times[k - 1])) {
        throw NetcdfError(
            fmt::format("{} is not strictly increasing (at index {}{})", what, k, as));
      }
    }
  };
  check(values, "");
  std::vector<double> times(values.size());
  for (std::size_t k = 0; k < values.size(); ++k) {
    times[k] = unit.reference_s + values[k] * unit.seconds_per_unit;
  }
  check(times, " in seconds since 1970-01-01");
  if (std::isnan(start_s) && !times.empty()) start_s = times.front();
  for (double& t : times) t -= start_s;
  check(times, " in seconds since the start");
  return times;
}

}  // namespace auvtrack
