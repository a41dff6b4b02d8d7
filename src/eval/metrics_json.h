// JSON form of the episode metrics (env/metrics.h), shared by simulate, eval and reports.
#pragma once

#include <nlohmann/json.hpp>

#include "env/metrics.h"

namespace auvtrack {

// A finite number, or null for NaN/inf (JSON has no NaN).
nlohmann::json number_or_null(double value);
nlohmann::json episode_metrics_json(const EpisodeMetrics& metrics);

}  // namespace auvtrack
