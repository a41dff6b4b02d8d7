// The evaluation episodes a report replays (report.html, docs/report.md): of every evaluated
// policy, the first, the median and the worst evaluation episode, ranked by the mean per-AUV
// success (ties: the lower return, then the lower episode number, counts as worse). Each is
// simulated again (evaluation episode k is the same whichever call runs it, eval/evaluate.h)
// and written to RUN/replays/episode<K>.csv (the trajectory CSV of eval/evaluate.h, with its
// header), with RUN/replays/replays.json naming the episodes, their roles and their metrics.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "control/policy.h"
#include "core/run_file_names.h"
#include "eval/evaluate.h"

namespace auvtrack {

struct ReplayEpisode {
  int episode = 0;                 // 0-based evaluation episode
  std::vector<std::string> roles;  // "first", "median", "worst" (one episode may be several)
};

// The distinct episodes to replay, in episode order; empty for an empty result.
std::vector<ReplayEpisode> choose_replay_episodes(const EvaluationResult& result);

// "replays/episode<K>.csv"
std::string replay_file_name(int episode);

// Simulates the chosen episodes of `result` again with `policy` and writes RUN/replays/ (each
// file atomically, replays.json last). Throws std::runtime_error when a file cannot be written
// or an episode does not come out as `result` recorded it.
void write_replay_trajectories(const std::filesystem::path& run_dir, const Scenario& scenario,
                               Policy& policy, std::uint64_t eval_seed,
                               const EvaluationResult& result);

}  // namespace auvtrack
