// An ocean current given on a rectilinear grid (read from a NetCDF file, docs/currents.md):
// velocities at the grid nodes, bilinear in space and linear in time. Immutable after loading.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec2.h"

namespace auvtrack {

// A file that cannot be read as a gridded current; what() names the file, the variable and
// what is wrong.
class GriddedCurrentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What to read from a NetCDF file and how to place it (the [current] keys, docs/currents.md).
struct GriddedCurrentRequest {
  std::string path;
  std::string u_variable;           // "" = by standard_name, then the common names u, uo, water_u
  std::string v_variable;           // "" = by standard_name, then v, vo, water_v
  Vec2 origin_lon_lat_deg{};        // tangent-plane origin for lon/lat axes [deg]
  int depth_index = 0;              // level of a depth axis
  std::string start_time;           // the file time of t = 0 ("" = the first time of the file)
  double duration_s = 0.0;          // the file must hold the current over [t = 0, duration] [s]
  double arena_half_width_m = 0.0;  // the grid must cover |x|, |y| <= this [m]
  // Land nodes farther than this outside the arena are dropped: nothing inside can touch them.
  double land_margin_m = 0.0;
};

// Seconds since 1970-01-01 00:00:00 of a CF reference time "2024-01-01", "2024-01-01 06:30",
// "2024-01-01T06:30:00Z" (proleptic Gregorian, UTC; a "+00:00"-style offset is applied).
// Throws GriddedCurrentError naming the text when it is not such a date.
double parse_cf_datetime(std::string_view text);

// A CF time unit "hours since 2024-01-01": seconds per unit and the reference in seconds since
// 1970 (units: seconds, minutes, hours, days and their usual abbreviations).
struct CfTimeUnits {
  double seconds_per_unit = 1.0;
  double reference_s = 0.0;
};
CfTimeUnits parse_cf_time_units(std::string_view units);

class GriddedCurrent {
 public:
  static constexpr std::size_t kMaxNearestLandNodes = 16;

  // Reads `request.path`; throws GriddedCurrentError for every malformed case.
  static std::shared_ptr<const GriddedCurrent> load(const GriddedCurrentRequest& request);

  // From node values (tests, exports): x_m, y_m strictly increasing (≥ 2 points each),
  // times_s strictly increasing (empty or one = steady), u and v indexed
  // [(frame·ny + j)·nx + i]; NaN marks land. Throws std::invalid_argument on bad shapes.
  GriddedCurrent(std::vector<double> x_m, std::vector<double> y_m, std::vector<double> times_s,
                 std::vector<double> u_mps, std::vector<double> v_mps, std::string description);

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
  double max_speed_mps() const { return max_speed_mps_; }

  // Nodes where the file has no water (fill or missing values in some frame): their velocity is
  // zero, and each is an obstacle disk of radius land_radius_m() (docs/currents.md, land).
  const std::vector<Vec2>& land_nodes() const { return land_nodes_; }
  double land_radius_m() const { return land_radius_m_; }
  // The indices into land_nodes() of the up to out.size() (at most kMaxNearestLandNodes) land nodes
  // nearest to p with centres within max_distance_m of it, nearest first (equal distances: the
  // lower index first); returns how many it wrote. The nodes are bucketed at load on a coarse grid
  // (buckets two grid spacings wide), searched ring by ring outward from p's bucket until no closer
  // node can remain: the cost is that of the buckets within the distance found.
  int nearest_land_nodes(Vec2 p, double max_distance_m, std::span<int> out) const;

  const std::vector<double>& x_m() const { return x_; }
  const std::vector<double>& y_m() const { return y_; }
  const std::vector<double>& times_s() const { return times_; }
  const std::string& description() const { return description_; }

 private:
  struct Cell {
    int i, j;
    double tx, ty;
  };
  Cell locate(Vec2 p) const;
  std::size_t index(int frame, int j, int i) const {
    return (static_cast<std::size_t>(frame) * y_.size() + j) * x_.size() + i;
  }

  std::vector<double> x_, y_, times_;
  std::vector<double> u_, v_;
  int frames_ = 1;
  double max_speed_mps_ = 0.0;
  // Buckets the land nodes (after every change to land_nodes_).
  void index_land();

  std::vector<Vec2> land_nodes_;
  double land_radius_m_ = 0.0;
  // The land buckets: square, land_bucket_m_ wide, from land_origin_ (the nodes' lower left);
  // bucket (bx, by) holds land_bucket_nodes_[land_bucket_start_[b] … land_bucket_start_[b + 1])
  // with b = by·land_buckets_x_ + bx.
  Vec2 land_origin_{};
  double land_bucket_m_ = 1.0;
  int land_buckets_x_ = 0;
  int land_buckets_y_ = 0;
  std::vector<int> land_bucket_start_;
  std::vector<int> land_bucket_nodes_;
  std::string description_;
};

}  // namespace auvtrack
