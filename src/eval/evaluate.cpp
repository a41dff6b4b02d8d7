#include "eval/evaluate.h"

#include <fmt/ostream.h>

#include <cmath>

#include "config/scenario_loader.h"
#include "core/rng.h"
#include "eval/metrics_json.h"
#include "eval/statistics.h"

namespace auvtrack {

std::uint64_t evaluation_episode_seed(std::uint64_t seed, int episode) {
  constexpr std::uint64_t kEvaluationDomain = 0x6576616c75617465ULL;  // "evaluate"
  return derive_seed(seed ^ kEvaluationDomain, static_cast<std::uint64_t>(episode));
}

void write_trajectory_header(std::ostream& out) { out << "step,t,vehicle,x,y,heading\n"; }

void write_trajectory_rows(std::ostream& out, const TrackingEnv& env) {
  const WorldState& w = env.world();
  fmt::print(out, "{},{},target,{},{},{}\n", w.decision_step, w.time_s, w.target.position_m.x,
             w.target.position_m.y, w.target.heading_rad);
  for (std::size_t i = 0; i < w.auvs.size(); ++i) {
    fmt::print(out, "{},{},auv{},{},{},{}\n", w.decision_step, w.time_s, i, w.auvs[i].position_m.x,
               w.auvs[i].position_m.y, w.auvs[i].heading_rad);
  }
}

EvaluationResult evaluate_policy(const Scenario& scenario, Policy& policy, int episodes,
                                 std::uint64_t seed, std::ostream* trajectory, int first_episode,
                                 const EpisodeProgress& on_episode) {
  EvaluationResult result;
  TrackingEnv env(scenario);
  std::vector<double> actions(env.num_agents());
  for (int e = 0; e < episodes; ++e) {
    const std::uint64_t episode_seed = evaluation_episode_seed(seed, first_episode + e);
    env.reset(episode_seed);
    policy.reset(env, episode_seed);
    std::ostream* out = e == 0 ? trajectory : nullptr;
    if (out) write_trajectory_rows(*out, env);
    double team_return = 0.0;
    while (!env.done()) {
      policy.act(env, actions);
      env.step(std::span<const double>(actions));
      team_return += env.rewards()[0];
      if (out) write_trajectory_rows(*out, env);
    }
    result.episodes.push_back(env.metrics());
    result.returns.push_back(team_return);
    if (on_episode) on_episode(e + 1);
  }
  return result;
}

SimulatedEpisode simulate_episode(const Scenario& scenario, Policy& policy, std::uint64_t seed,
                                  std::ostream* trajectory) {
  TrackingEnv env(scenario);
  env.reset(seed);
  policy.reset(env, seed);
  if (trajectory) write_trajectory_rows(*trajectory, env);
  std::vector<double> actions(env.num_agents());
  SimulatedEpisode episode;
  RewardTerms& sums = episode.reward_term_sums;
  while (!env.done()) {
    policy.act(env, actions);
    env.step(std::span<const double>(actions));
    episode.return_agent0 += env.rewards()[0];
    const RewardTerms& t = env.reward_terms();
    sums.approach += t.approach;
    sums.follow += t.follow;
    sums.collision += t.collision;
    sums.formation += t.formation;
    if (trajectory) write_trajectory_rows(*trajectory, env);
  }
  episode.metrics = env.metrics();
  return episode;
}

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
      {"return", mean_ci_json(returns)}};
}

}  // namespace auvtrack
