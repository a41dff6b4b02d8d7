#include "sim/gridded_current.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <system_error>

namespace auvtrack {

GriddedCurrent::GriddedCurrent(std::shared_ptr<const CurrentGrid> grid, double land_reach_m)
    : data_(std::move(grid)) {
  for (const Vec2 node : data_->land_nodes) {
    if (std::abs(node.x) <= land_reach_m && std::abs(node.y) <= land_reach_m) {
      land_nodes_.push_back(node);
    }
  }
  index_land();
}

GriddedCurrent::GriddedCurrent(std::vector<double> x_m, std::vector<double> y_m,
                               std::vector<double> times_s, std::vector<double> u_mps,
                               std::vector<double> v_mps, std::string description)
    : GriddedCurrent(std::make_shared<const CurrentGrid>(
          make_current_grid(std::move(x_m), std::move(y_m), std::move(times_s), std::move(u_mps),
                            std::move(v_mps), std::move(description)))) {}

void GriddedCurrent::index_land() {
  land_bucket_start_.clear();
  land_bucket_nodes_.clear();
  land_buckets_x_ = land_buckets_y_ = 0;
  if (land_nodes_.empty()) return;
  // Every spacing is at most 2·land_radius, so a bucket holds at most 3 × 3 nodes and there are
  // at most about a quarter as many buckets as grid nodes.
  land_bucket_m_ = 4.0 * land_radius_m_;
  Vec2 low = land_nodes_.front(), high = low;
  for (const Vec2 node : land_nodes_) {
    low = {std::min(low.x, node.x), std::min(low.y, node.y)};
    high = {std::max(high.x, node.x), std::max(high.y, node.y)};
  }
  land_origin_ = low;
  land_buckets_x_ = static_cast<int>((high.x - low.x) / land_bucket_m_) + 1;
  land_buckets_y_ = static_cast<int>((high.y - low.y) / land_bucket_m_) + 1;
  const auto bucket_of = [&](Vec2 node) {
    const int bx =
        std::min(static_cast<int>((node.x - low.x) / land_bucket_m_), land_buckets_x_ - 1);
    const int by =
        std::min(static_cast<int>((node.y - low.y) / land_bucket_m_), land_buckets_y_ - 1);
    return static_cast<std::size_t>(by) * land_buckets_x_ + bx;
  };
  // Counting sort of the node indices by bucket (ascending indices within each bucket).
  land_bucket_start_.assign(static_cast<std::size_t>(land_buckets_x_) * land_buckets_y_ + 1, 0);
  for (const Vec2 node : land_nodes_) ++land_bucket_start_[bucket_of(node) + 1];
  for (std::size_t b = 1; b < land_bucket_start_.size(); ++b) {
    land_bucket_start_[b] += land_bucket_start_[b - 1];
  }
  land_bucket_nodes_.resize(land_nodes_.size());
  std::vector<int> next(land_bucket_start_.begin(), land_bucket_start_.end() - 1);
  for (int k = 0; k < static_cast<int>(land_nodes_.size()); ++k) {
    land_bucket_nodes_[next[bucket_of(land_nodes_[k])]++] = k;
  }
}

int GriddedCurrent::nearest_land_nodes(Vec2 p, double max_distance_m, std::span<int> out) const {
  const int want = static_cast<int>(std::min<std::size_t>(out.size(), kMaxNearestLandNodes));
  if (want == 0 || land_nodes_.empty() || !std::isfinite(p.x) || !std::isfinite(p.y) ||
      !(max_distance_m >= 0.0)) {
    return 0;
  }
  // p's bucket (bx, by), possibly outside the bucket grid (kept in range of an int64).
  const double side = land_bucket_m_;
  constexpr double kFar = 1e15;
  const auto bucket_coordinate = [&](double value, double origin) {
    return static_cast<std::int64_t>(std::floor(std::clamp((value - origin) / side, -kFar, kFar)));
  };
  const std::int64_t bx = bucket_coordinate(p.x, land_origin_.x);
  const std::int64_t by = bucket_coordinate(p.y, land_origin_.y);
  const std::int64_t nx = land_buckets_x_, ny = land_buckets_y_;
  // The buckets at Chebyshev distance k from (bx, by) form ring k; rings below `first` miss
  // the bucket grid, rings above `last` too.
  const std::int64_t first = std::max({std::int64_t{0}, -bx, bx - (nx - 1), -by, by - (ny - 1)});
  const std::int64_t last = std::max({bx, nx - 1 - bx, by, ny - 1 - by});
  const double max_squared = max_distance_m * max_distance_m;
  // The best so far in out[0 … found), their squared distances in d2s; sorted by (squared
  // distance, index).
  int found = 0;
  std::array<double, kMaxNearestLandNodes> d2s{};
  const auto consider = [&](int k) {
    const double d2 = norm_squared(land_nodes_[k] - p);
    if (d2 > max_squared) return;
    const auto before = [&](int n) { return d2 < d2s[n] || (d2 == d2s[n] && k < out[n]); };
    if (found == want && !before(want - 1)) return;
    int n = found < want ? found++ : want - 1;
    for (; n > 0 && before(n - 1); --n) {
      d2s[n] = d2s[n - 1];
      out[n] = out[n - 1];
    }
    d2s[n] = d2;
    out[n] = k;
  };
  const auto visit = [&](std::int64_t x, std::int64_t y) {
    if (x < 0 || x >= nx || y < 0 || y >= ny) return;
    const std::size_t b = static_cast<std::size_t>(y * nx + x);
    for (int n = land_bucket_start_[b]; n < land_bucket_start_[b + 1]; ++n) {
      consider(land_bucket_nodes_[n]);
    }
  };
  for (std::int64_t k = first; k <= last; ++k) {
    if (k > 0) {
      // A node in ring k or beyond lies outside the square of the rings below k: at least
      // this far from p (less a rounding allowance).
      const double inner = static_cast<double>(k - 1);
      const double reach =
          std::min({p.x - (land_origin_.x + (static_cast<double>(bx) - inner) * side),
                    land_origin_.x + (static_cast<double>(bx) + inner + 1.0) * side - p.x,
                    p.y - (land_origin_.y + (static_cast<double>(by) - inner) * side),
                    land_origin_.y + (static_cast<double>(by) + inner + 1.0) * side - p.y});
      const double bound = std::max(0.0, reach - 1e-9 * side);
      if (bound > max_distance_m) break;
      if (found == want && bound * bound > d2s[want - 1]) break;
    }
    const std::int64_t x0 = std::max(bx - k, std::int64_t{0}), x1 = std::min(bx + k, nx - 1);
    for (std::int64_t x = x0; x <= x1; ++x) {
      visit(x, by - k);
      if (k > 0) visit(x, by + k);
    }
    const std::int64_t y0 = std::max(by - k + 1, std::int64_t{0});
    const std::int64_t y1 = std::min(by + k - 1, ny - 1);
    for (std::int64_t y = y0; y <= y1; ++y) {
      visit(bx - k, y);
      if (k > 0) visit(bx + k, y);
    }
  }
  return found;
}

GriddedCurrent::TimeWeights GriddedCurrent::at_time(double time_s) const {
  if (frames_ <= 1 || !(time_s > times_.front())) return {0, 0, 0.0};
  if (!(time_s < times_.back())) return {frames_ - 1, frames_ - 1, 0.0};
  const int k1 =
      static_cast<int>(std::upper_bound(times_.begin(), times_.end(), time_s) - times_.begin());
  const int k0 = k1 - 1;
  return {k0, k1, (time_s - times_[k0]) / (times_[k1] - times_[k0])};
}

GriddedCurrent::Cell GriddedCurrent::locate(Vec2 p) const {
  auto axis_cell = [](const std::vector<double>& axis, double value, int& cell, double& t) {
    const double clamped = std::clamp(value, axis.front(), axis.back());
    const auto upper = std::upper_bound(axis.begin() + 1, axis.end() - 1, clamped);
    cell = static_cast<int>(upper - axis.begin()) - 1;
    t = (clamped - axis[cell]) / (axis[cell + 1] - axis[cell]);
  };
  Cell c{};
  axis_cell(x_, std::isnan(p.x) ? x_.front() : p.x, c.i, c.tx);
  axis_cell(y_, std::isnan(p.y) ? y_.front() : p.y, c.j, c.ty);
  return c;
}

Vec2 GriddedCurrent::velocity(Vec2 p, const TimeWeights& w) const {
  const Cell c = locate(p);
  auto bilinear = [&](const std::vector<double>& f, int frame) {
    const double a = f[index(frame, c.j, c.i)], b = f[index(frame, c.j, c.i + 1)];
    const double d = f[index(frame, c.j + 1, c.i)], e = f[index(frame, c.j + 1, c.i + 1)];
    return (1.0 - c.ty) * ((1.0 - c.tx) * a + c.tx * b) + c.ty * ((1.0 - c.tx) * d + c.tx * e);
  };
  Vec2 out{bilinear(u_, w.frame0), bilinear(v_, w.frame0)};
  if (w.weight1 != 0.0) {
    const Vec2 later{bilinear(u_, w.frame1), bilinear(v_, w.frame1)};
    out = (1.0 - w.weight1) * out + w.weight1 * later;
  }
  return out;
}

double GriddedCurrent::vorticity(Vec2 p, const TimeWeights& w) const {
  const Cell c = locate(p);
  const double dx = x_[c.i + 1] - x_[c.i];
  const double dy = y_[c.j + 1] - y_[c.j];
  auto curl = [&](int frame) {
    auto at = [&](const std::vector<double>& f, int dj, int di) {
      return f[index(frame, c.j + dj, c.i + di)];
    };
    const double dv_dx =
        ((1.0 - c.ty) * (at(v_, 0, 1) - at(v_, 0, 0)) + c.ty * (at(v_, 1, 1) - at(v_, 1, 0))) / dx;
    const double du_dy =
        ((1.0 - c.tx) * (at(u_, 1, 0) - at(u_, 0, 0)) + c.tx * (at(u_, 1, 1) - at(u_, 0, 1))) / dy;
    return dv_dx - du_dy;
  };
  const double first = curl(w.frame0);
  return w.weight1 == 0.0 ? first : (1.0 - w.weight1) * first + w.weight1 * curl(w.frame1);
}

}  // namespace auvtrack
