// What the fuzz targets share: a private temporary folder for inputs that an API reads from a
// path.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace auvtrack::fuzz {

// A folder of this process's own under $TMPDIR (or /tmp), made on first use and reused for every
// input; libFuzzer's -jobs/-fork children each get theirs.
inline const std::filesystem::path& private_temp_dir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/auvtrack-fuzz-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    return std::filesystem::path(pattern);
  }();
  return dir;
}

}  // namespace auvtrack::fuzz
