#include "eval/metrics_json.h"

#include <cmath>

namespace auvtrack {

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json episode_metrics_json(const EpisodeMetrics& m) {
  nlohmann::json first_contact = nlohmann::json::array();
  for (int step : m.first_contact_step) {
    first_contact.push_back(step > 0 ? nlohmann::json(step) : nlohmann::json(nullptr));
  }
  return {{"per_auv_success", m.per_auv_success},
          {"system_success", m.system_success},
          {"collisions", m.collisions},
          {"collision_steps", m.collision_steps},
          {"first_contact_step", first_contact},
          {"formation_error", number_or_null(m.formation_error_m)},
          {"estimation_rmse", number_or_null(m.estimation_rmse_m)},
          {"decisions", m.num_decisions},
          {"horizon", m.horizon},
          {"left_arena", m.left_arena}};
}

}  // namespace auvtrack
