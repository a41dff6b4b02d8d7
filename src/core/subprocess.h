// Child processes for long work that must stay isolated (one training run per process:
// LibTorch keeps global state) and for external tools such as gnuplot.
#pragma once

#include <sys/types.h>

#include <csignal>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace auvtrack {

// A started child process; argv[0] is the executable (searched on PATH when it has no '/').
class ChildProcess {
 public:
  // Starts argv with stdout and stderr appended to `log_file` and stdin from /dev/null, in
  // `working_dir` when it is not empty (a relative `log_file` is then relative to it).
  // Throws std::runtime_error naming the program when it cannot be started. The child is
  // sent `parent_death_signal` (SIGTERM unless asked otherwise) when its parent dies
  // (PR_SET_PDEATHSIG), even by SIGKILL, so that no work outlives the command that started it.
  // Linux ties this to the thread that called start(): that thread must outlive the child (wait for
  // it before the thread ends).
  static ChildProcess start(const std::vector<std::string>& argv,
                            const std::filesystem::path& log_file,
                            const std::filesystem::path& working_dir = {},
                            int parent_death_signal = SIGTERM);
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // a child still running is sent SIGTERM and waited for

  // The exit status once the child has ended (128 + signal number if a signal ended it),
  // nullopt while it runs.
  std::optional<int> poll();
  int wait();
  void signal(int signal_number) const;
  pid_t pid() const { return pid_; }

 private:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// The absolute path of the running executable (/proc/self/exe).
std::filesystem::path current_executable();

}  // namespace auvtrack
