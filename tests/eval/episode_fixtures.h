// Hand-made evaluation results shared by the experiment and reproduce tests.
#pragma once

#include <unistd.h>

#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "../error_message.h"
#include "eval/evaluate.h"

namespace auvtrack::fixtures {

using testing_support::error_of;

inline EpisodeMetrics episode(std::vector<double> success, double system, std::vector<int> contact,
                              std::vector<int> collisions, double formation) {
  EpisodeMetrics m;
  m.num_decisions = 100;
  m.horizon = 100;
  m.per_auv_success = std::move(success);
  m.system_success = system;
  m.first_contact_step = std::move(contact);
  m.collisions = collisions;
  m.collision_steps = collisions;
  m.formation_error_m = formation;
  return m;
}

// Two episodes of two AUVs; `offset` raises AUV 0's success in episode 0 and the return of
// episode 1.
inline EvaluationResult two_episodes(double offset) {
  EvaluationResult r;
  r.episodes.push_back(episode({0.5 + offset, 0.25}, 0.75, {10, -1}, {0, 2}, 0.125));
  r.episodes.push_back(episode({1.0, 0.0}, 1.0, {30, 40}, {1, 0}, std::nan("")));
  r.returns = {-10.5, -20.0 + offset};
  return r;
}

// A fresh, empty folder under the system's temporary directory, of this process alone (ctest
// runs test cases in parallel processes, which must not share one).
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace auvtrack::fixtures
