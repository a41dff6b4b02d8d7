// Summary statistics for evaluation: means with bootstrap confidence intervals.
// Every resampling is seeded, so the same data always gives the same interval.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace auvtrack {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

struct MeanWithCi {
  double mean = 0.0;
  Interval ci95;
  int count = 0;
};

double mean_of(std::span<const double> values);

// The percentile 95% interval (2.5% and 97.5% quantiles, numpy's linear interpolation) of
// resampled statistics; `values` must not be empty.
Interval percentile_interval(std::vector<double> values);

// Percentile bootstrap 95% CI of the mean (resamples with replacement).
MeanWithCi bootstrap_mean_ci(std::span<const double> values, int resamples = 2000,
                             std::uint64_t seed = 12345);

// Stratified bootstrap (rliable): resamples within each stratum (e.g. each training seed's
// episodes) and pools the strata, so every resample keeps the design's seed structure.
MeanWithCi stratified_bootstrap_mean_ci(const std::vector<std::vector<double>>& strata,
                                        int resamples = 2000, std::uint64_t seed = 12345);

// Two-level bootstrap for seeds × episodes: each resample draws the groups (training seeds)
// with replacement, then the values (episodes) of each drawn group with replacement, so the
// interval covers both the spread between seeds and the episodes' noise. The mean is the mean
// of all values (groups weighted by their sizes).
MeanWithCi hierarchical_bootstrap_mean_ci(const std::vector<std::vector<double>>& groups,
                                          int resamples = 2000, std::uint64_t seed = 12345);

// The difference of two independent samples' means, mean(a) − mean(b), with the percentile
// bootstrap 95% CI (each resample draws a and b with replacement, each within itself).
MeanWithCi bootstrap_difference_ci(std::span<const double> a, std::span<const double> b,
                                   int resamples = 2000, std::uint64_t seed = 12345);

// Interquartile mean: the mean of the middle 50% of the sorted values, with fractional
// weights at the quartile boundaries (as rliable / scipy.stats.trim_mean with 0.25 for n % 4 == 0).
double interquartile_mean(std::span<const double> values);

}  // namespace auvtrack
