#include "core/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/rng.h"

namespace auvtrack {

double mean_of(std::span<const double> values) {
  if (values.empty()) return std::nan("");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

namespace {

// Linear-interpolated quantile of sorted values (numpy's default method).
double quantile_sorted(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

MeanWithCi from_resampled_means(double mean, std::vector<double> means, int count) {
  return {mean, percentile_interval(std::move(means)), count};
}

// The percentile interval of `resamples` resampled means around the mean of `pooled`; each
// resample's mean comes from resample_mean(rng), so every bootstrap differs only there.
template <typename ResampleMean>
MeanWithCi resampled_interval(const std::vector<double>& pooled, int resamples, std::uint64_t seed,
                              ResampleMean resample_mean) {
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be >= 1");
  const int count = static_cast<int>(pooled.size());
  if (count == 0) return {std::nan(""), {std::nan(""), std::nan("")}, 0};
  Rng rng(seed);
  std::vector<double> means(resamples);
  for (double& m : means) m = resample_mean(rng);
  return from_resampled_means(mean_of(pooled), std::move(means), count);
}

}  // namespace

Interval percentile_interval(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return {quantile_sorted(values, 0.025), quantile_sorted(values, 0.975)};
}

MeanWithCi bootstrap_mean_ci(std::span<const double> values, int resamples, std::uint64_t seed) {
  return stratified_bootstrap_mean_ci({std::vector<double>(values.begin(), values.end())},
                                      resamples, seed);
}

MeanWithCi stratified_bootstrap_mean_ci(const std::vector<std::vector<double>>& strata,
                                        int resamples, std::uint64_t seed) {
  std::vector<double> pooled;
  for (const auto& s : strata) pooled.insert(pooled.end(), s.begin(), s.end());
  const double count = static_cast<double>(pooled.size());
  return resampled_interval(pooled, resamples, seed, [&](Rng& rng) {
    double sum = 0.0;
    for (const auto& s : strata) {
      for (std::size_t k = 0; k < s.size(); ++k) sum += s[rng.next_u64() % s.size()];
    }
    return sum / count;
  });
}

MeanWithCi bootstrap_difference_ci(std::span<const double> a, std::span<const double> b,
                                   int resamples, std::uint64_t seed) {
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be >= 1");
  const int count = static_cast<int>(a.size() + b.size());
  if (a.empty() || b.empty()) return {std::nan(""), {std::nan(""), std::nan("")}, count};
  Rng rng(seed);
  std::vector<double> differences(resamples);
  const auto resampled_mean = [&](std::span<const double> values) {
    double sum = 0.0;
    for (std::size_t k = 0; k < values.size(); ++k) sum += values[rng.next_u64() % values.size()];
    return sum / static_cast<double>(values.size());
  };
  for (double& d : differences) {
    const double mean_a = resampled_mean(a);
    d = mean_a - resampled_mean(b);
  }
  return from_resampled_means(mean_of(a) - mean_of(b), std::move(differences), count);
}

MeanWithCi hierarchical_bootstrap_mean_ci(const std::vector<std::vector<double>>& groups,
                                          int resamples, std::uint64_t seed) {
  std::vector<const std::vector<double>*> nonempty;
  std::vector<double> pooled;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    nonempty.push_back(&g);
    pooled.insert(pooled.end(), g.begin(), g.end());
  }
  return resampled_interval(pooled, resamples, seed, [&](Rng& rng) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < nonempty.size(); ++k) {
      const std::vector<double>& g = *nonempty[rng.next_u64() % nonempty.size()];
      for (std::size_t i = 0; i < g.size(); ++i) sum += g[rng.next_u64() % g.size()];
      n += g.size();
    }
    return sum / static_cast<double>(n);
  });
}

double interquartile_mean(std::span<const double> values) {
  if (values.empty()) return std::nan("");
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  // Weight each value by how much of [n/4, 3n/4) its unit interval [k, k+1) covers.
  const double n = static_cast<double>(sorted.size());
  const double lo = 0.25 * n, hi = 0.75 * n;
  double sum = 0.0;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const double a = std::max(lo, static_cast<double>(k));
    const double b = std::min(hi, static_cast<double>(k + 1));
    if (b > a) sum += (b - a) * sorted[k];
  }
  return sum / (hi - lo);
}

}  // namespace auvtrack
