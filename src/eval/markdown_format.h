// How the experiment reports (reproduce, suite, sweep) write numbers into Markdown: one
// formatter for a number and one for "mean [lo, hi]", so every table reads the same.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace auvtrack {

// The number with `digits` decimals, or "–" for null (no value: e.g. no episode reached it).
std::string fixed_or_dash(const nlohmann::json& value, int digits);
// "mean [lo, hi]" of a summary {"mean": x, "ci95": [lo, hi]}, each as fixed_or_dash.
std::string with_ci(const nlohmann::json& summary, int digits);

}  // namespace auvtrack
