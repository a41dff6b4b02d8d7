// An output file that appears only when complete: written to a temporary name beside the
// target and renamed over it by commit(). Destroyed without commit(), it leaves nothing.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace auvtrack {

class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(const std::filesystem::path& path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  std::ostream& stream() { return out_; }
  void commit();  // throws std::runtime_error if writing or renaming failed

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes `contents` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

}  // namespace auvtrack
