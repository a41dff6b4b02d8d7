// The suite's tasks, each declared once: a scenario preset (scenarios/<name>.toml) and what makes
// it hard. `auvtrack suite`'s default task list, `auvtrack scenarios`' suite column and
// docs/reference/registry.md derive from kSuiteTasks; tests check that each names a preset. A task
// is one new scenarios/<name>.toml (usually `base = "paper"` plus its differences) and one row
// here (docs/development.md#adding-a-learner-a-policy-or-a-task).
#pragma once

#include <string_view>

namespace auvtrack {

struct TaskSpec {
  std::string_view name;  // the preset
  std::string_view challenge;
};

// `paper` first: the paper's own task.
inline constexpr TaskSpec kSuiteTasks[] = {
    {"paper", "the paper's task: weak vortices, one obstacle"},
    {"strong-currents", "Fig. 2's vortices, stronger than the AUVs near their cores"},
    {"drifting-vortices", "vortices of about the AUV speed drifting across the target's path"},
    {"evasive-target", "a target that flees the nearest AUV at 40% of the AUV speed"},
    {"five-auvs", "five AUVs: a tighter formation, more AUV-AUV contacts"},
    {"obstacle-field", "obstacles where the orbit sweeps, one moving across the path"},
    {"double-gyre", "the time-periodic double gyre at up to 3/4 of the AUV speed"},
    {"range-only-sonar", "the target known only through noisy sonar ranges (particle filter)"},
};

// The distribution version of a suite task: scenarios/<task>-random.toml (docs/distributions.md),
// which tests/config checks every task has.
inline constexpr std::string_view kDistributionTaskSuffix = "-random";

// Whether `name` is a suite task.
constexpr bool is_suite_task(std::string_view name) {
  for (const TaskSpec& t : kSuiteTasks) {
    if (t.name == name) return true;
  }
  return false;
}

}  // namespace auvtrack
