#include "rl/episode_log.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "rl/checkpoint.h"

namespace auvtrack::rl {

namespace {
constexpr const char* kStatColumns[] = {"alpha", "critic_loss", "actor_loss", "q_mean", "entropy"};
}  // namespace

EpisodeLog::EpisodeLog(std::filesystem::path metrics_path, int num_envs, int num_agents)
    : path_(std::move(metrics_path)), num_agents_(num_agents), sums_(num_envs) {}

EpisodeLog::~EpisodeLog() {
  if (fd_ >= 0) ::close(fd_);
}

std::string EpisodeLog::header() const {
  std::ostringstream header;
  header << "episode,env_steps,updates,return,r_approach,r_follow,r_collision,r_formation";
  for (int i = 0; i < num_agents_; ++i) header << ",success_auv" << i;
  header << ",system_success,collisions,formation_error,left_arena";
  for (const char* name : kStatColumns) header << "," << name;
  header << ",steps_per_s,wall_s";
  return header.str();
}

void EpisodeLog::write_header() const { write_run_file(path_, header() + "\n"); }

void EpisodeLog::open(std::int64_t env_steps, double wall_s) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) {
    throw RunFileError(
        fmt::format("cannot append to '{}': {}", path_.string(), std::strerror(errno)));
  }
  steps_at_last_row_ = env_steps;
  wall_at_last_row_ = wall_s;
}

void EpisodeLog::check_resumable(int episodes) const {
  std::ifstream in(path_);
  if (!in) {
    throw std::runtime_error(fmt::format(
        "'{}' is missing: the rows of the run's first {} episodes cannot be rebuilt; restore the "
        "file to resume, or start a new run",
        path_.string(), episodes));
  }
  std::string line;
  if (!std::getline(in, line) || line != header()) {
    throw std::runtime_error(fmt::format(
        "'{}' does not start with the metrics header of this run ({}...): restore the file to "
        "resume, or start a new run",
        path_.string(), header().substr(0, 40)));
  }
  int rows = 0;
  while (rows < episodes && std::getline(in, line)) ++rows;
  if (rows < episodes) {
    throw std::runtime_error(fmt::format(
        "'{}' holds {} episode rows but the checkpoint covers {}: restore the file to resume, "
        "or start a new run",
        path_.string(), rows, episodes));
  }
}

void EpisodeLog::keep_rows(int episodes) const {
  std::ifstream in(path_);
  std::string line, kept;
  for (int k = 0; k <= episodes && std::getline(in, line); ++k) kept += line + "\n";
  write_run_file(path_, kept);
}

void EpisodeLog::add_step(const OwnedVectorEnvBuffers& b) {
  for (std::size_t k = 0; k < sums_.size(); ++k) {
    sums_[k].return_sum += b.rewards[k * num_agents_];
    for (int t = 0; t < kNumRewardTerms; ++t) {
      sums_[k].terms[t] += b.reward_terms[k * kNumRewardTerms + t];
    }
  }
}

void EpisodeLog::finish(int k, const EpisodeMetrics& m, int episode, std::int64_t env_steps,
                        std::int64_t updates, const UpdateStats& stats, double wall_s) {
  Sums& e = sums_[k];
  const double rate = (env_steps - steps_at_last_row_) / std::max(1e-9, wall_s - wall_at_last_row_);
  steps_at_last_row_ = env_steps;
  wall_at_last_row_ = wall_s;
  int collisions = 0;
  for (int c : m.collisions) collisions += c;
  std::string row = fmt::format("{},{},{},{},{},{},{},{}", episode, env_steps, updates,
                                e.return_sum, e.terms[0], e.terms[1], e.terms[2], e.terms[3]);
  for (double s : m.per_auv_success) row += fmt::format(",{}", s);
  row +=
      fmt::format(",{},{},{},{}", m.system_success, collisions,
                  std::isfinite(m.formation_error_m) ? fmt::format("{}", m.formation_error_m) : "",
                  m.left_arena ? 1 : 0);
  for (const char* name : kStatColumns) {
    const auto it = stats.find(name);
    row += it == stats.end() ? "," : fmt::format(",{}", it->second);
  }
  row += fmt::format(",{:.1f},{:.2f}\n", rate, wall_s);
  append(row);
  e = Sums{};

  double success = 0.0;
  for (double s : m.per_auv_success) success += s / m.per_auv_success.size();
  recent_success_ = have_recent_ ? 0.9 * recent_success_ + 0.1 * success : success;
  have_recent_ = true;
}

void EpisodeLog::append(const std::string& row) {
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  const char* p = row.data();
  for (std::size_t left = row.size(); left > 0;) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      if (before >= 0 && ::ftruncate(fd_, before) != 0) {
        // The partial row stays; a resume keeps only the rows its checkpoint covers.
      }
      throw RunFileError(
          fmt::format("cannot write '{}': {}", path_.string(), std::strerror(error)));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

std::string EpisodeLog::status(std::int64_t env_steps, double wall_s) const {
  return fmt::format("{:.0f} steps/s | success(ema) {:.2f}",
                     (env_steps - steps_at_last_row_) / std::max(1e-9, wall_s - wall_at_last_row_),
                     recent_success_);
}

}  // namespace auvtrack::rl
