// An advisory lock on DIR/.lock (flock), held for the life of the object and released by the
// kernel when the process dies, so a crashed holder never leaves a stale lock.
#pragma once

#include <filesystem>
#include <string>

namespace auvtrack {

class DirectoryLock {
 public:
  // Takes the lock without waiting. Throws std::runtime_error naming the lock file when it
  // cannot be created, or "another <holder> is working in DIR: ..." when a live process holds it.
  DirectoryLock(const std::filesystem::path& dir, const std::string& holder);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  // Whether a live process holds DIR's lock now (false when DIR or its lock file is absent).
  static bool is_held(const std::filesystem::path& dir);
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace auvtrack
