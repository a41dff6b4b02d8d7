#include "core/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"

namespace auvtrack {
namespace {

TEST(MeanOf, EmptyIsNan) { EXPECT_TRUE(std::isnan(mean_of(std::vector<double>{}))); }

TEST(InterquartileMean, MiddleHalfOfEightValues) {
  // n = 8: the middle half is the 3rd..6th sorted values (scipy.stats.trim_mean(x, 0.25)).
  const std::vector<double> x = {1000, 2, 300, 4, 1, 100, 3, 200};
  EXPECT_DOUBLE_EQ(interquartile_mean(x), (3.0 + 4.0 + 100.0 + 200.0) / 4.0);
}

TEST(InterquartileMean, FractionalWeightsAtTheQuartiles) {
  // n = 10: [2.5, 7.5) covers half of values 2 and 7 and all of 3..6.
  const std::vector<double> x = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0};
  EXPECT_DOUBLE_EQ(interquartile_mean(x), (0.5 * 2 + 3 + 4 + 5 + 6 + 0.5 * 7) / 5.0);
  // n = 5 (five seeds): [1.25, 3.75) → 0.75·x(1) + x(2) + 0.75·x(3), over 2.5.
  const std::vector<double> five = {0.1, 0.9, 0.5, 0.7, 0.3};
  EXPECT_NEAR(interquartile_mean(five), (0.75 * 0.3 + 0.5 + 0.75 * 0.7) / 2.5, 1e-15);
  EXPECT_DOUBLE_EQ(interquartile_mean(std::vector<double>{4.0}), 4.0);
  EXPECT_TRUE(std::isnan(interquartile_mean(std::vector<double>{})));
}

TEST(InterquartileMean, IgnoresOutliers) {
  std::vector<double> x(20, 1.0);
  x[0] = -1e6;
  x[19] = 1e6;
  EXPECT_DOUBLE_EQ(interquartile_mean(x), 1.0);
}

std::vector<double> normal_sample(int n, double mean, double sd, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(n);
  for (double& v : x) v = mean + sd * rng.normal();
  return x;
}

TEST(Bootstrap, MatchesTheNormalApproximationOnALargeSample) {
  // For n = 2000 the percentile bootstrap CI of the mean is mean ± 1.96·s/√n to within a few %.
  const std::vector<double> x = normal_sample(2000, 3.0, 2.0, 7);
  const double m = mean_of(x);
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  const double se = std::sqrt(ss / (x.size() - 1)) / std::sqrt(static_cast<double>(x.size()));
  const MeanWithCi ci = bootstrap_mean_ci(x, 4000, 11);
  EXPECT_DOUBLE_EQ(ci.mean, m);
  EXPECT_EQ(ci.count, 2000);
  EXPECT_NEAR(ci.ci95.lo, m - 1.96 * se, 0.1 * 1.96 * se);
  EXPECT_NEAR(ci.ci95.hi, m + 1.96 * se, 0.1 * 1.96 * se);
}

TEST(Bootstrap, SameSeedSameInterval) {
  const std::vector<double> x = normal_sample(50, 0.0, 1.0, 3);
  const MeanWithCi a = bootstrap_mean_ci(x, 500, 99), b = bootstrap_mean_ci(x, 500, 99);
  EXPECT_EQ(a.ci95.lo, b.ci95.lo);
  EXPECT_EQ(a.ci95.hi, b.ci95.hi);
  const MeanWithCi c = bootstrap_mean_ci(x, 500, 100);
  EXPECT_NE(a.ci95.lo, c.ci95.lo);
}

TEST(Bootstrap, ConstantSampleHasAZeroWidthInterval) {
  const MeanWithCi ci = bootstrap_mean_ci(std::vector<double>(30, 0.25));
  EXPECT_DOUBLE_EQ(ci.ci95.lo, 0.25);
  EXPECT_DOUBLE_EQ(ci.ci95.hi, 0.25);
}

TEST(Bootstrap, CoversTheTrueMeanAboutNinetyFivePercentOfTheTime) {
  // 400 simulated experiments of 40 episodes with a uniform [0, 1] score: the 95% interval
  // must contain the true mean 0.5 in about 95% of them (percentile intervals run slightly
  // narrow at n = 40; the bounds are ±2.5 binomial standard errors around 0.945).
  Rng rng(2024);
  int covered = 0;
  const int experiments = 400;
  for (int e = 0; e < experiments; ++e) {
    std::vector<double> x(40);
    for (double& v : x) v = rng.uniform();
    const MeanWithCi ci = bootstrap_mean_ci(x, 1000, static_cast<std::uint64_t>(e));
    covered += ci.ci95.lo <= 0.5 && 0.5 <= ci.ci95.hi ? 1 : 0;
  }
  const double coverage = static_cast<double>(covered) / experiments;
  EXPECT_GT(coverage, 0.915);
  EXPECT_LT(coverage, 0.975);
  RecordProperty("coverage", std::to_string(coverage));
}

TEST(StratifiedBootstrap, KeepsTheSeedStructure) {
  // Two seeds whose episodes are all 0 and all 1: resampling within each seed always gives
  // the pooled mean 0.5, whereas pooling first lets the mix vary.
  const std::vector<std::vector<double>> strata = {std::vector<double>(50, 0.0),
                                                   std::vector<double>(50, 1.0)};
  const MeanWithCi stratified = stratified_bootstrap_mean_ci(strata, 1000, 5);
  EXPECT_DOUBLE_EQ(stratified.mean, 0.5);
  EXPECT_DOUBLE_EQ(stratified.ci95.lo, 0.5);
  EXPECT_DOUBLE_EQ(stratified.ci95.hi, 0.5);
  std::vector<double> pooled(50, 0.0);
  pooled.insert(pooled.end(), 50, 1.0);
  const MeanWithCi plain = bootstrap_mean_ci(pooled, 1000, 5);
  EXPECT_LT(plain.ci95.lo, 0.45);
  EXPECT_GT(plain.ci95.hi, 0.55);
}

TEST(StratifiedBootstrap, UnequalStrataWeighEpisodesEqually) {
  const MeanWithCi ci = stratified_bootstrap_mean_ci({{1.0, 1.0, 1.0}, {0.0}}, 100, 1);
  EXPECT_DOUBLE_EQ(ci.mean, 0.75);
  EXPECT_EQ(ci.count, 4);
}

TEST(HierarchicalBootstrap, TwoSeedsSpanTheirMeans) {
  // Seeds that always score 0 and 1: resampled seed pairs give 0, 0.5 or 1 with
  // probabilities 1/4, 1/2, 1/4, so the 95% interval is [0, 1].
  const MeanWithCi ci = hierarchical_bootstrap_mean_ci(
      {std::vector<double>(30, 0.0), std::vector<double>(30, 1.0)}, 2000, 9);
  EXPECT_DOUBLE_EQ(ci.mean, 0.5);
  EXPECT_DOUBLE_EQ(ci.ci95.lo, 0.0);
  EXPECT_DOUBLE_EQ(ci.ci95.hi, 1.0);
  EXPECT_EQ(ci.count, 60);
}

TEST(HierarchicalBootstrap, OneGroupIsThePlainBootstrap) {
  const std::vector<double> x = normal_sample(200, 1.0, 1.0, 4);
  const MeanWithCi one = hierarchical_bootstrap_mean_ci({x}, 3000, 8);
  const MeanWithCi plain = bootstrap_mean_ci(x, 3000, 21);
  EXPECT_DOUBLE_EQ(one.mean, plain.mean);
  EXPECT_NEAR(one.ci95.lo, plain.ci95.lo, 0.03);
  EXPECT_NEAR(one.ci95.hi, plain.ci95.hi, 0.03);
}

TEST(HierarchicalBootstrap, WiderThanEpisodesAloneWhenSeedsDiffer) {
  // Five seeds whose episode means differ (0.1 .. 0.9) with episode noise: the two-level
  // interval must be wider than the within-seed (stratified) one.
  std::vector<std::vector<double>> seeds;
  for (int s = 0; s < 5; ++s) seeds.push_back(normal_sample(100, 0.1 + 0.2 * s, 0.1, 30 + s));
  const MeanWithCi both = hierarchical_bootstrap_mean_ci(seeds, 2000, 1);
  const MeanWithCi within = stratified_bootstrap_mean_ci(seeds, 2000, 1);
  EXPECT_GT(both.ci95.hi - both.ci95.lo, 5.0 * (within.ci95.hi - within.ci95.lo));
  EXPECT_LT(both.ci95.lo, 0.4);
  EXPECT_GT(both.ci95.hi, 0.6);
  EXPECT_THROW(hierarchical_bootstrap_mean_ci(seeds, 0, 1), std::invalid_argument);
  EXPECT_EQ(hierarchical_bootstrap_mean_ci({}, 10, 1).count, 0);
}

TEST(StratifiedBootstrap, EmptyAndBadArguments) {
  const MeanWithCi none = stratified_bootstrap_mean_ci({}, 100, 1);
  EXPECT_EQ(none.count, 0);
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_THROW(stratified_bootstrap_mean_ci({{1.0}}, 0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace auvtrack
