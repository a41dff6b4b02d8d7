#include "eval/aggregates.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/rng.h"
#include "eval/experiment_plan.h"

namespace auvtrack {

double median_of(std::span<const double> values) {
  if (values.empty()) return std::nan("");
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  return n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
}

double optimality_gap(std::span<const double> scores) {
  if (scores.empty()) return std::nan("");
  double sum = 0.0;
  for (double x : scores) sum += std::max(1.0 - x, 0.0);
  return sum / static_cast<double>(scores.size());
}

std::string_view aggregate_statistic_key(AggregateStatistic statistic) {
  switch (statistic) {
    case AggregateStatistic::kIqm:
      return "iqm";
    case AggregateStatistic::kMean:
      return "mean";
    case AggregateStatistic::kMedian:
      return "median";
    case AggregateStatistic::kOptimalityGap:
      return "optimality_gap";
  }
  return "";
}

double aggregate_of(AggregateStatistic statistic, std::span<const double> pooled) {
  switch (statistic) {
    case AggregateStatistic::kIqm:
      return interquartile_mean(pooled);
    case AggregateStatistic::kMean:
      return mean_of(pooled);
    case AggregateStatistic::kMedian:
      return median_of(pooled);
    case AggregateStatistic::kOptimalityGap:
      return optimality_gap(pooled);
  }
  return std::nan("");
}

namespace {

void check_scores(const TaskRunScores& scores, std::string_view what) {
  if (scores.empty()) throw std::invalid_argument(fmt::format("{}: no task", what));
  for (std::size_t t = 0; t < scores.size(); ++t) {
    if (scores[t].empty()) {
      throw std::invalid_argument(fmt::format("{}: task {} has no run", what, t));
    }
  }
}

std::vector<double> pooled_of(const TaskRunScores& scores) {
  std::vector<double> pooled;
  for (const std::vector<double>& task : scores)
    pooled.insert(pooled.end(), task.begin(), task.end());
  return pooled;
}

// One stratified resample: every task's runs redrawn with replacement, in task order.
TaskRunScores resample_within_tasks(const TaskRunScores& scores, Rng& rng) {
  TaskRunScores out(scores.size());
  for (std::size_t t = 0; t < scores.size(); ++t) {
    out[t].resize(scores[t].size());
    for (double& x : out[t]) x = scores[t][rng.next_u64() % scores[t].size()];
  }
  return out;
}

void check_resamples(int resamples) {
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be >= 1");
}

}  // namespace

double probability_of_improvement(const TaskRunScores& x, const TaskRunScores& y) {
  check_scores(x, "probability of improvement (X)");
  check_scores(y, "probability of improvement (Y)");
  if (x.size() != y.size()) {
    throw std::invalid_argument(
        fmt::format("probability of improvement: X has {} tasks, Y has {}", x.size(), y.size()));
  }
  double sum = 0.0;
  for (std::size_t t = 0; t < x.size(); ++t) {
    double wins = 0.0;
    for (double a : x[t]) {
      for (double b : y[t]) wins += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
    }
    sum += wins / static_cast<double>(x[t].size() * y[t].size());
  }
  return sum / static_cast<double>(x.size());
}

Estimate stratified_bootstrap_aggregate(const TaskRunScores& scores, AggregateStatistic statistic,
                                        int resamples, std::uint64_t seed) {
  check_scores(scores, aggregate_statistic_key(statistic));
  check_resamples(resamples);
  Rng rng(seed);
  std::vector<double> values(static_cast<std::size_t>(resamples));
  for (double& v : values)
    v = aggregate_of(statistic, pooled_of(resample_within_tasks(scores, rng)));
  return {aggregate_of(statistic, pooled_of(scores)), percentile_interval(std::move(values))};
}

Estimate stratified_bootstrap_improvement(const TaskRunScores& x, const TaskRunScores& y,
                                          int resamples, std::uint64_t seed) {
  const double value = probability_of_improvement(x, y);
  check_resamples(resamples);
  Rng rng(seed);
  std::vector<double> values(static_cast<std::size_t>(resamples));
  for (double& v : values) {
    const TaskRunScores rx = resample_within_tasks(x, rng);
    v = probability_of_improvement(rx, resample_within_tasks(y, rng));
  }
  return {value, percentile_interval(std::move(values))};
}

PerformanceProfile performance_profile(const TaskRunScores& scores,
                                       std::span<const double> thresholds, int resamples,
                                       std::uint64_t seed) {
  check_scores(scores, "performance profile");
  check_resamples(resamples);
  const auto fractions = [&](const std::vector<double>& pooled) {
    std::vector<double> out;
    for (double tau : thresholds) {
      const auto above =
          std::count_if(pooled.begin(), pooled.end(), [&](double s) { return s > tau; });
      out.push_back(static_cast<double>(above) / static_cast<double>(pooled.size()));
    }
    return out;
  };
  PerformanceProfile profile;
  profile.fraction = fractions(pooled_of(scores));
  std::vector<std::vector<double>> per_threshold(thresholds.size());
  Rng rng(seed);
  for (int r = 0; r < resamples; ++r) {
    const std::vector<double> f = fractions(pooled_of(resample_within_tasks(scores, rng)));
    for (std::size_t k = 0; k < f.size(); ++k) per_threshold[k].push_back(f[k]);
  }
  for (std::vector<double>& values : per_threshold) {
    const Interval ci = percentile_interval(std::move(values));
    profile.lo.push_back(ci.lo);
    profile.hi.push_back(ci.hi);
  }
  return profile;
}

bool suite_policy_learns(std::string_view name) {
  const std::size_t at = name.find('@');
  return is_learning_algorithm(at == std::string_view::npos ? name : name.substr(0, at));
}

namespace {

constexpr double kMinimumSpan = 1e-9;  // reference − floor below this: no normalised score

nlohmann::json estimate_json(const Estimate& e) {
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"value", number(e.value)}, {"ci95", {number(e.ci95.lo), number(e.ci95.hi)}}};
}

const nlohmann::json& entry_of(const nlohmann::json& task, const std::string& policy) {
  for (const nlohmann::json& a : task.at("algorithms")) {
    if (a.at("name") == policy) return a;
  }
  throw std::invalid_argument(fmt::format("suite aggregates: task '{}' has no entry for '{}'",
                                          task.at("name").get<std::string>(), policy));
}

// A run's score per seed of `measure` (nulls, e.g. a run with no defined value, are refused).
std::vector<double> per_seed_scores(const nlohmann::json& task, const std::string& policy,
                                    const std::string& measure) {
  const nlohmann::json& per_seed = entry_of(task, policy).at(measure).at("per_seed");
  std::vector<double> out;
  for (const nlohmann::json& v : per_seed) {
    if (!v.is_number()) {
      throw std::invalid_argument(
          fmt::format("suite aggregates: task '{}', '{}': {} per seed is not a number",
                      task.at("name").get<std::string>(), policy, measure));
    }
    out.push_back(v.get<double>());
  }
  if (out.empty()) {
    throw std::invalid_argument(fmt::format("suite aggregates: task '{}', '{}': no {} per seed",
                                            task.at("name").get<std::string>(), policy, measure));
  }
  return out;
}

std::string cell(const nlohmann::json& estimate) {
  const auto text = [](const nlohmann::json& v) {
    return v.is_number() ? fmt::format("{:.3f}", v.get<double>()) : std::string("–");
  };
  return fmt::format("{} [{}, {}]", text(estimate.at("value")), text(estimate.at("ci95")[0]),
                     text(estimate.at("ci95")[1]));
}

}  // namespace

nlohmann::json suite_aggregates_json(const nlohmann::json& suite) {
  const std::vector<std::string> policies = suite.at("algorithms").get<std::vector<std::string>>();
  for (const char* required : {kNormalisationFloor, kNormalisationReference}) {
    if (std::find(policies.begin(), policies.end(), required) == policies.end()) {
      throw std::invalid_argument(
          fmt::format("suite aggregates: the suite has no '{}' (the normalisation's {})", required,
                      required == std::string(kNormalisationFloor) ? "floor" : "reference"));
    }
  }
  nlohmann::json out = {
      {"floor", kNormalisationFloor},
      {"reference", kNormalisationReference},
      {"statistics",
       fmt::format("per task (x - {0}) / ({1} - {0}) of each run's per-seed "
                   "mean, pooled over tasks x runs; 95% CIs from a stratified "
                   "bootstrap ({2} resamples redrawing the runs within each task)",
                   kNormalisationFloor, kNormalisationReference, kAggregateResamples)},
      {"left_out", nlohmann::json::array()},
      {"measures", nlohmann::json::object()}};
  for (const char* measure_name : kAggregatedMeasures) {
    const std::string measure = measure_name;
    // Normalised scores per policy: tasks (those with a defined normalisation) × runs.
    std::vector<TaskRunScores> scores(policies.size());
    std::vector<std::string> tasks;
    for (const nlohmann::json& task : suite.at("tasks")) {
      const std::string name = task.at("name").get<std::string>();
      const double low = mean_of(per_seed_scores(task, kNormalisationFloor, measure));
      const double high = mean_of(per_seed_scores(task, kNormalisationReference, measure));
      if (!(high - low > kMinimumSpan)) {
        out["left_out"].push_back({{"task", name},
                                   {"measure", measure},
                                   {"reason", fmt::format("{} {} = {:.3f} is not above {}'s {:.3f}",
                                                          kNormalisationReference, measure, high,
                                                          kNormalisationFloor, low)}});
        continue;
      }
      tasks.push_back(name);
      for (std::size_t p = 0; p < policies.size(); ++p) {
        std::vector<double>& runs = scores[p].emplace_back();
        for (double x : per_seed_scores(task, policies[p], measure)) {
          runs.push_back((x - low) / (high - low));
        }
      }
    }
    nlohmann::json m = {{"tasks", tasks},
                        {"policies", nlohmann::json::array()},
                        {"probability_of_improvement", nullptr},
                        {"performance_profile", nullptr}};
    if (tasks.empty()) {
      out["measures"][measure] = m;
      continue;
    }
    // The thresholds of the profile: every 0.02 from min(0, lowest) to max(1, highest).
    double lowest = 0.0, highest = 1.0;
    for (const TaskRunScores& s : scores) {
      for (const std::vector<double>& runs : s) {
        for (double x : runs) {
          lowest = std::min(lowest, x);
          highest = std::max(highest, x);
        }
      }
    }
    std::vector<double> thresholds;
    for (auto k = static_cast<long>(std::floor(lowest * 50.0));
         k <= static_cast<long>(std::ceil(highest * 50.0)); ++k) {
      thresholds.push_back(static_cast<double>(k) / 50.0);
    }
    nlohmann::json profile = {{"thresholds", thresholds}, {"policies", nlohmann::json::array()}};
    std::size_t best_classical = policies.size();
    double best_iqm = -INFINITY;
    for (std::size_t p = 0; p < policies.size(); ++p) {
      nlohmann::json entry = {{"name", policies[p]}, {"runs", pooled_of(scores[p]).size()}};
      for (AggregateStatistic s : kAggregateStatistics) {
        entry[std::string(aggregate_statistic_key(s))] =
            estimate_json(stratified_bootstrap_aggregate(scores[p], s));
      }
      m["policies"].push_back(entry);
      const double iqm = aggregate_of(AggregateStatistic::kIqm, pooled_of(scores[p]));
      if (!suite_policy_learns(policies[p]) && policies[p] != kNormalisationFloor &&
          policies[p] != kNormalisationReference && iqm > best_iqm) {
        best_iqm = iqm;
        best_classical = p;
      }
      const PerformanceProfile pp = performance_profile(scores[p], thresholds);
      profile["policies"].push_back(
          {{"name", policies[p]}, {"fraction", pp.fraction}, {"lo", pp.lo}, {"hi", pp.hi}});
    }
    m["performance_profile"] = profile;
    nlohmann::json improvement = {{"over", nullptr}, {"learners", nlohmann::json::array()}};
    if (best_classical < policies.size()) {
      improvement["over"] = policies[best_classical];
      for (std::size_t p = 0; p < policies.size(); ++p) {
        if (!suite_policy_learns(policies[p])) continue;
        nlohmann::json e =
            estimate_json(stratified_bootstrap_improvement(scores[p], scores[best_classical]));
        e["name"] = policies[p];
        improvement["learners"].push_back(e);
      }
    }
    m["probability_of_improvement"] = improvement;
    out["measures"][measure] = m;
  }
  return out;
}

std::string suite_aggregates_markdown(const nlohmann::json& a) {
  std::string md = fmt::format(
      "## Aggregates over tasks\n\nEach run's score normalised on its task, (x − {0})/({1} − {0}) "
      "of the means (0: keeping the initial heading, 1: the planner that knows the true ocean), "
      "pooled over tasks × runs (a classical policy has one run per task, a learner one per "
      "training seed). IQM: the mean of the middle half; optimality gap: the mean shortfall "
      "below 1 (lower is better). 95% CIs from a stratified bootstrap ({2} resamples, runs "
      "redrawn within each task), as rliable computes them.\n\n",
      a.at("floor").get<std::string>(), a.at("reference").get<std::string>(), kAggregateResamples);
  if (!a.at("left_out").empty()) {
    md += "Left out:";
    for (const nlohmann::json& l : a.at("left_out")) {
      md += fmt::format(" {} from {} ({});", l.at("task").get<std::string>(),
                        l.at("measure").get<std::string>(), l.at("reason").get<std::string>());
    }
    md.back() = '.';
    md += "\n\n";
  }
  for (const char* measure_name : kAggregatedMeasures) {
    const std::string measure = measure_name;
    const nlohmann::json& m = a.at("measures").at(measure);
    const std::string title =
        measure == "system_success" ? "System success" : "Mean per-AUV success";
    if (m.at("policies").empty()) {
      md += fmt::format("### {}\n\nNo task has a normalised score.\n\n", title);
      continue;
    }
    md += fmt::format(
        "### {} ({} tasks)\n\n| policy | runs | IQM | mean | median | optimality gap |\n"
        "|---|---|---|---|---|---|\n",
        title, m.at("tasks").size());
    for (const nlohmann::json& p : m.at("policies")) {
      md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", p.at("name").get<std::string>(),
                        p.at("runs").get<int>(), cell(p.at("iqm")), cell(p.at("mean")),
                        cell(p.at("median")), cell(p.at("optimality_gap")));
    }
    const nlohmann::json& poi = m.at("probability_of_improvement");
    if (poi.is_object() && poi.at("over").is_string() && !poi.at("learners").empty()) {
      const std::string over = poi.at("over").get<std::string>();
      md += fmt::format(
          "\nProbability of improvement over `{0}` (the best classical or planning policy by IQM, "
          "the reference excluded): P(a run of the learner scores above a run of `{0}` on the "
          "same task), averaged over tasks; 0.5 is a tie.\n\n| learner | P(learner > {0}) |\n"
          "|---|---|\n",
          over);
      for (const nlohmann::json& l : poi.at("learners")) {
        md += fmt::format("| {} | {} |\n", l.at("name").get<std::string>(), cell(l));
      }
    }
    md += "\n";
  }
  return md;
}

}  // namespace auvtrack
