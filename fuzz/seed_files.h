// Writing the seed corpora of the fuzz targets.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace auvtrack::fuzz {

// Writes `content` as DIR/NAME (DIR created), replacing an earlier seed of that name.
inline void write_seed(const std::filesystem::path& dir, const std::string& name,
                       std::string_view content) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary | std::ios::trunc)
      .write(content.data(), static_cast<std::streamsize>(content.size()));
}

}  // namespace auvtrack::fuzz
