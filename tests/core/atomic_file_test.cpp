#include "core/atomic_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace auvtrack {
namespace {

namespace fs = std::filesystem;

// A fresh, empty folder of its own for each test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "auvtrack_atomic_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const char* name) const { return path_ / name; }

 private:
  fs::path path_;
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Names in `dir` that look like the temporary files of AtomicOutputFile.
std::vector<std::string> temp_files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) out.push_back(name);
  }
  return out;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

struct stat lstat_of(const fs::path& path) {
  struct stat info {};
  EXPECT_EQ(::lstat(path.c_str(), &info), 0) << path;
  return info;
}

// Opening and writing `path` both refuse it with a message naming the path and its kind, and
// leave it as it was (same inode, same type) with no temporary file beside it.
void expect_refused(const ScratchDir& dir, const fs::path& path, const std::string& kind) {
  const struct stat before = lstat_of(path);
  const std::string expected =
      path.string() + ": is a " + kind + ", not a regular file: refusing to replace it";
  EXPECT_EQ(error_of([&] { AtomicOutputFile file(path); }), expected);
  EXPECT_EQ(error_of([&] { write_file_atomically(path, "data\n"); }), expected);
  const struct stat after = lstat_of(path);
  EXPECT_EQ(after.st_ino, before.st_ino) << path;
  EXPECT_EQ(after.st_mode, before.st_mode) << path;
  EXPECT_EQ(after.st_rdev, before.st_rdev) << path;
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
}

TEST(AtomicOutputFileTest, RefusesACharacterDevice) {
  ScratchDir dir;
  const fs::path device = dir / "mynull";
  if (::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) {
    GTEST_SKIP() << "mknod of a character device is not permitted here (" << std::strerror(errno)
                 << ")";
  }
  expect_refused(dir, device, "character device");
}

TEST(AtomicOutputFileTest, RefusesAFifoASocketADirectoryAndASymlink) {
  ScratchDir dir;
  const fs::path fifo = dir / "myfifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0) << std::strerror(errno);
  expect_refused(dir, fifo, "FIFO");

  const fs::path socket_path = dir / "mysocket";
  const int sock = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  ASSERT_LT(socket_path.string().size(), sizeof(address.sun_path));
  std::strcpy(address.sun_path, socket_path.c_str());
  ASSERT_EQ(::bind(sock, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  expect_refused(dir, socket_path, "socket");
  ::close(sock);

  const fs::path folder = dir / "folder";
  fs::create_directory(folder);
  expect_refused(dir, folder, "directory");
  EXPECT_TRUE(fs::is_empty(folder));

  // A link is refused, not followed: neither the link nor the file it names changes.
  const fs::path target = dir / "target.txt";
  write_text(target, "kept\n");
  const fs::path link = dir / "link.txt";
  fs::create_symlink(target, link);
  expect_refused(dir, link, "symbolic link");
  EXPECT_EQ(read_text(target), "kept\n");
  EXPECT_EQ(fs::read_symlink(link), target);
  // A dangling link too.
  const fs::path dangling = dir / "dangling.txt";
  fs::create_symlink(dir / "nowhere.txt", dangling);
  expect_refused(dir, dangling, "symbolic link");
  EXPECT_FALSE(fs::exists(dir / "nowhere.txt"));
}

TEST(AtomicOutputFileTest, ReplacesARegularFileOnlyOnCommit) {
  ScratchDir dir;
  const fs::path path = dir / "out.csv";
  write_text(path, "old\n");
  const ino_t old_inode = lstat_of(path).st_ino;
  {
    AtomicOutputFile file(path);
    file.stream() << "new\n";
    EXPECT_EQ(read_text(path), "old\n");  // untouched until commit()
    EXPECT_EQ(temp_files_in(dir.path()).size(), 1u);
    EXPECT_EQ(file.temp_path().parent_path(), dir.path());  // beside it: the rename is atomic
    file.commit();
  }
  EXPECT_EQ(read_text(path), "new\n");
  EXPECT_NE(lstat_of(path).st_ino, old_inode);  // renamed over, not rewritten in place
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
  write_file_atomically(dir / "fresh.txt", "fresh\n");
  EXPECT_EQ(read_text(dir / "fresh.txt"), "fresh\n");
}

TEST(AtomicOutputFileTest, TwoOpenFilesForOnePathDoNotShareATemporaryFile) {
  ScratchDir dir;
  const fs::path path = dir / "out.txt";
  AtomicOutputFile first(path);
  AtomicOutputFile second(path);
  EXPECT_NE(first.temp_path(), second.temp_path());
  first.stream() << "first\n";
  second.stream() << "second\n";
  first.commit();
  second.commit();
  EXPECT_EQ(read_text(path), "second\n");
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
}

TEST(AtomicOutputFileTest, AnErrorBeforeCommitKeepsTheOldFileAndLeavesNoTemporaryFile) {
  ScratchDir dir;
  const fs::path path = dir / "out.txt";
  write_text(path, "old\n");
  const int live = live_temp_file_count();
  // The writer throws half way: the destructor discards the file.
  EXPECT_THROW(
      {
        AtomicOutputFile file(path);
        EXPECT_EQ(live_temp_file_count(), live + 1);
        file.stream() << "half";
        throw std::runtime_error("writer failed");
      },
      std::runtime_error);
  EXPECT_EQ(read_text(path), "old\n");
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
  EXPECT_EQ(live_temp_file_count(), live);
  // A stream error: commit() refuses and removes the temporary file.
  {
    AtomicOutputFile file(path);
    file.stream() << "half";
    file.stream().setstate(std::ios::badbit);
    EXPECT_EQ(error_of([&] { file.commit(); }), "error while writing '" + path.string() + "'");
    EXPECT_TRUE(temp_files_in(dir.path()).empty());
  }
  EXPECT_EQ(read_text(path), "old\n");
  EXPECT_EQ(live_temp_file_count(), live);
}

TEST(AtomicOutputFileTest, ThePathIsCheckedAgainRightBeforeTheRename) {
  ScratchDir dir;
  const fs::path path = dir / "out.txt";
  const fs::path target = dir / "target.txt";
  write_text(target, "kept\n");
  {
    AtomicOutputFile file(path);
    file.stream() << "new\n";
    fs::create_symlink(target, path);  // appears while the file is being written
    EXPECT_EQ(error_of([&] { file.commit(); }),
              path.string() + ": is a symbolic link, not a regular file: refusing to replace it");
  }
  EXPECT_TRUE(fs::is_symlink(path));
  EXPECT_EQ(read_text(target), "kept\n");
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
  fs::remove(path);
  {
    AtomicOutputFile file(path);
    file.stream() << "new\n";
    ASSERT_EQ(::mkfifo(path.c_str(), 0666), 0);
    EXPECT_NE(error_of([&] { file.commit(); }).find("is a FIFO"), std::string::npos);
  }
  EXPECT_EQ(lstat_of(path).st_mode & S_IFMT, static_cast<mode_t>(S_IFIFO));
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
}

TEST(AtomicOutputFileTest, AFullDiskKeepsTheOldFileAndLeavesNoTemporaryFile) {
  ScratchDir dir;
  const fs::path mount_point = dir / "small";
  fs::create_directory(mount_point);
  if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "mounting a tmpfs is not permitted here (" << std::strerror(errno) << ")";
  }
  const fs::path path = mount_point / "out.txt";
  write_text(path, "old\n");
  const std::string error = error_of([&] {
    AtomicOutputFile file(path);
    const std::string block(4096, 'x');
    for (int k = 0; k < 64; ++k) file.stream() << block;  // 256 KiB into 64 KiB
    file.commit();
  });
  EXPECT_NE(error.find("error while writing '" + path.string() + "'"), std::string::npos) << error;
  EXPECT_EQ(read_text(path), "old\n");
  EXPECT_TRUE(temp_files_in(mount_point).empty());
  ::umount2(mount_point.c_str(), MNT_DETACH);
}

// Runs `child` in a forked process that reports readiness through a pipe, waits for it, sends
// SIGTERM and returns the wait status.
int terminate_child_when_ready(const std::function<void(int ready_fd)>& child) {
  int ready[2];
  if (::pipe(ready) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::close(ready[0]);
    child(ready[1]);
    ::_exit(3);  // the child was meant to die of the signal or exit by itself
  }
  ::close(ready[1]);
  char byte = 0;
  const bool got_ready = ::read(ready[0], &byte, 1) == 1;
  ::close(ready[0]);
  if (got_ready) ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!got_ready) throw std::runtime_error("the child did not get ready");
  return status;
}

TEST(AtomicOutputFileTest, SigtermRemovesTheTemporaryFilesOfAnOpenOutput) {
  ScratchDir dir;
  const fs::path path = dir / "out.txt";
  write_text(path, "old\n");
  const int status = terminate_child_when_ready([&](int ready_fd) {
    ::signal(SIGTERM, SIG_DFL);  // as a program starts
    AtomicOutputFile file(path);
    AtomicOutputFile other(dir / "other.txt");
    file.stream() << "partial" << std::flush;
    if (::write(ready_fd, "r", 1) != 1) ::_exit(4);
    for (;;) ::pause();
  });
  ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);  // re-raised: it still dies of the signal
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
  EXPECT_EQ(read_text(path), "old\n");
  EXPECT_FALSE(fs::exists(dir / "other.txt"));
}

std::atomic<bool> g_child_stop_requested{false};
extern "C" void request_child_stop(int) { g_child_stop_requested.store(true); }

TEST(AtomicOutputFileTest, AStopHandlerInstalledEarlierIsKeptAndTheWriteFinishes) {
  ScratchDir dir;
  const fs::path path = dir / "out.txt";
  const int status = terminate_child_when_ready([&](int ready_fd) {
    ::signal(SIGTERM, request_child_stop);  // the program's own handler, as the trainer's
    AtomicOutputFile file(path);
    file.stream() << "complete\n";
    if (::write(ready_fd, "r", 1) != 1) ::_exit(4);
    while (!g_child_stop_requested.load()) ::usleep(1000);
    file.commit();
    ::_exit(0);
  });
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(read_text(path), "complete\n");
  EXPECT_TRUE(temp_files_in(dir.path()).empty());
}

}  // namespace
}  // namespace auvtrack
