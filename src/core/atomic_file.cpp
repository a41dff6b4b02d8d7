#include "core/atomic_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace auvtrack {

AtomicOutputFile::AtomicOutputFile(const std::filesystem::path& path)
    : path_(path),
      temp_path_(path.string() + fmt::format(".tmp-{}", static_cast<long>(::getpid()))) {
  if (path.empty()) throw std::runtime_error("output path is empty");
  const std::filesystem::path parent = path.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw std::runtime_error(fmt::format("cannot write '{}': directory '{}' does not exist",
                                         path.string(), parent.string()));
  }
  if (std::filesystem::is_directory(path)) {
    throw std::runtime_error(fmt::format("cannot write '{}': it is a directory", path.string()));
  }
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    throw std::runtime_error(
        fmt::format("cannot write '{}': {}", path.string(), std::strerror(errno)));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) {
    out_.close();
    std::error_code ignored;
    std::filesystem::remove(temp_path_, ignored);
  }
}

void AtomicOutputFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw std::runtime_error(fmt::format("error while writing '{}'", path_.string()));
  std::error_code error;
  std::filesystem::rename(temp_path_, path_, error);
  if (error) {
    throw std::runtime_error(
        fmt::format("cannot move output into '{}': {}", path_.string(), error.message()));
  }
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& contents) {
  AtomicOutputFile file(path);
  file.stream() << contents;
  file.commit();
}

}  // namespace auvtrack
