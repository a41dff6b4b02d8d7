#include "rl/episode_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"

namespace auvtrack::rl {

namespace {
constexpr const char* kStatColumns[] = {"alpha", "critic_loss", "actor_loss", "q_mean", "entropy"};
}  // namespace

EpisodeLog::EpisodeLog(std::filesystem::path metrics_path, int num_envs, int num_agents)
    : path_(std::move(metrics_path)), num_agents_(num_agents), sums_(num_envs) {}

void EpisodeLog::write_header() const {
  std::ostringstream header;
  header << "episode,env_steps,updates,return,r_approach,r_follow,r_collision,r_formation";
  for (int i = 0; i < num_agents_; ++i) header << ",success_auv" << i;
  header << ",system_success,collisions,formation_error,left_arena";
  for (const char* name : kStatColumns) header << "," << name;
  header << ",steps_per_s,wall_s\n";
  write_file_atomically(path_, header.str());
}

void EpisodeLog::open(std::int64_t env_steps, double wall_s) {
  out_.open(path_, std::ios::app);
  if (!out_) throw std::runtime_error(fmt::format("cannot append to '{}'", path_.string()));
  steps_at_last_row_ = env_steps;
  wall_at_last_row_ = wall_s;
}

void EpisodeLog::keep_rows(int episodes) const {
  std::ifstream in(path_);
  std::string line, kept;
  for (int k = 0; k <= episodes && std::getline(in, line); ++k) kept += line + "\n";
  write_file_atomically(path_, kept);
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
  out_ << row;
  out_.flush();
  e = Sums{};

  double success = 0.0;
  for (double s : m.per_auv_success) success += s / m.per_auv_success.size();
  recent_success_ = have_recent_ ? 0.9 * recent_success_ + 0.1 * success : success;
  have_recent_ = true;
}

std::string EpisodeLog::status(std::int64_t env_steps, double wall_s) const {
  return fmt::format("steps {} | {:.0f} steps/s | success(ema) {:.2f}", env_steps,
                     (env_steps - steps_at_last_row_) / std::max(1e-9, wall_s - wall_at_last_row_),
                     recent_success_);
}

}  // namespace auvtrack::rl
