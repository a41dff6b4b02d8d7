// Aggregate statistics over tasks, as rliable (Agarwal et al., NeurIPS 2021) and marl-eval
// (Gorsane et al., NeurIPS 2022) define them: every run's score is normalised on its task, the
// normalised scores of all tasks × runs are pooled, and each aggregate (IQM, mean, median,
// optimality gap, probability of improvement, performance profile) gets a 95% interval from a
// stratified bootstrap that redraws the runs within every task and keeps the task set.
//
// The suite normalises per task between two policies it always evaluates: `straight` (0, keeping
// the initial heading) and `mpc-oracle` (1, the planner that knows the true ocean,
// docs/control.md). A task where the reference is not above the floor has no normalised score
// and is left out of every aggregate (the JSON and the Markdown name it).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/statistics.h"

namespace auvtrack {

// scores[t][r]: the score of run r on task t; every task has at least one run.
using TaskRunScores = std::vector<std::vector<double>>;

// The median (the mean of the two middle values for an even count); NaN for none.
double median_of(std::span<const double> values);
// rliable's optimality gap: the mean of max(1 − x, 0), how far the runs fall short of the
// reference on average (lower is better; a score above 1 counts as 1).
double optimality_gap(std::span<const double> scores);

enum class AggregateStatistic { kIqm, kMean, kMedian, kOptimalityGap };
// "iqm", "mean", "median", "optimality_gap" (the JSON keys).
std::string_view aggregate_statistic_key(AggregateStatistic statistic);
inline constexpr AggregateStatistic kAggregateStatistics[] = {
    AggregateStatistic::kIqm, AggregateStatistic::kMean, AggregateStatistic::kMedian,
    AggregateStatistic::kOptimalityGap};
// The statistic of pooled scores.
double aggregate_of(AggregateStatistic statistic, std::span<const double> pooled);

// P(X > Y): on each task the fraction of pairs (run of X, run of Y) where X's score is higher
// (a tie counts half), then the mean over tasks, each task weighing the same. Throws
// std::invalid_argument when the two do not have the same number of tasks or a task has no run.
double probability_of_improvement(const TaskRunScores& x, const TaskRunScores& y);

struct Estimate {
  double value = 0.0;
  Interval ci95;
};
inline constexpr int kAggregateResamples = 2000;
// The statistic of all runs pooled, with the percentile 95% CI of a stratified bootstrap: each
// resample redraws, within every task, as many runs as it has, with replacement.
Estimate stratified_bootstrap_aggregate(const TaskRunScores& scores, AggregateStatistic statistic,
                                        int resamples = kAggregateResamples,
                                        std::uint64_t seed = 12345);
// P(X > Y) with the CI of a stratified bootstrap that redraws X's and Y's runs within each task.
Estimate stratified_bootstrap_improvement(const TaskRunScores& x, const TaskRunScores& y,
                                          int resamples = kAggregateResamples,
                                          std::uint64_t seed = 12345);

// rliable's run-score performance profile: for each threshold the fraction of all runs (tasks ×
// runs) whose score is above it, with the stratified-bootstrap 95% band.
struct PerformanceProfile {
  std::vector<double> fraction, lo, hi;
};
PerformanceProfile performance_profile(const TaskRunScores& scores,
                                       std::span<const double> thresholds,
                                       int resamples = kAggregateResamples,
                                       std::uint64_t seed = 12345);

// The floor (0) and the reference (1) of the suite's normalised scores.
inline constexpr const char* kNormalisationFloor = "straight";
inline constexpr const char* kNormalisationReference = "mpc-oracle";
// The measures the suite aggregates (keys of an algorithm_report_json entry).
inline constexpr const char* kAggregatedMeasures[] = {"system_success", "mean_per_auv_success"};

// Whether a suite policy name is a learner's (a learning algorithm, its "-no-guidance"
// variant, or either's best evaluated actor "<name>@best").
bool suite_policy_learns(std::string_view name);

// The aggregates of a suite.json (src/eval/suite.h): {"floor", "reference", "statistics",
// "left_out": [{"task", "measure", "reason"}], "measures": {measure: {"tasks": [the tasks
// aggregated], "policies": [{"name", "runs", "iqm": {"value", "ci95"}, "mean", "median",
// "optimality_gap"}], "probability_of_improvement": {"over": the best non-learning policy by IQM
// other than the floor and the reference (null when there is none), "learners": [{"name", "value",
// "ci95"}]}, "performance_profile": {"thresholds": [..], "policies": [{"name", "fraction", "lo",
// "hi"}]}}}}. Per run the score is its per-seed mean ("per_seed" of the measure's summary). Throws
// std::invalid_argument when the suite lacks the floor or the reference, or a task's entry lacks
// what is read.
nlohmann::json suite_aggregates_json(const nlohmann::json& suite);
// The "Aggregates over tasks" section of suite.md from suite_aggregates_json.
std::string suite_aggregates_markdown(const nlohmann::json& aggregates);

}  // namespace auvtrack
