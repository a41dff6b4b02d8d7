// CF time (https://cfconventions.org, "Time coordinate"): reference dates, "<unit> since <date>"
// units and the conversion of a time axis to seconds about a start, for the reader and the
// writer of gridded currents alike (so that whatever the writer writes, the reader accepts).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "io/netcdf_error.h"

namespace auvtrack {

// Seconds since 1970-01-01 00:00:00 of a CF reference time "2024-01-01", "2024-01-01 06:30",
// "2024-01-01T06:30:00Z" (proleptic Gregorian, UTC; a "+hh:mm" offset with hh <= 23 and
// mm <= 59 is applied). Throws NetcdfError naming the text when it is not such a date.
double parse_cf_datetime(std::string_view text);

// A CF time unit "hours since 2024-01-01": seconds per unit and the reference in seconds since
// 1970 (units: seconds, minutes, hours, days and their usual abbreviations).
struct CfTimeUnits {
  double seconds_per_unit = 1.0;
  double reference_s = 0.0;
};
CfTimeUnits parse_cf_time_units(std::string_view units);

// The values of a time axis in `unit`, as seconds since `start_s` (seconds since 1970), or
// NetcdfError("<what>: ...") naming the first index where the file values or the converted
// seconds are not finite or not strictly increasing (a large value in days overflows; two
// times 1e17 and 1e17 + 1 s are the same double).
std::vector<double> episode_times(const std::vector<double>& values, const CfTimeUnits& unit,
                                  double start_s, std::string_view what);

}  // namespace auvtrack
