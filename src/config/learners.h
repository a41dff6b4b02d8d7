// The learners, each declared once: its name as every input and output spells it, its family,
// its actor, its `quick` budget and a one-line help. The CLI's choices and help, the experiment
// commands' lists, `auvtrack train --algo`, the training config's `algorithm` key and
// docs/reference/registry.md all derive from kLearners. A learner is one file in rl/ (its
// update, CleanRL style), one value of Algorithm, one row here and one line of rl/learners.cpp
// (its factory); docs/development.md#adding-a-learner-a-policy-or-a-task.
#pragma once

#include <cstdint>
#include <string_view>

namespace auvtrack {

enum class Algorithm { kMasac, kMaddpg, kMatd3, kMappo };

enum class LearnerFamily {
  kOffPolicy,  // replay buffer, updates at the update-to-data ratio
  kOnPolicy,   // rollouts, clipped-surrogate epochs
};

struct LearnerSpec {
  std::string_view name;
  Algorithm algorithm;
  LearnerFamily family;
  bool deterministic_actor;  // a deterministic actor with exploration noise (else a squashed
                             // Gaussian)
  // Env decisions of one run under `--budget quick` (docs/reproduce.md has the measured times).
  std::int64_t quick_budget_steps;
  std::string_view help;
};

// In the order commands list them.
inline constexpr LearnerSpec kLearners[] = {
    {"masac", Algorithm::kMasac, LearnerFamily::kOffPolicy, false, 200000,
     "multi-agent soft actor-critic, the paper's learner (rl/masac.cpp)"},
    {"maddpg", Algorithm::kMaddpg, LearnerFamily::kOffPolicy, true, 60000,
     "multi-agent DDPG (rl/maddpg.cpp); it does not converge on the suite, so a short budget"},
    {"matd3", Algorithm::kMatd3, LearnerFamily::kOffPolicy, true, 60000,
     "multi-agent TD3: twin critics, target smoothing, delayed actor (rl/matd3.cpp)"},
    {"mappo", Algorithm::kMappo, LearnerFamily::kOnPolicy, false, 200000,
     "multi-agent PPO with a centralised value (rl/mappo.cpp); cheap updates, many samples"},
};

// The row of `algorithm` (every value has one; tests/config checks it).
constexpr const LearnerSpec& learner_spec(Algorithm algorithm) {
  for (const LearnerSpec& spec : kLearners) {
    if (spec.algorithm == algorithm) return spec;
  }
  return kLearners[0];  // unreachable for a valid value
}

}  // namespace auvtrack
