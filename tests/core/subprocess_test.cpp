#include "core/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

namespace auvtrack {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Whether `pid` has ended: gone, or a zombie its new parent has not reaped yet.
bool has_ended(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  const std::size_t close = line.rfind(')');
  return close == std::string::npos || close + 2 >= line.size() || line[close + 2] == 'Z' ||
         line[close + 2] == 'X';
}

TEST(ChildProcessTest, RunsWithItsOutputInTheLog) {
  const fs::path dir = fresh_dir("auvtrack_child_log");
  ChildProcess child =
      ChildProcess::start({"sh", "-c", "echo out; echo err >&2; exit 3"}, dir / "log");
  EXPECT_EQ(child.wait(), 3);
  std::ifstream log(dir / "log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "out\nerr\n");
}

TEST(ChildProcessTest, AMissingProgramIsNamed) {
  const fs::path dir = fresh_dir("auvtrack_child_missing");
  try {
    ChildProcess::start({"auvtrack-no-such-program"}, dir / "log");
    ADD_FAILURE() << "a missing program started";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start 'auvtrack-no-such-program'"),
              std::string::npos)
        << e.what();
  }
}

// A parent killed with SIGKILL runs no cleanup; the kernel must still end its child.
TEST(ChildProcessTest, DiesWithItsParent) {
  const fs::path dir = fresh_dir("auvtrack_child_orphan");
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t parent = ::fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    ::close(pipe_fds[0]);
    ChildProcess child = ChildProcess::start({"sleep", "60"}, dir / "log");
    const pid_t pid = child.pid();
    if (::write(pipe_fds[1], &pid, sizeof pid) != sizeof pid) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  pid_t grandchild = -1;
  ASSERT_EQ(::read(pipe_fds[0], &grandchild, sizeof grandchild),
            static_cast<ssize_t>(sizeof grandchild));
  ::close(pipe_fds[0]);
  ASSERT_FALSE(has_ended(grandchild));
  ::kill(parent, SIGKILL);
  ::waitpid(parent, nullptr, 0);
  // A correctness wait, not a timing: the signal is immediate, the bound only ends the test.
  bool ended = false;
  for (int k = 0; k < 100 && !ended; ++k) {
    ended = has_ended(grandchild);
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(ended) << "the child outlived its SIGKILLed parent";
  if (!ended) ::kill(grandchild, SIGKILL);
}

}  // namespace
}  // namespace auvtrack
