// The one reading of a whole-number command-line value (counts, seeds, sizes): decimal digits
// only (no sign, no spaces, no base prefix), within a range, so that "-1", "" and numbers past
// the range are refused with the option, its range and the value instead of being converted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace auvtrack {

// What is wrong with `text` as an integer in [min, max]: "must be an integer in [min, max]
// (got 'text')", or nullopt when it is one.
std::optional<std::string> integer_option_problem(std::string_view text, std::uint64_t min,
                                                  std::uint64_t max);

// The value of `text`, or std::invalid_argument("{option}: must be an integer in [min, max]
// (got 'text')").
std::uint64_t parse_integer_option(std::string_view option, std::string_view text,
                                   std::uint64_t min, std::uint64_t max);

}  // namespace auvtrack
