// The table-driven error tests of the config loaders: each case is a file text and where, on
// which key and with what explanation its error must point.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "config/scenario_loader.h"  // ConfigError

namespace auvtrack::test {

struct ErrorCase {
  const char* name;
  const char* toml;
  const char* where;    // the message starts with this: "cfg.toml:LINE:" or "cfg.toml:LINE:COL:"
  const char* key;      // the key the message names
  const char* message;  // a fragment of the explanation
};

// The message of the ConfigError that `action()` throws, or "" when it throws none.
template <class Action>
std::string config_error_of(Action&& action) {
  try {
    action();
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "";
}

inline void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

inline std::string error_case_name(const testing::TestParamInfo<ErrorCase>& info) {
  return info.param.name;
}

// Defines the parameterised test SUITE.NamesFileLineAndKey over CASES, parsing each text with
// PARSE_ERROR (std::string(std::string_view): the message of the loader's error).
#define AUVTRACK_ERROR_CASE_TESTS(SUITE, CASES, PARSE_ERROR)                            \
  class SUITE : public testing::TestWithParam<::auvtrack::test::ErrorCase> {};          \
  TEST_P(SUITE, NamesFileLineAndKey) {                                                  \
    const ::auvtrack::test::ErrorCase& c = GetParam();                                  \
    EXPECT_THAT(PARSE_ERROR(c.toml),                                                    \
                testing::AllOf(testing::StartsWith(c.where), testing::HasSubstr(c.key), \
                               testing::HasSubstr(c.message)));                         \
  }                                                                                     \
  INSTANTIATE_TEST_SUITE_P(Cases, SUITE, testing::ValuesIn(CASES),                      \
                           ::auvtrack::test::error_case_name)

}  // namespace auvtrack::test
