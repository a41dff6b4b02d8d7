#include "eval/integer_option.h"

#include <fmt/format.h>

#include <charconv>
#include <stdexcept>

namespace auvtrack {

std::optional<std::string> integer_option_problem(std::string_view text, std::uint64_t min,
                                                  std::uint64_t max) {
  std::uint64_t value = 0;
  const bool digits_only =
      !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
  // from_chars refuses values past 2^64 − 1 (result_out_of_range) instead of wrapping.
  const bool parsed =
      digits_only &&
      std::from_chars(text.data(), text.data() + text.size(), value).ec == std::errc{};
  if (parsed && value >= min && value <= max) return std::nullopt;
  return fmt::format("must be an integer in [{}, {}] (got '{}')", min, max, text);
}

std::uint64_t parse_integer_option(std::string_view option, std::string_view text,
                                   std::uint64_t min, std::uint64_t max) {
  if (const auto problem = integer_option_problem(text, min, max)) {
    throw std::invalid_argument(fmt::format("{}: {}", option, *problem));
  }
  std::uint64_t value = 0;
  std::from_chars(text.data(), text.data() + text.size(), value);
  return value;
}

}  // namespace auvtrack
