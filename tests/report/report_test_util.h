// Shared by the report tests: a scratch folder, a scoped environment variable, error text and
// stand-ins for gnuplot (so that scripts and data files are checked without it, and quickly).
#pragma once

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "../error_message.h"
#include "report/gnuplot.h"

namespace auvtrack::report::testing {

namespace fs = std::filesystem;

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

using testing_support::error_of;

inline void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The data rows of a gnuplot data file: lines that are neither empty nor comments.
inline std::vector<std::string> data_rows(const fs::path& path) {
  std::vector<std::string> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') rows.push_back(line);
  }
  return rows;
}

inline std::vector<std::string> file_names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              fmt::format("auvtrack-report-{}-{}", name, static_cast<long>(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

// Sets (or, with nullopt, unsets) an environment variable for the scope.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::optional<std::string>& value) : name_(std::move(name)) {
    if (const char* old = std::getenv(name_.c_str())) old_ = old;
    if (value) {
      ::setenv(name_.c_str(), value->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

inline fs::path write_script(const fs::path& path, const std::string& text) {
  write_text(path, text);
  ::chmod(path.c_str(), 0755);
  return path;
}

// Writes "fake" into every `set output '...'` file of the script (the last argument).
inline fs::path write_fake_gnuplot(const fs::path& dir) {
  return write_script(dir / "fake-gnuplot",
                      "#!/bin/sh\n"
                      "for last; do :; done\n"
                      "d=$(dirname \"$last\")\n"
                      "grep -o \"set output '[^']*'\" \"$last\" | sed \"s/^set output '//; "
                      "s/'\\$//\" | while read -r f; do echo fake > \"$d/$f\"; done\n");
}

inline fs::path write_failing_gnuplot(const fs::path& dir) {
  return write_script(dir / "failing-gnuplot",
                      "#!/bin/sh\necho '\"F.gp\" line 3: boom' >&2\nexit 1\n");
}

// True when a real gnuplot is on PATH (AUVTRACK_GNUPLOT unset).
inline bool real_gnuplot_available() {
  ScopedEnv no_override("AUVTRACK_GNUPLOT", std::nullopt);
  try {
    find_gnuplot();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace auvtrack::report::testing
