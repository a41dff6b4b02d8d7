#include "eval/evaluate.h"

#include <cmath>

#include "config/scenario_loader.h"
#include "core/rng.h"
#include "core/statistics.h"
#include "eval/metrics_json.h"

namespace auvtrack {

nlohmann::json simulated_episode_json(const SimulatedEpisode& episode,
                                      const std::string& scenario_name,
                                      const std::string& policy_name, std::uint64_t seed) {
  nlohmann::json result = episode_metrics_json(episode.metrics);
  result["scenario"] = scenario_name;
  result["policy"] = policy_name;
  result["seed"] = seed;
  result["return_agent0"] = episode.return_agent0;
  const RewardTerms& sums = episode.reward_term_sums;
  result["reward_terms"] = {{"approach", sums.approach},
                            {"follow", sums.follow},
                            {"collision", sums.collision},
                            {"formation", sums.formation}};
  return result;
}

LoadedPolicy load_builtin_policy(const std::string& name, const std::string& scenario_argument) {
  LoadedPolicy loaded;
  loaded.scenario = load_scenario(scenario_argument);
  loaded.policy = make_builtin_policy(name, loaded.scenario);
  loaded.label = name;
  return loaded;
}

namespace {
nlohmann::json mean_ci_json(const std::vector<double>& values) {
  const MeanWithCi m = bootstrap_mean_ci(values);
  return {{"mean", number_or_null(m.mean)},
          {"ci95", {number_or_null(m.ci95.lo), number_or_null(m.ci95.hi)}}};
}
}  // namespace

nlohmann::json evaluation_summary_json(const EvaluationResult& result) {
  const int episodes = static_cast<int>(result.episodes.size());
  const int auvs = episodes > 0 ? static_cast<int>(result.episodes[0].per_auv_success.size()) : 0;
  nlohmann::json per_auv_mean = nlohmann::json::array(), per_auv_ci = nlohmann::json::array();
  nlohmann::json collisions_mean = nlohmann::json::array();
  nlohmann::json contact_mean = nlohmann::json::array();
  nlohmann::json never_contact = nlohmann::json::array();
  for (int i = 0; i < auvs; ++i) {
    std::vector<double> success, collisions, contact;
    int never = 0;
    for (const EpisodeMetrics& m : result.episodes) {
      success.push_back(m.per_auv_success[i]);
      collisions.push_back(m.collisions[i]);
      if (m.first_contact_step[i] > 0) {
        contact.push_back(m.first_contact_step[i]);
      } else {
        ++never;
      }
    }
    const MeanWithCi s = bootstrap_mean_ci(success);
    per_auv_mean.push_back(s.mean);
    per_auv_ci.push_back({s.ci95.lo, s.ci95.hi});
    collisions_mean.push_back(mean_of(collisions));
    contact_mean.push_back(number_or_null(mean_of(contact)));
    never_contact.push_back(never);
  }
  std::vector<double> system, formation, estimation, returns = result.returns;
  double total_collisions = 0.0;
  int left_arena = 0;
  for (const EpisodeMetrics& m : result.episodes) {
    system.push_back(m.system_success);
    if (std::isfinite(m.formation_error_m)) formation.push_back(m.formation_error_m);
    if (std::isfinite(m.estimation_rmse_m)) estimation.push_back(m.estimation_rmse_m);
    for (int c : m.collisions) total_collisions += c;
    left_arena += m.left_arena ? 1 : 0;
  }
  return {
      {"episodes", episodes},
      {"per_auv_success", {{"mean", per_auv_mean}, {"ci95", per_auv_ci}}},
      {"system_success", mean_ci_json(system)},
      {"collisions", {{"total", total_collisions}, {"mean_per_episode_per_auv", collisions_mean}}},
      {"formation_error", mean_ci_json(formation)},
      {"estimation_rmse", mean_ci_json(estimation)},
      {"first_contact_step", {{"mean", contact_mean}, {"episodes_never", never_contact}}},
      {"left_arena_episodes", left_arena},
      {"return", mean_ci_json(returns)},
      {"split", split_name(result.split)},
      {"distinct_instances", result.distinct_instances},
      {"instance_draws", result.instance_draws}};
}

namespace {

std::vector<double> mean_per_auv_success(const EvaluationResult& result) {
  std::vector<double> out;
  for (const EpisodeMetrics& m : result.episodes) out.push_back(mean_of(m.per_auv_success));
  return out;
}

std::vector<double> system_success(const EvaluationResult& result) {
  std::vector<double> out;
  for (const EpisodeMetrics& m : result.episodes) out.push_back(m.system_success);
  return out;
}

nlohmann::json with_ci_json(const MeanWithCi& m) {
  return {{"mean", number_or_null(m.mean)},
          {"ci95", {number_or_null(m.ci95.lo), number_or_null(m.ci95.hi)}}};
}

}  // namespace

nlohmann::json generalization_json(const EvaluationResult& test, const EvaluationResult& train) {
  nlohmann::json out;
  const auto one = [&](const char* name, auto values_of) {
    const std::vector<double> t = values_of(test), r = values_of(train);
    out[name] = {{"test", with_ci_json(bootstrap_mean_ci(t))},
                 {"train", with_ci_json(bootstrap_mean_ci(r))},
                 {"gap", with_ci_json(bootstrap_difference_ci(r, t))}};
  };
  one("system_success", system_success);
  one("mean_per_auv_success", mean_per_auv_success);
  out["test_episodes"] = test.episodes.size();
  out["train_episodes"] = train.episodes.size();
  return out;
}

}  // namespace auvtrack
