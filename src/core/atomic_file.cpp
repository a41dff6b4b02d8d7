#include "core/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace auvtrack {

namespace {

// The registry of live temporary files, read by the signal handler: a fixed array of path
// buffers, each guarded by a lock-free state word (a handler may neither allocate nor lock).
// A path longer than a buffer, or a 65th live file, is not registered: it is still removed on
// every error, only not on a signal.
constexpr int kRegistrySlots = 64;
constexpr std::size_t kRegistryPathBytes = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };
static_assert(std::atomic<int>::is_always_lock_free);

struct RegistrySlot {
  std::atomic<int> state{kFree};
  char path[kRegistryPathBytes];
};
RegistrySlot g_registry[kRegistrySlots];

int register_temp_file(const std::string& path) {
  if (path.size() + 1 > kRegistryPathBytes) return -1;
  for (int k = 0; k < kRegistrySlots; ++k) {
    int expected = kFree;
    if (g_registry[k].state.compare_exchange_strong(expected, kFilling,
                                                    std::memory_order_acq_rel)) {
      std::memcpy(g_registry[k].path, path.c_str(), path.size() + 1);
      g_registry[k].state.store(kLive, std::memory_order_release);
      return k;
    }
  }
  return -1;
}

void unregister_temp_file(int slot) {
  if (slot >= 0) g_registry[slot].state.store(kFree, std::memory_order_release);
}

// Removes the registered temporary files, then dies of the signal as it would have without
// this handler: the default disposition is restored and the signal raised again (it is
// blocked while the handler runs and is delivered on return).
extern "C" void remove_temp_files_and_reraise(int signal_number) {
  const int saved_errno = errno;
  for (RegistrySlot& slot : g_registry) {
    if (slot.state.load(std::memory_order_acquire) == kLive) ::unlink(slot.path);
  }
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  sigemptyset(&default_action.sa_mask);
  ::sigaction(signal_number, &default_action, nullptr);
  ::raise(signal_number);
  errno = saved_errno;
}

// Checked at every temporary file and installed only over the default disposition: a
// handler the program installed earlier (the trainer's stop request) is kept.
void install_cleanup_handlers() {
  for (int signal_number : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    if (::sigaction(signal_number, nullptr, &old) != 0) continue;
    if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction action {};
    action.sa_handler = remove_temp_files_and_reraise;
    sigemptyset(&action.sa_mask);
    ::sigaction(signal_number, &action, nullptr);
  }
}

const char* file_kind(mode_t mode) {
  if (S_ISLNK(mode)) return "symbolic link";
  if (S_ISCHR(mode)) return "character device";
  if (S_ISBLK(mode)) return "block device";
  if (S_ISFIFO(mode)) return "FIFO";
  if (S_ISSOCK(mode)) return "socket";
  if (S_ISDIR(mode)) return "directory";
  return "special file";
}

std::atomic<unsigned> g_temp_counter{0};

}  // namespace

void refuse_unless_regular_or_absent(const std::filesystem::path& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) return;
    throw std::runtime_error(
        fmt::format("cannot write '{}': {}", path.string(), std::strerror(errno)));
  }
  if (S_ISREG(info.st_mode)) return;
  throw std::runtime_error(fmt::format("{}: is a {}, not a regular file: refusing to replace it",
                                       path.string(), file_kind(info.st_mode)));
}

int live_temp_file_count() {
  int count = 0;
  for (const RegistrySlot& slot : g_registry) {
    count += slot.state.load(std::memory_order_acquire) == kLive ? 1 : 0;
  }
  return count;
}

AtomicOutputFile::AtomicOutputFile(const std::filesystem::path& path) : path_(path) {
  if (path.empty()) throw std::runtime_error("output path is empty");
  const std::filesystem::path parent = path.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw std::runtime_error(fmt::format("cannot write '{}': directory '{}' does not exist",
                                         path.string(), parent.string()));
  }
  refuse_unless_regular_or_absent(path);
  install_cleanup_handlers();
  // A fresh name per file (pid and counter) created exclusively: never an existing file or a
  // link planted under the temporary name.
  for (int attempt = 0;; ++attempt) {
    temp_path_ = path.string() + fmt::format(".tmp-{}-{}", static_cast<long>(::getpid()),
                                             g_temp_counter.fetch_add(1));
    registry_slot_ = register_temp_file(temp_path_.string());
    const int fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      break;
    }
    const int error = errno;
    unregister_temp_file(registry_slot_);
    registry_slot_ = -1;
    if (error != EEXIST || attempt >= 100) {
      throw std::runtime_error(
          fmt::format("cannot write '{}': {}", path.string(), std::strerror(error)));
    }
  }
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    const int error = errno;
    discard();
    throw std::runtime_error(
        fmt::format("cannot write '{}': {}", path.string(), std::strerror(error)));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) discard();
}

void AtomicOutputFile::discard() {
  if (out_.is_open()) out_.close();
  ::unlink(temp_path_.c_str());
  unregister_temp_file(registry_slot_);
  registry_slot_ = -1;
}

void AtomicOutputFile::write(const void* data, std::size_t size) {
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out_ && write_errno_ == 0) write_errno_ = errno;
}

void AtomicOutputFile::commit() {
  if (committed_) return;
  errno = 0;
  out_.flush();
  const bool written = static_cast<bool>(out_);
  if (!written && write_errno_ == 0) write_errno_ = errno;
  out_.close();
  if (!written || out_.fail()) {
    discard();
    throw std::runtime_error(write_errno_ != 0
                                 ? fmt::format("error while writing '{}': {}", path_.string(),
                                               std::strerror(write_errno_))
                                 : fmt::format("error while writing '{}'", path_.string()));
  }
  // The data reach the disk before the name does: a crash leaves the old file or the new one.
  const int fd = ::open(temp_path_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    discard();
    throw std::runtime_error(
        fmt::format("error while writing '{}': {}", path_.string(), std::strerror(error)));
  }
  ::close(fd);
  try {
    // Again right before the rename: the path may have been replaced since it was opened.
    refuse_unless_regular_or_absent(path_);
  } catch (...) {
    discard();
    throw;
  }
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    discard();
    throw std::runtime_error(
        fmt::format("cannot move output into '{}': {}", path_.string(), std::strerror(error)));
  }
  unregister_temp_file(registry_slot_);
  registry_slot_ = -1;
  committed_ = true;
  // The rename itself is made durable by syncing the directory (best effort: some file
  // systems refuse to sync a directory).
  const std::filesystem::path parent = path_.parent_path();
  const int dir = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::string& contents) {
  AtomicOutputFile file(path);
  file.stream() << contents;
  file.commit();
}

}  // namespace auvtrack
