// The one CSV reader of the project (figures, experiment reports): comma-separated fields, numbers
// in C locale.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace auvtrack {

// Splits one line at commas (no quoting: the project's CSVs hold names and numbers only);
// a trailing '\r' is dropped.
std::vector<std::string_view> split_csv_line(std::string_view line);

// The whole field as a number ("nan" and "inf" included); nullopt when it is not one.
std::optional<double> parse_number(std::string_view field);

}  // namespace auvtrack
