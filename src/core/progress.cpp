#include "core/progress.h"

#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>

namespace auvtrack {

ProgressReporter::ProgressReporter(std::string label, std::int64_t total, bool force_plain)
    : label_(std::move(label)),
      total_(total),
      interactive_(!force_plain && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_ - std::chrono::hours(1)) {}

ProgressReporter::~ProgressReporter() {
  if (interactive_ && !finished_ && !last_line_.empty()) fmt::print(stderr, "\n");
}

std::string ProgressReporter::format_duration(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e7) return "?";
  const auto s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

void ProgressReporter::update(std::int64_t done, const std::string& status) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string eta = "?";
  if (total_ > 0 && done > 0) eta = format_duration(elapsed * (total_ - done) / done);
  if (interactive_) {
    const int width = 24;
    const int filled =
        total_ > 0 ? static_cast<int>(width * std::min<double>(1.0, 1.0 * done / total_)) : 0;
    last_line_ = fmt::format("\r[{}{}] {} {}/{} | {} | ETA {}\x1b[K", std::string(filled, '#'),
                             std::string(width - filled, '.'), label_, done,
                             total_ > 0 ? std::to_string(total_) : "?", status, eta);
    fmt::print(stderr, "{}", last_line_);
    std::fflush(stderr);
    return;
  }
  last_line_ =
      fmt::format("{} {}/{} | {} | elapsed {} | ETA {}", label_, done,
                  total_ > 0 ? std::to_string(total_) : "?", status, format_duration(elapsed), eta);
  if (std::chrono::duration<double>(now - last_print_).count() >= plain_interval_s_) {
    fmt::print(stderr, "{}\n", last_line_);
    last_print_ = now;
    last_line_.clear();
  }
}

void ProgressReporter::note(const std::string& message) {
  if (interactive_) {
    // Over the bar, which the next update() draws again below the note.
    fmt::print(stderr, "\r{}\x1b[K\n{}", message, last_line_);
  } else {
    fmt::print(stderr, "{}\n", message);
  }
  std::fflush(stderr);
}

void ProgressReporter::finish(const std::string& message) {
  if (interactive_) {
    fmt::print(stderr, "\n{}\n", message);
  } else {
    if (!last_line_.empty()) fmt::print(stderr, "{}\n", last_line_);
    fmt::print(stderr, "{}\n", message);
  }
  finished_ = true;
}

}  // namespace auvtrack
