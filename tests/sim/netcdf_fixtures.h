// NetCDF files for the gridded-current tests, made by ncgen (netcdf-bin) from CDL text in a
// temporary folder of the test.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "config/scenario_loader.h"
#include "core/subprocess.h"

namespace auvtrack::test {

// The repository's root: AUVTRACK_SOURCE_DIR, or the first folder above the test executable
// (the build folder lies inside the checkout) that holds this library's sources.
inline std::filesystem::path repository_root() {
  if (const char* dir = std::getenv("AUVTRACK_SOURCE_DIR")) return dir;
  std::error_code error;
  std::filesystem::path dir = std::filesystem::read_symlink("/proc/self/exe", error).parent_path();
  for (; !dir.empty() && dir != dir.root_path(); dir = dir.parent_path()) {
    if (std::filesystem::exists(dir / "src" / "sim" / "gridded_current.cpp")) return dir;
  }
  return {};
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The ConfigError message of `action()`, or "" when it throws none.
template <class Action>
std::string config_error_message(Action&& action) {
  try {
    action();
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "";
}

// A fresh folder per test, removed afterwards.
class NetcdfFiles : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) /
           (std::string("auvtrack_nc_") +
            testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "_" +
            testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes `cdl` to NAME.cdl and runs `ncgen -o NAME.nc`; returns the .nc path.
  std::filesystem::path ncgen(std::string_view name, std::string_view cdl) {
    const std::filesystem::path source = dir_ / (std::string(name) + ".cdl");
    const std::filesystem::path out = dir_ / (std::string(name) + ".nc");
    std::ofstream(source) << cdl;
    const int status =
        ChildProcess::start({"ncgen", "-o", out.string(), source.string()}, dir_ / "ncgen.log")
            .wait();
    EXPECT_EQ(status, 0) << read_text(dir_ / "ncgen.log");
    return out;
  }

  // Writes a scenario file into the folder and loads it (relative files resolve there).
  Scenario load(std::string_view toml, std::string_view name = "scenario.toml") {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << toml;
    return load_scenario(path.string());
  }

  // The ConfigError message of loading `toml`, or "" when it loads.
  std::string load_error(std::string_view toml) {
    try {
      load(toml);
    } catch (const ConfigError& error) {
      return error.what();
    }
    return "";
  }

  std::filesystem::path dir_;
};

}  // namespace auvtrack::test
