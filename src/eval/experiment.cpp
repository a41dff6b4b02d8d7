#include "eval/experiment.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "core/csv.h"
#include "core/statistics.h"
#include "eval/markdown_format.h"
#include "eval/metrics_json.h"

namespace auvtrack {

namespace {

// Files written before sensing existed lack the estimation_rmse column (their sensing was
// perfect: the RMSE is 0); they are still read, so that older experiments resume.
std::string episode_csv_header(int num_auvs, bool with_estimation = true) {
  std::string header = with_estimation ? "episode,num_decisions,return,system_success,"
                                         "formation_error,estimation_rmse,left_arena"
                                       : "episode,num_decisions,return,system_success,"
                                         "formation_error,left_arena";
  for (int i = 0; i < num_auvs; ++i) {
    header += fmt::format(
        ",success_auv{0},first_contact_auv{0},collisions_auv{0},"
        "collision_steps_auv{0}",
        i);
  }
  return header;
}

}  // namespace

void write_episode_csv(std::ostream& out, const EvaluationResult& result) {
  const int auvs =
      result.episodes.empty() ? 0 : static_cast<int>(result.episodes[0].per_auv_success.size());
  out << episode_csv_header(auvs) << '\n';
  for (std::size_t e = 0; e < result.episodes.size(); ++e) {
    const EpisodeMetrics& m = result.episodes[e];
    const auto number = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : "nan"; };
    fmt::print(out, "{},{},{},{},{},{},{}", e, m.num_decisions, result.returns[e], m.system_success,
               number(m.formation_error_m), number(m.estimation_rmse_m), m.left_arena ? 1 : 0);
    for (int i = 0; i < auvs; ++i) {
      fmt::print(out, ",{},{},{},{}", m.per_auv_success[i], m.first_contact_step[i],
                 m.collisions[i], m.collision_steps[i]);
    }
    out << '\n';
  }
}

EvaluationResult read_episode_csv(const std::filesystem::path& path, int expected_episodes,
                                  int num_auvs) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be read", path.string()));
  const auto fail = [&](int line, const std::string& what) {
    return std::runtime_error(fmt::format("{}:{}: {}", path.string(), line, what));
  };
  std::string line;
  if (!std::getline(in, line) ||
      (line != episode_csv_header(num_auvs) && line != episode_csv_header(num_auvs, false))) {
    throw fail(1, fmt::format("expected the header of an evaluation of {} AUVs", num_auvs));
  }
  const bool with_estimation = line == episode_csv_header(num_auvs);
  const std::size_t columns = (with_estimation ? 7 : 6) + 4 * static_cast<std::size_t>(num_auvs);
  EvaluationResult result;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string_view> fields = split_csv_line(line);
    const std::vector<std::string> f(fields.begin(), fields.end());
    if (f.size() != columns) {
      throw fail(line_number, fmt::format("expected {} fields, found {}", columns, f.size()));
    }
    std::size_t column = 0;
    const auto number = [&]() {
      const std::string& text = f[column++];
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size()) {
        throw fail(line_number, fmt::format("field {} is not a number: '{}'", column, text));
      }
      return value;
    };
    const auto integer = [&]() {
      const double value = number();
      if (value != std::floor(value) || std::abs(value) > 1e9) {
        throw fail(line_number, fmt::format("field {} is not an integer", column));
      }
      return static_cast<int>(value);
    };
    if (integer() != static_cast<int>(result.episodes.size())) {
      throw fail(line_number, "episodes are not numbered 0, 1, 2, ... in order");
    }
    EpisodeMetrics m;
    m.num_decisions = integer();
    result.returns.push_back(number());
    m.system_success = number();
    m.formation_error_m = number();
    m.estimation_rmse_m = with_estimation ? number() : 0.0;
    m.left_arena = integer() != 0;
    for (int i = 0; i < num_auvs; ++i) {
      m.per_auv_success.push_back(number());
      m.first_contact_step.push_back(integer());
      m.collisions.push_back(integer());
      m.collision_steps.push_back(integer());
    }
    result.episodes.push_back(std::move(m));
  }
  if (static_cast<int>(result.episodes.size()) != expected_episodes) {
    throw fail(line_number, fmt::format("holds {} episodes, expected {}", result.episodes.size(),
                                        expected_episodes));
  }
  return result;
}

namespace {

using EpisodeValue = std::function<double(const EvaluationResult&, std::size_t episode)>;

// Summary of one per-episode quantity; NaN values (undefined in that episode) are left out.
// The CI is the two-level bootstrap over seeds × episodes (hierarchical_bootstrap_mean_ci):
// a result that depends on the training seed gets an interval that says so.
nlohmann::json summarise(const AlgorithmEvaluation& evaluation, const EpisodeValue& value,
                         int resamples, std::uint64_t seed) {
  std::vector<std::vector<double>> groups;
  std::vector<double> seed_means;
  nlohmann::json per_seed = nlohmann::json::array();
  for (const SeedEvaluation& s : evaluation.seeds) {
    std::vector<double> values;
    for (std::size_t e = 0; e < s.result.episodes.size(); ++e) {
      const double v = value(s.result, e);
      if (std::isfinite(v)) values.push_back(v);
    }
    const double m = mean_of(values);
    per_seed.push_back(number_or_null(m));
    if (std::isfinite(m)) seed_means.push_back(m);
    groups.push_back(std::move(values));
  }
  const MeanWithCi ci = hierarchical_bootstrap_mean_ci(groups, resamples, seed);
  return {{"mean", number_or_null(ci.mean)},
          {"ci95", {number_or_null(ci.ci95.lo), number_or_null(ci.ci95.hi)}},
          {"iqm", number_or_null(interquartile_mean(seed_means))},
          {"per_seed", per_seed}};
}

}  // namespace

nlohmann::json algorithm_report_json(const AlgorithmEvaluation& evaluation, int resamples,
                                     std::uint64_t seed) {
  if (evaluation.seeds.empty() || evaluation.seeds[0].result.episodes.empty()) {
    throw std::invalid_argument(
        fmt::format("report: algorithm '{}' has no evaluated episodes", evaluation.name));
  }
  const std::size_t episodes = evaluation.seeds[0].result.episodes.size();
  const int auvs = static_cast<int>(evaluation.seeds[0].result.episodes[0].per_auv_success.size());
  for (const SeedEvaluation& s : evaluation.seeds) {
    if (s.result.episodes.size() != episodes || s.result.returns.size() != episodes) {
      throw std::invalid_argument(
          fmt::format("report: algorithm '{}': every seed needs the same evaluation episodes",
                      evaluation.name));
    }
  }
  const auto of = [&](const EpisodeValue& value) {
    return summarise(evaluation, value, resamples, seed);
  };
  nlohmann::json seeds = nlohmann::json::array();
  for (const SeedEvaluation& s : evaluation.seeds) seeds.push_back(s.train_seed);
  nlohmann::json per_auv = nlohmann::json::array(), contact = nlohmann::json::array(),
                 never = nlohmann::json::array();
  for (int i = 0; i < auvs; ++i) {
    per_auv.push_back(of([i](const EvaluationResult& r, std::size_t e) {
      return r.episodes[e].per_auv_success[i];
    }));
    contact.push_back(of([i](const EvaluationResult& r, std::size_t e) {
      const int step = r.episodes[e].first_contact_step[i];
      return step > 0 ? static_cast<double>(step) : std::nan("");
    }));
    int count = 0;
    for (const SeedEvaluation& s : evaluation.seeds) {
      for (const EpisodeMetrics& m : s.result.episodes)
        count += m.first_contact_step[i] > 0 ? 0 : 1;
    }
    never.push_back(count);
  }
  return {{"name", evaluation.name},
          {"seeds", seeds},
          {"episodes_per_seed", episodes},
          {"per_auv_success", per_auv},
          {"mean_per_auv_success", of([auvs](const EvaluationResult& r, std::size_t e) {
             double total = 0.0;
             for (int i = 0; i < auvs; ++i) total += r.episodes[e].per_auv_success[i];
             return total / auvs;
           })},
          {"system_success", of([](const EvaluationResult& r, std::size_t e) {
             return r.episodes[e].system_success;
           })},
          {"collisions_per_episode", of([](const EvaluationResult& r, std::size_t e) {
             double total = 0.0;
             for (int c : r.episodes[e].collisions) total += c;
             return total;
           })},
          {"formation_error_m", of([](const EvaluationResult& r, std::size_t e) {
             return r.episodes[e].formation_error_m;
           })},
          {"estimation_rmse_m", of([](const EvaluationResult& r, std::size_t e) {
             return r.episodes[e].estimation_rmse_m;
           })},
          {"first_contact_step", contact},
          {"never_contact_episodes", never},
          {"return", of([](const EvaluationResult& r, std::size_t e) { return r.returns[e]; })}};
}

std::string results_markdown_table(const nlohmann::json& algorithms) {
  if (!algorithms.is_array() || algorithms.empty()) {
    throw std::invalid_argument("report: no algorithms to tabulate");
  }
  const std::size_t auvs = algorithms[0]["per_auv_success"].size();
  std::string header = "| algorithm | seeds |";
  std::string rule = "|---|---|";
  for (std::size_t i = 0; i < auvs; ++i) {
    header += fmt::format(" AUV {} success |", i + 1);
    rule += "---|";
  }
  header += " system success | collisions / episode | formation error [m] | first contact [step] |";
  rule += "---|---|---|---|";
  std::string table = fmt::format("{}\n{}\n", header, rule);
  std::string iqm = "| algorithm |";
  std::string iqm_rule = "|---|";
  for (std::size_t i = 0; i < auvs; ++i) {
    iqm += fmt::format(" AUV {} |", i + 1);
    iqm_rule += "---|";
  }
  iqm += fmt::format(" system |\n{}---|\n", iqm_rule);
  for (const nlohmann::json& a : algorithms) {
    std::string row = fmt::format("| {} | {} |", a["name"].get<std::string>(), a["seeds"].size());
    std::string iqm_row = fmt::format("| {} |", a["name"].get<std::string>());
    for (std::size_t i = 0; i < auvs; ++i) {
      row += fmt::format(" {} |", with_ci(a["per_auv_success"][i], 3));
      iqm_row += fmt::format(" {} |", fixed_or_dash(a["per_auv_success"][i]["iqm"], 3));
    }
    // First contact: the mean over AUVs of each AUV's mean step (CIs per AUV are in the JSON).
    double contact_sum = 0.0;
    int contact_count = 0;
    for (const nlohmann::json& c : a["first_contact_step"]) {
      if (c["mean"].is_number()) {
        contact_sum += c["mean"].get<double>();
        ++contact_count;
      }
    }
    row +=
        fmt::format(" {} | {} | {} | {} |", with_ci(a["system_success"], 3),
                    with_ci(a["collisions_per_episode"], 2), with_ci(a["formation_error_m"], 3),
                    contact_count > 0 ? fmt::format("{:.0f}", contact_sum / contact_count) : "–");
    iqm_row += fmt::format(" {} |", fixed_or_dash(a["system_success"]["iqm"], 3));
    table += fmt::format("{}\n", row);
    iqm += fmt::format("{}\n", iqm_row);
  }
  return fmt::format("{}\nInterquartile mean over seeds of the per-seed means:\n\n{}", table, iqm);
}

}  // namespace auvtrack
