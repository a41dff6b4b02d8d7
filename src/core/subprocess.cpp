#include "core/subprocess.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace auvtrack {

namespace {
int decode_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}
}  // namespace

ChildProcess ChildProcess::start(const std::vector<std::string>& argv,
                                 const std::filesystem::path& log_file,
                                 const std::filesystem::path& working_dir,
                                 int parent_death_signal) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess: empty command");
  // Everything the child needs is prepared here: between fork and exec only async-signal-safe
  // calls are allowed (another thread may hold the allocator's lock).
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string log = log_file.string();
  const std::string cwd = working_dir.string();
  // The child reports a failed exec through this pipe; a successful exec closes it.
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) {
    throw std::runtime_error(
        fmt::format("cannot start '{}': pipe: {}", argv[0], std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(report[0]);
    ::close(report[1]);
    throw std::runtime_error(
        fmt::format("cannot start '{}': fork: {}", argv[0], std::strerror(error)));
  }
  if (pid == 0) {
    ::close(report[0]);
    // The child must not outlive its parent (a killed `reproduce` would leave its trainings
    // running): the kernel sends SIGTERM when the parent dies. A parent that died before the
    // prctl has already been replaced by another (init or a subreaper).
    if (::prctl(PR_SET_PDEATHSIG, parent_death_signal) != 0 || ::getppid() != parent) ::_exit(127);
    int error = 0;
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) {
      error = errno;
      [[maybe_unused]] const ssize_t written = ::write(report[1], &error, sizeof error);
      ::_exit(127);
    }
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (out < 0 || in < 0 || ::dup2(out, STDOUT_FILENO) < 0 || ::dup2(out, STDERR_FILENO) < 0 ||
        ::dup2(in, STDIN_FILENO) < 0) {
      error = errno;
    } else {
      ::execvp(args[0], args.data());
      error = errno;
    }
    [[maybe_unused]] const ssize_t written = ::write(report[1], &error, sizeof error);
    ::_exit(127);
  }
  ::close(report[1]);
  int child_error = 0;
  ssize_t got = 0;
  do {
    got = ::read(report[0], &child_error, sizeof child_error);
  } while (got < 0 && errno == EINTR);
  ::close(report[0]);
  ChildProcess child(pid);
  if (got == static_cast<ssize_t>(sizeof child_error)) {
    child.wait();
    throw std::runtime_error(
        fmt::format("cannot start '{}': {}", argv[0], std::strerror(child_error)));
  }
  return child;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_), status_(other.status_) {
  other.pid_ = -1;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGTERM);
      wait();
    }
    pid_ = other.pid_;
    status_ = other.status_;
    other.pid_ = -1;
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) {
    ::kill(pid_, SIGTERM);
    wait();
  }
}

std::optional<int> ChildProcess::poll() {
  if (status_ || pid_ <= 0) return status_;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) status_ = decode_status(status);
  return status_;
}

int ChildProcess::wait() {
  while (!status_ && pid_ > 0) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, 0);
    if (r == pid_) {
      status_ = decode_status(status);
    } else if (r < 0 && errno != EINTR) {
      status_ = 255;
    }
  }
  return status_.value_or(255);
}

void ChildProcess::signal(int signal_number) const {
  if (pid_ > 0 && !status_) ::kill(pid_, signal_number);
}

std::filesystem::path current_executable() {
  std::error_code error;
  const std::filesystem::path path = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot find the running executable (/proc/self/exe)");
  return path;
}

}  // namespace auvtrack
