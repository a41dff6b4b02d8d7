#include "eval/episode_replays.h"

#include <fmt/core.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

#include "core/atomic_file.h"
#include "eval/metrics_json.h"

namespace auvtrack {

namespace fs = std::filesystem;

namespace {

double mean_per_auv_success(const EpisodeMetrics& m) {
  if (m.per_auv_success.empty()) return 0.0;
  return std::accumulate(m.per_auv_success.begin(), m.per_auv_success.end(), 0.0) /
         static_cast<double>(m.per_auv_success.size());
}

}  // namespace

std::vector<ReplayEpisode> choose_replay_episodes(const EvaluationResult& result) {
  const int n = static_cast<int>(result.episodes.size());
  if (n == 0) return {};
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  const auto return_of = [&](int e) {
    return static_cast<std::size_t>(e) < result.returns.size()
               ? result.returns[static_cast<std::size_t>(e)]
               : 0.0;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const double sa = mean_per_auv_success(result.episodes[static_cast<std::size_t>(a)]);
    const double sb = mean_per_auv_success(result.episodes[static_cast<std::size_t>(b)]);
    if (sa != sb) return sa < sb;
    if (return_of(a) != return_of(b)) return return_of(a) < return_of(b);
    return a < b;
  });
  const std::pair<int, const char*> picks[] = {
      {0, "first"}, {order[static_cast<std::size_t>((n - 1) / 2)], "median"}, {order[0], "worst"}};
  std::vector<ReplayEpisode> chosen;
  for (const auto& [episode, role] : picks) {
    auto it = std::find_if(chosen.begin(), chosen.end(),
                           [e = episode](const ReplayEpisode& r) { return r.episode == e; });
    if (it == chosen.end()) {
      chosen.push_back({episode, {role}});
    } else {
      it->roles.emplace_back(role);
    }
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const ReplayEpisode& a, const ReplayEpisode& b) { return a.episode < b.episode; });
  return chosen;
}

std::string replay_file_name(int episode) { return fmt::format("episode{}.csv", episode); }

void write_replay_trajectories(const fs::path& run_dir, const Scenario& scenario, Policy& policy,
                               std::uint64_t eval_seed, const EvaluationResult& result) {
  const std::vector<ReplayEpisode> chosen = choose_replay_episodes(result);
  const fs::path dir = run_dir / kReplaysDir;
  fs::create_directories(dir);
  nlohmann::json index = {{"selection",
                           "first, median and worst evaluation episode by mean per-AUV success "
                           "(ties: lower return, then lower episode, is worse)"},
                          {"eval_seed", eval_seed},
                          {"episodes", nlohmann::json::array()}};
  for (const ReplayEpisode& r : chosen) {
    AtomicOutputFile out(dir / replay_file_name(r.episode));
    write_trajectory_header(out.stream());
    const EvaluationResult again =
        evaluate_policy(scenario, policy, 1, eval_seed, &out.stream(), r.episode);
    const EpisodeMetrics& recorded = result.episodes[static_cast<std::size_t>(r.episode)];
    if (again.episodes.at(0).per_auv_success != recorded.per_auv_success ||
        again.episodes.at(0).num_decisions != recorded.num_decisions) {
      throw std::runtime_error(
          fmt::format("{}: evaluation episode {} replayed differently from its evaluation",
                      dir.string(), r.episode));
    }
    out.commit();
    nlohmann::json entry = episode_metrics_json(recorded);
    entry["episode"] = r.episode;
    entry["roles"] = r.roles;
    entry["file"] = replay_file_name(r.episode);
    entry["return"] = static_cast<std::size_t>(r.episode) < result.returns.size()
                          ? nlohmann::json(result.returns[static_cast<std::size_t>(r.episode)])
                          : nlohmann::json(nullptr);
    index["episodes"].push_back(entry);
  }
  write_file_atomically(dir / kReplaysIndexFile, index.dump(2) + "\n");
}

}  // namespace auvtrack
