#include "eval/aggregates.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace auvtrack {
namespace {

TEST(Aggregates, MedianAndOptimalityGapOfKnownArrays) {
  EXPECT_DOUBLE_EQ(median_of(std::vector<double>{3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(median_of(std::vector<double>{4, 1, 3, 2}), 2.5);
  EXPECT_TRUE(std::isnan(median_of(std::vector<double>{})));
  // max(1 - x, 0): 0.5, 0 (1.2 counts as 1), 0.1.
  EXPECT_NEAR(optimality_gap(std::vector<double>{0.5, 1.2, 0.9}), 0.2, 1e-15);
  EXPECT_DOUBLE_EQ(optimality_gap(std::vector<double>{1.0, 3.0}), 0.0);
  // IQM of 0..7: the middle half 2, 3, 4, 5.
  EXPECT_DOUBLE_EQ(
      aggregate_of(AggregateStatistic::kIqm, std::vector<double>{7, 0, 6, 1, 5, 2, 4, 3}), 3.5);
  EXPECT_DOUBLE_EQ(aggregate_of(AggregateStatistic::kMean, std::vector<double>{1, 2, 6}), 3.0);
  EXPECT_EQ(aggregate_statistic_key(AggregateStatistic::kOptimalityGap), "optimality_gap");
}

TEST(Aggregates, ProbabilityOfImprovementOfKnownScoreSets) {
  // Dominance on every task: 1; the reverse: 0.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{3, 4}}, {{1, 2}}), 1.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2}}, {{3, 4}}), 0.0);
  // Task 0: pairs (1 > 1.5: 0), (2 > 1.5: 1) -> 1/2; task 1: a tie -> 1/2. Mean 0.5.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2}, {0}}, {{1.5}, {0}}), 0.5);
  // Tasks weigh the same whatever their run counts: task 0 gives 1 (4 pairs), task 1 gives 0.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{5, 6}, {0}}, {{1, 2}, {1}}), 0.5);
  // Task 0: 3 of 4 pairs; task 1: 1 of 2 (0.6 > 0.5; 0.4 < 0.5). Mean (0.75 + 0.5) / 2.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{2, 4}, {0.4, 0.6}}, {{1, 3}, {0.5}}), 0.625);
  EXPECT_THROW(probability_of_improvement({{1}}, {{1}, {2}}), std::invalid_argument);
  EXPECT_THROW(probability_of_improvement({{1}, {}}, {{1}, {2}}), std::invalid_argument);
  EXPECT_THROW(probability_of_improvement({}, {}), std::invalid_argument);
}

TEST(Aggregates, BootstrapIsStratifiedByTask) {
  // Runs agree within each task: a stratified resample keeps every task, so the pooled mean is
  // the same in every resample (a bootstrap over the pooled runs would move it).
  const TaskRunScores scores = {{0.2, 0.2, 0.2}, {0.8, 0.8, 0.8}};
  for (AggregateStatistic s : kAggregateStatistics) {
    const Estimate e = stratified_bootstrap_aggregate(scores, s);
    EXPECT_DOUBLE_EQ(e.ci95.lo, e.value) << aggregate_statistic_key(s);
    EXPECT_DOUBLE_EQ(e.ci95.hi, e.value) << aggregate_statistic_key(s);
  }
  EXPECT_DOUBLE_EQ(stratified_bootstrap_aggregate(scores, AggregateStatistic::kMean).value, 0.5);
  // Spread within a task widens the interval, which covers the estimate; same seed, same CI.
  const TaskRunScores spread = {{0.0, 0.4, 0.8, 0.2, 0.6}, {0.5, 0.9, 0.7, 0.6, 1.0}};
  const Estimate a = stratified_bootstrap_aggregate(spread, AggregateStatistic::kIqm);
  const Estimate b = stratified_bootstrap_aggregate(spread, AggregateStatistic::kIqm);
  EXPECT_LT(a.ci95.lo, a.value);
  EXPECT_GT(a.ci95.hi, a.value);
  EXPECT_EQ(a.ci95.lo, b.ci95.lo);
  EXPECT_EQ(a.ci95.hi, b.ci95.hi);
  EXPECT_THROW(stratified_bootstrap_aggregate({{1.0}}, AggregateStatistic::kMean, 0),
               std::invalid_argument);
  EXPECT_THROW(stratified_bootstrap_aggregate({{}}, AggregateStatistic::kMean),
               std::invalid_argument);
  // Dominance on every task stays dominance in every resample.
  const Estimate poi = stratified_bootstrap_improvement({{3, 4}, {1, 1.5}}, {{1, 2}, {0, 0.5}});
  EXPECT_DOUBLE_EQ(poi.value, 1.0);
  EXPECT_DOUBLE_EQ(poi.ci95.lo, 1.0);
  EXPECT_DOUBLE_EQ(poi.ci95.hi, 1.0);
}

TEST(Aggregates, PerformanceProfileCountsRunsAboveEachThreshold) {
  const std::vector<double> thresholds = {-0.5, 0.0, 0.5, 1.0};
  const PerformanceProfile p = performance_profile({{0.1, 0.5}, {0.9}}, thresholds);
  ASSERT_EQ(p.fraction.size(), 4u);
  EXPECT_DOUBLE_EQ(p.fraction[0], 1.0);
  EXPECT_DOUBLE_EQ(p.fraction[1], 1.0);
  EXPECT_DOUBLE_EQ(p.fraction[2], 1.0 / 3.0);  // 0.5 is not above 0.5
  EXPECT_DOUBLE_EQ(p.fraction[3], 0.0);
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    EXPECT_LE(p.lo[k], p.fraction[k]);
    EXPECT_GE(p.hi[k], p.fraction[k]);
  }
}

// A suite.json entry whose per-seed means are `per_seed` for both measures.
nlohmann::json entry(const std::string& name, const std::vector<double>& per_seed) {
  const nlohmann::json summary = {{"mean", 0.0}, {"ci95", {0.0, 0.0}}, {"per_seed", per_seed}};
  return {{"name", name}, {"system_success", summary}, {"mean_per_auv_success", summary}};
}

nlohmann::json two_task_suite() {
  nlohmann::json suite = {{"algorithms", {"masac", "straight", "lgvf", "mpc", "mpc-oracle"}},
                          {"tasks", nlohmann::json::array()}};
  // Task a: straight 0.2, oracle 1.0 (span 0.8); task b: straight 0, oracle 0.5.
  suite["tasks"].push_back(
      {{"name", "a"},
       {"algorithms",
        {entry("masac", {1.0, 0.6}), entry("straight", {0.2}), entry("lgvf", {0.8}),
         entry("mpc", {0.6}), entry("mpc-oracle", {1.0})}}});
  suite["tasks"].push_back(
      {{"name", "b"},
       {"algorithms",
        {entry("masac", {0.5, 0.1}), entry("straight", {0.0}), entry("lgvf", {0.25}),
         entry("mpc", {0.4}), entry("mpc-oracle", {0.5})}}});
  return suite;
}

const nlohmann::json& policy_in(const nlohmann::json& measure, const std::string& name) {
  for (const nlohmann::json& p : measure.at("policies")) {
    if (p.at("name") == name) return p;
  }
  throw std::runtime_error("no policy " + name);
}

TEST(Aggregates, SuiteNormalisesPerTaskAndComparesLearnersWithTheBestClassical) {
  const nlohmann::json a = suite_aggregates_json(two_task_suite());
  EXPECT_EQ(a.at("floor"), "straight");
  EXPECT_EQ(a.at("reference"), "mpc-oracle");
  EXPECT_TRUE(a.at("left_out").empty());
  const nlohmann::json& m = a.at("measures").at("system_success");
  EXPECT_EQ(m.at("tasks"), nlohmann::json({"a", "b"}));
  // Normalised: masac a (1.0-0.2)/0.8 = 1, (0.6-0.2)/0.8 = 0.5; b 1, 0.2. lgvf 0.75, 0.5; mpc
  // 0.5, 0.8 (IQM 0.65 > lgvf's 0.625).
  const nlohmann::json& masac = policy_in(m, "masac");
  EXPECT_EQ(masac.at("runs"), 4);
  EXPECT_NEAR(masac.at("mean").at("value").get<double>(), (1.0 + 0.5 + 1.0 + 0.2) / 4, 1e-12);
  EXPECT_NEAR(masac.at("median").at("value").get<double>(), 0.75, 1e-12);
  EXPECT_NEAR(masac.at("optimality_gap").at("value").get<double>(), (0.5 + 0.8) / 4, 1e-12);
  EXPECT_NEAR(masac.at("iqm").at("value").get<double>(), 0.75, 1e-12);  // middle of .2 .5 1 1
  EXPECT_NEAR(policy_in(m, "straight").at("mean").at("value").get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(policy_in(m, "mpc-oracle").at("mean").at("value").get<double>(), 1.0, 1e-12);
  const nlohmann::json& poi = m.at("probability_of_improvement");
  EXPECT_EQ(poi.at("over"), "mpc");
  ASSERT_EQ(poi.at("learners").size(), 1u);
  // Task a: masac 1, 0.5 against mpc 0.5 -> (1 + 0.5)/2; task b: 1, 0.2 against 0.8 -> 1/2.
  EXPECT_NEAR(poi.at("learners")[0].at("value").get<double>(), (0.75 + 0.5) / 2, 1e-12);
  const nlohmann::json& profile = m.at("performance_profile");
  EXPECT_DOUBLE_EQ(profile.at("thresholds").front().get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(profile.at("thresholds").back().get<double>(), 1.0);
  EXPECT_EQ(profile.at("policies").size(), 5u);
  const std::string md = suite_aggregates_markdown(a);
  EXPECT_NE(md.find("| masac | 4 | 0.750 ["), std::string::npos) << md;
  EXPECT_NE(md.find("over `mpc`"), std::string::npos) << md;
  EXPECT_NE(md.find("| masac | 0.625 ["), std::string::npos) << md;
}

TEST(Aggregates, SuiteLeavesOutTasksWithoutANormalisationAndRefusesWhatItCannotRead) {
  nlohmann::json suite = two_task_suite();
  suite["tasks"][1]["algorithms"][4] = entry("mpc-oracle", {0.0});  // not above straight
  const nlohmann::json a = suite_aggregates_json(suite);
  ASSERT_EQ(a.at("left_out").size(), 2u);  // b, from both measures
  EXPECT_EQ(a.at("left_out")[0].at("task"), "b");
  EXPECT_EQ(a.at("measures").at("system_success").at("tasks"), nlohmann::json({"a"}));
  EXPECT_NE(suite_aggregates_markdown(a).find("Left out: b from system_success"),
            std::string::npos);

  nlohmann::json no_floor = two_task_suite();
  no_floor["algorithms"] = {"masac", "lgvf", "mpc", "mpc-oracle"};
  try {
    suite_aggregates_json(no_floor);
    FAIL() << "accepted a suite without straight";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no 'straight'"), std::string::npos) << e.what();
  }
  nlohmann::json missing = two_task_suite();
  missing["tasks"][0]["algorithms"].erase(2);  // lgvf
  EXPECT_THROW(suite_aggregates_json(missing), std::invalid_argument);
  nlohmann::json null_seed = two_task_suite();
  null_seed["tasks"][0]["algorithms"][0]["system_success"]["per_seed"][1] = nullptr;
  EXPECT_THROW(suite_aggregates_json(null_seed), std::invalid_argument);
  EXPECT_TRUE(suite_policy_learns("masac@best"));
  EXPECT_TRUE(suite_policy_learns("mappo-no-guidance"));
  EXPECT_FALSE(suite_policy_learns("mpc-oracle"));
}

}  // namespace
}  // namespace auvtrack
