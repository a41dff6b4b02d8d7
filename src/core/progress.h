// Progress of long work: a redrawn bar with rate and ETA on a terminal, plain lines
// otherwise (logs, CI). Writes to stderr so that stdout stays machine-readable.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace auvtrack {

class ProgressReporter {
 public:
  // total: units of work expected (0 = unknown); label: what a unit is ("episode").
  ProgressReporter(std::string label, std::int64_t total, bool force_plain = false);
  ~ProgressReporter();

  // Reports `done` units finished, with a free-form status appended. Lines are throttled
  // to one per `plain_interval_s` in plain mode (the last update is always printed by finish()).
  void update(std::int64_t done, const std::string& status);
  void finish(const std::string& message);
  // A line of its own (an event worth keeping in a log), printed at once above the bar.
  void note(const std::string& message);
  bool interactive() const { return interactive_; }

  // "1h02m", "4m05s", "12s"
  static std::string format_duration(double seconds);

 private:
  std::string label_;
  std::int64_t total_;
  bool interactive_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  std::string last_line_;
  double plain_interval_s_ = 10.0;
};

}  // namespace auvtrack
