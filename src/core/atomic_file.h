// An output file that appears only when complete: written to a temporary name beside the
// target, flushed to disk and renamed over it by commit(). Destroyed without commit(), it
// leaves nothing.
//
// It replaces only regular files: a path that exists as anything else (a device, FIFO,
// socket, directory or symbolic link) is refused, when the file is opened and again right
// before the rename, so that an output never turns a device into a regular file nor follows
// a link. The temporary files of a process are removed on SIGINT and SIGTERM too, by a handler
// installed when a temporary file is created and the signal has its default disposition (a
// program that installs its own stop handler earlier keeps it, finishes its write and exits
// cleanly).
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

namespace auvtrack {

class AtomicOutputFile {
 public:
  // Throws std::runtime_error naming the path when it cannot be written or replaced.
  explicit AtomicOutputFile(const std::filesystem::path& path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  std::ostream& stream() { return out_; }
  // Appends raw bytes (a producer that hands out buffers, e.g. an archive writer); the first
  // failure is kept and reported, with its cause, by commit().
  void write(const void* data, std::size_t size);
  // Throws std::runtime_error if writing, syncing or renaming failed, or if the path has
  // become something other than a regular file; the temporary file is removed then.
  void commit();

  const std::filesystem::path& temp_path() const { return temp_path_; }

 private:
  void discard();

  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  int registry_slot_ = -1;  // slot of temp_path_ in the signal-cleanup registry; -1 = none
  int write_errno_ = 0;     // the cause of the first failed write (0: none or unknown)
  bool committed_ = false;
};

// Writes `contents` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

// Throws std::runtime_error "<path>: is a <kind>, not a regular file: refusing to replace it"
// when `path` exists and is not a regular file (a symbolic link is not followed); does nothing
// when it is a regular file or does not exist.
void refuse_unless_regular_or_absent(const std::filesystem::path& path);

// Temporary files currently registered for removal on SIGINT/SIGTERM (for tests).
int live_temp_file_count();

}  // namespace auvtrack
