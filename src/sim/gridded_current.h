// An ocean current given on a rectilinear grid (io/current_grid.h, read from a NetCDF file by
// io/netcdf_current_reader.h, docs/currents.md): velocities at the grid nodes, bilinear in space
// and linear in time, and the land nodes as obstacle disks with a nearest-node search.
// Immutable; the node data are shared, not copied.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec2.h"
#include "io/cf_time.h"  // parse_cf_datetime, for the users of the grid
#include "io/current_grid.h"
#include "io/netcdf_error.h"

namespace auvtrack {

class GriddedCurrent {
 public:
  static constexpr std::size_t kMaxNearestLandNodes = 16;

  // Over a grid read by io/ (shared: many world models use one file's grid). Land nodes
  // farther than land_reach_m from the origin in x or y are dropped: a vehicle inside the arena
  // cannot touch them.
  explicit GriddedCurrent(std::shared_ptr<const CurrentGrid> grid,
                          double land_reach_m = std::numeric_limits<double>::infinity());
  // From node values (tests, exports): x_m, y_m strictly increasing (≥ 2 points each),
  // times_s strictly increasing (empty or one = steady), u and v indexed
  // [(frame·ny + j)·nx + i]; NaN marks land. Throws std::invalid_argument on bad shapes
  // (make_current_grid).
  GriddedCurrent(std::vector<double> x_m, std::vector<double> y_m, std::vector<double> times_s,
                 std::vector<double> u_mps, std::vector<double> v_mps, std::string description);
  GriddedCurrent(const GriddedCurrent&) = default;
  GriddedCurrent& operator=(const GriddedCurrent&) = delete;

  // The two frames around a time and the weight of the second (frames equal when steady;
  // times beyond the file's hold its first or last frame: the loader refuses episodes
  // that reach them).
  struct TimeWeights {
    int frame0 = 0;
    int frame1 = 0;
    double weight1 = 0.0;
  };
  TimeWeights at_time(double time_s) const;

  // Bilinear in space (a point outside the grid takes the value at the nearest edge point).
  Vec2 velocity(Vec2 p, const TimeWeights& w) const;
  // ∂v/∂x − ∂u/∂y of the bilinear field inside p's cell [1/s].
  double vorticity(Vec2 p, const TimeWeights& w) const;

  bool is_steady() const { return frames_ <= 1; }
  // max over nodes and frames of ‖(u, v)‖: a bound on the interpolated speed too (bilinear and
  // linear interpolation are convex combinations of node values) [m/s].
  double max_speed_mps() const { return data_->max_speed_mps; }

  // Nodes where the file has no water (fill or missing values in some frame): their velocity is
  // zero, and each is an obstacle disk of radius land_radius_m() (docs/currents.md, land).
  const std::vector<Vec2>& land_nodes() const { return land_nodes_; }
  double land_radius_m() const { return data_->land_radius_m; }
  // The indices into land_nodes() of the up to out.size() (at most kMaxNearestLandNodes) land nodes
  // nearest to p with centres within max_distance_m of it, nearest first (equal distances: the
  // lower index first); returns how many it wrote. The nodes are bucketed at load on a coarse grid
  // (buckets two grid spacings wide), searched ring by ring outward from p's bucket until no closer
  // node can remain: the cost is that of the buckets within the distance found.
  int nearest_land_nodes(Vec2 p, double max_distance_m, std::span<int> out) const;

  const std::vector<double>& x_m() const { return x_; }
  const std::vector<double>& y_m() const { return y_; }
  const std::vector<double>& times_s() const { return times_; }
  const std::string& description() const { return data_->description; }
  const CurrentGrid& data() const { return *data_; }

 private:
  struct Cell {
    int i, j;
    double tx, ty;
  };
  Cell locate(Vec2 p) const;
  std::size_t index(int frame, int j, int i) const {
    return (static_cast<std::size_t>(frame) * y_.size() + j) * x_.size() + i;
  }

  // Buckets the land nodes.
  void index_land();

  std::shared_ptr<const CurrentGrid> data_;
  const std::vector<double>& x_ = data_->x_m;
  const std::vector<double>& y_ = data_->y_m;
  const std::vector<double>& times_ = data_->times_s;
  const std::vector<double>& u_ = data_->u_mps;
  const std::vector<double>& v_ = data_->v_mps;
  int frames_ = data_->frames();
  std::vector<Vec2> land_nodes_;
  double land_radius_m_ = data_->land_radius_m;
  // The land buckets: square, land_bucket_m_ wide, from land_origin_ (the nodes' lower left);
  // bucket (bx, by) holds land_bucket_nodes_[land_bucket_start_[b] … land_bucket_start_[b + 1])
  // with b = by·land_buckets_x_ + bx.
  Vec2 land_origin_{};
  double land_bucket_m_ = 1.0;
  int land_buckets_x_ = 0;
  int land_buckets_y_ = 0;
  std::vector<int> land_bucket_start_;
  std::vector<int> land_bucket_nodes_;
};

}  // namespace auvtrack
