#include "eval/integer_option.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace auvtrack {
namespace {

constexpr std::uint64_t kInt64Max = std::numeric_limits<std::int64_t>::max();

std::string message_of(std::string_view option, std::string_view text, std::uint64_t min,
                       std::uint64_t max) {
  try {
    parse_integer_option(option, text, min, max);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(IntegerOption, ReadsDecimalDigitsInRange) {
  EXPECT_EQ(parse_integer_option("--seed", "0", 0, kInt64Max), 0u);
  EXPECT_EQ(parse_integer_option("--seed", "9223372036854775807", 0, kInt64Max), kInt64Max);
  EXPECT_EQ(parse_integer_option("--grid", "007", 2, 4001), 7u);  // decimal, not octal
  EXPECT_EQ(parse_integer_option("--jobs", "64", 1, 64), 64u);
  EXPECT_FALSE(
      integer_option_problem("18446744073709551615", 0, std::numeric_limits<std::uint64_t>::max()));
}

TEST(IntegerOption, RefusesWhatIsNotAnIntegerInRange) {
  EXPECT_EQ(message_of("--seed", "-1", 0, kInt64Max),
            "--seed: must be an integer in [0, 9223372036854775807] (got '-1')");
  // 2^64 would wrap to 0 in a 64-bit conversion; 2^63 is past a run file's seeds.
  EXPECT_EQ(message_of("--seed", "18446744073709551616", 0, kInt64Max),
            "--seed: must be an integer in [0, 9223372036854775807] (got '18446744073709551616')");
  EXPECT_NE(message_of("--seed", "9223372036854775808", 0, kInt64Max), "(accepted)");
  EXPECT_EQ(message_of("--seed", "", 0, kInt64Max),
            "--seed: must be an integer in [0, 9223372036854775807] (got '')");
  EXPECT_EQ(message_of("--episodes", "0", 1, 2147483647),
            "--episodes: must be an integer in [1, 2147483647] (got '0')");
  EXPECT_NE(message_of("--total-steps", "99999999999999999999", 1, kInt64Max), "(accepted)");
  EXPECT_EQ(message_of("--grid", "100000", 2, 4001),
            "--grid: must be an integer in [2, 4001] (got '100000')");
  for (const char* bad : {"+1", " 1", "1 ", "1.0", "1e3", "0x10", "abc", "1,000", "--1"}) {
    EXPECT_NE(message_of("--steps", bad, 0, 100), "(accepted)") << bad;
  }
  EXPECT_EQ(integer_option_problem("5", 6, 9), "must be an integer in [6, 9] (got '5')");
}

}  // namespace
}  // namespace auvtrack
