// The gridded current: interpolation, time, land, and reading NetCDF files (CF conventions).
#include "sim/gridded_current.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "config/scenario_loader.h"
#include "netcdf_fixtures.h"
#include "sim/current_field.h"
#include "sim/world.h"

namespace auvtrack {
namespace {

using testing::HasSubstr;

constexpr double kEarthRadiusM = 6371000.0;
constexpr double kDegree = kPi / 180.0;

// u = a + b x + c y, v = d + e x + f y on a non-uniform grid.
GriddedCurrent linear_grid(std::vector<double> times = {}, double time_gain = 0.0) {
  const std::vector<double> x{-3.0, -1.0, 0.5, 2.0, 6.0};
  const std::vector<double> y{-2.0, 0.0, 1.0, 4.0};
  std::vector<double> u, v;
  const std::size_t frames = std::max<std::size_t>(1, times.size());
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = times.empty() ? 0.0 : times[f];
    for (double yj : y) {
      for (double xi : x) {
        u.push_back(0.1 + 0.02 * xi - 0.03 * yj + time_gain * t);
        v.push_back(-0.05 + 0.04 * xi + 0.01 * yj - 2.0 * time_gain * t);
      }
    }
  }
  return GriddedCurrent(x, y, std::move(times), u, v, "linear");
}

TEST(GriddedCurrentTest, BilinearIsExactForALinearField) {
  const GriddedCurrent grid = linear_grid();
  EXPECT_TRUE(grid.is_steady());
  for (const Vec2 p :
       {Vec2{-2.5, -1.9}, Vec2{0.0, 0.0}, Vec2{1.7, 3.3}, Vec2{5.9, 0.2}, Vec2{-3.0, 4.0}}) {
    const Vec2 u = grid.velocity(p, grid.at_time(0.0));
    EXPECT_NEAR(u.x, 0.1 + 0.02 * p.x - 0.03 * p.y, 1e-15);
    EXPECT_NEAR(u.y, -0.05 + 0.04 * p.x + 0.01 * p.y, 1e-15);
    // ∂v/∂x − ∂u/∂y = 0.04 + 0.03.
    EXPECT_NEAR(grid.vorticity(p, grid.at_time(0.0)), 0.07, 1e-14);
  }
  // Outside the grid: the nearest edge point's value.
  const Vec2 outside = grid.velocity({10.0, 1.0}, grid.at_time(0.0));
  EXPECT_NEAR(outside.x, 0.1 + 0.02 * 6.0 - 0.03 * 1.0, 1e-15);
}

TEST(GriddedCurrentTest, TheBoundIsTheLargestNodeSpeed) {
  const GriddedCurrent grid = linear_grid();
  double largest = 0.0;
  for (double x : grid.x_m()) {
    for (double y : grid.y_m()) {
      largest = std::max(largest, norm(grid.velocity({x, y}, grid.at_time(0.0))));
    }
  }
  EXPECT_NEAR(grid.max_speed_mps(), largest, 1e-15);
  for (double x = -3.0; x <= 6.0; x += 0.37) {
    for (double y = -2.0; y <= 4.0; y += 0.29) {
      EXPECT_LE(norm(grid.velocity({x, y}, grid.at_time(0.0))), grid.max_speed_mps() + 1e-15);
    }
  }
}

TEST(GriddedCurrentTest, TimeIsInterpolatedLinearlyAndHeldBeyondTheFile) {
  const GriddedCurrent grid = linear_grid({0.0, 100.0, 300.0}, 1e-4);
  EXPECT_FALSE(grid.is_steady());
  const Vec2 p{0.3, 0.7};
  for (double t : {0.0, 50.0, 100.0, 170.0, 300.0}) {
    const Vec2 u = grid.velocity(p, grid.at_time(t));
    EXPECT_NEAR(u.x, 0.1 + 0.02 * p.x - 0.03 * p.y + 1e-4 * t, 1e-15) << t;
    EXPECT_NEAR(u.y, -0.05 + 0.04 * p.x + 0.01 * p.y - 2e-4 * t, 1e-15) << t;
  }
  const GriddedCurrent::TimeWeights w = grid.at_time(250.0);
  EXPECT_EQ(w.frame0, 1);
  EXPECT_EQ(w.frame1, 2);
  EXPECT_DOUBLE_EQ(w.weight1, 0.75);
  EXPECT_NEAR(grid.velocity(p, grid.at_time(400.0)).x, grid.velocity(p, grid.at_time(300.0)).x,
              1e-15);
}

TEST(GriddedCurrentTest, MissingValuesAreLandWithZeroVelocity) {
  const std::vector<double> x{0.0, 1.0, 3.0}, y{0.0, 2.0};
  const double nan = std::nan("");
  const GriddedCurrent grid(x, y, {0.0, 1.0}, {1, 1, nan, 1, 1, 1, 1, 1, 1, 1, 1, 1},
                            {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, nan, 0}, "land");
  ASSERT_EQ(grid.land_nodes().size(), 2u);
  EXPECT_EQ(grid.land_nodes()[0].x, 3.0);
  EXPECT_EQ(grid.land_nodes()[0].y, 0.0);
  EXPECT_EQ(grid.land_nodes()[1].x, 1.0);
  EXPECT_EQ(grid.land_nodes()[1].y, 2.0);
  EXPECT_DOUBLE_EQ(grid.land_radius_m(), 1.0);  // half the largest spacing (2 m)
  // Land in either frame is land in both, with zero velocity.
  EXPECT_EQ(grid.velocity({3.0, 0.0}, grid.at_time(1.0)).x, 0.0);
  EXPECT_EQ(grid.velocity({1.0, 2.0}, grid.at_time(0.0)).x, 0.0);
  EXPECT_EQ(grid.velocity({0.0, 0.0}, grid.at_time(0.0)).x, 1.0);
}

TEST(GriddedCurrentTest, NearestLandNodesAgreeWithABruteForceSearch) {
  // A non-uniform 30 × 25 grid, land at a pseudo-random third of its nodes.
  std::vector<double> x, y;
  for (int i = 0; i < 30; ++i) x.push_back(-15.0 + i + 0.02 * i * i);
  for (int j = 0; j < 25; ++j) y.push_back(-12.0 + 1.1 * j);
  std::vector<double> u(x.size() * y.size(), 0.0);
  std::uint32_t state = 12345;
  const auto next = [&state] { return (state = state * 1664525u + 1013904223u) >> 8; };
  for (double& value : u) {
    if (next() % 3 == 0) value = std::nan("");
  }
  const GriddedCurrent grid(x, y, {}, u, u, "speckled");
  const std::vector<Vec2>& land = grid.land_nodes();
  ASSERT_GT(land.size(), 100u);
  for (int query = 0; query < 400; ++query) {
    // Inside and well outside the grid.
    const Vec2 p{-40.0 + 80.0 * (next() % 10000) / 10000.0,
                 -30.0 + 60.0 * (next() % 10000) / 10000.0};
    for (const double max_distance : {std::numeric_limits<double>::infinity(), 2.5}) {
      std::vector<std::pair<double, int>> all;
      for (int k = 0; k < static_cast<int>(land.size()); ++k) {
        const double d2 = norm_squared(land[k] - p);
        if (d2 <= max_distance * max_distance) all.push_back({d2, k});
      }
      std::sort(all.begin(), all.end());
      for (const std::size_t want : {1u, 3u, 8u}) {
        std::vector<int> out(want, -1);
        const int found = grid.nearest_land_nodes(p, max_distance, out);
        ASSERT_EQ(found, static_cast<int>(std::min(want, all.size())));
        for (int n = 0; n < found; ++n) {
          EXPECT_EQ(out[n], all[n].second) << p.x << ", " << p.y << " #" << n;
        }
      }
    }
  }
  // No land: nothing found.
  const GriddedCurrent dry(x, y, {}, std::vector<double>(u.size(), 0.0),
                           std::vector<double>(u.size(), 0.0), "dry");
  int out = -1;
  EXPECT_EQ(dry.nearest_land_nodes({0.0, 0.0}, 1e9, {&out, 1}), 0);
}

TEST(CfTimeTest, ParsesDatesAndTimesOfDay) {
  EXPECT_EQ(parse_cf_datetime("1970-01-01"), 0.0);
  EXPECT_EQ(parse_cf_datetime("2024-01-01"), 1704067200.0);
  EXPECT_EQ(parse_cf_datetime("2024-01-01 06:30"), 1704067200.0 + 6.5 * 3600);
  EXPECT_EQ(parse_cf_datetime("2024-01-01T06:30:15.5Z"), 1704067200.0 + 6.5 * 3600 + 15.5);
  EXPECT_EQ(parse_cf_datetime("2024-01-01 07:30:00 +01:00"), 1704067200.0 + 6.5 * 3600);
  EXPECT_EQ(parse_cf_datetime("2024-3-1"), 1704067200.0 + (31 + 29) * 86400.0);  // leap year
  EXPECT_EQ(parse_cf_datetime("1950-01-01 00:00:00"), -631152000.0);
  for (const char* bad : {"", "yesterday", "2024-13-01", "2023-02-29", "2024-01-01 25:00",
                          "2024-01-01T06", "2024-01-01 06:00 PST"}) {
    EXPECT_THROW(parse_cf_datetime(bad), GriddedCurrentError) << bad;
  }
}

TEST(CfTimeTest, ParsesUnitsSinceAReference) {
  const CfTimeUnits hours = parse_cf_time_units("hours since 2024-01-01");
  EXPECT_EQ(hours.seconds_per_unit, 3600.0);
  EXPECT_EQ(hours.reference_s, 1704067200.0);
  EXPECT_EQ(parse_cf_time_units("seconds since 1970-01-01 00:00:00").seconds_per_unit, 1.0);
  EXPECT_EQ(parse_cf_time_units("minutes since 1970-01-01").seconds_per_unit, 60.0);
  EXPECT_EQ(parse_cf_time_units("Days since 1950-01-01T00:00:00Z").seconds_per_unit, 86400.0);
  EXPECT_EQ(parse_cf_time_units("days since 1950-01-01T00:00:00Z").reference_s, -631152000.0);
  try {
    parse_cf_time_units("fortnights since 2024-01-01");
    ADD_FAILURE();
  } catch (const GriddedCurrentError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown unit 'fortnights'"));
  }
  EXPECT_THROW(parse_cf_time_units("hours"), GriddedCurrentError);
  EXPECT_THROW(parse_cf_time_units("hours since noon"), GriddedCurrentError);
}

// ---------------------------------------------------------------------------------------------
// Files

// A steady 3×3 metre grid (u = 0.01 + 0.0005 x, v = 0.002 y), edited by the tests.
constexpr std::string_view kMetreGrid = R"(netcdf grid {
dimensions:
	x = 3 ;
	y = 3 ;
variables:
	double x(x) ;
		x:units = "m" ;
		x:standard_name = "projection_x_coordinate" ;
	double y(y) ;
		y:units = "m" ;
		y:standard_name = "projection_y_coordinate" ;
	double u(y, x) ;
		u:units = "m/s" ;
	double v(y, x) ;
		v:units = "m/s" ;
data:
 x = -30, 0, 30 ;
 y = -30, 0, 30 ;
 u = -0.005, 0.01, 0.025, -0.005, 0.01, 0.025, -0.005, 0.01, 0.025 ;
 v = -0.06, -0.06, -0.06, 0, 0, 0, 0.06, 0.06, 0.06 ;
}
)";

constexpr std::string_view kScenarioHead = R"([time]
max_decisions = 20
[auv]
starts_m = [[0.0, 5.0]]
[current]
source = "netcdf"
)";

std::string replaced(std::string_view text, std::string_view from, std::string_view to) {
  std::string out(text);
  const std::size_t at = out.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) out.replace(at, from.size(), to);
  return out;
}

class GriddedCurrentFileTest : public test::NetcdfFiles {
 protected:
  // The error of a scenario reading the grid `cdl` (plus `keys` in [current]).
  std::string error_of(std::string_view cdl, std::string_view keys = "") {
    ncgen("grid", cdl);
    return load_error(std::string(kScenarioHead) + "file = \"grid.nc\"\n" + std::string(keys));
  }
};

TEST_F(GriddedCurrentFileTest, AMetreGridLoadsFromAPathRelativeToTheScenario) {
  ncgen("grid", kMetreGrid);
  const Scenario s = load(std::string(kScenarioHead) + "file = \"grid.nc\"\n");
  ASSERT_TRUE(CurrentField(s).grid());
  EXPECT_EQ(s.current.file, (dir_ / "grid.nc").string());
  const CurrentField field(s);
  EXPECT_TRUE(field.is_steady());
  const Vec2 u = field.velocity({4.0, -7.0}, 0.0);
  EXPECT_NEAR(u.x, 0.01 + 0.0005 * 4.0, 1e-15);
  EXPECT_NEAR(u.y, 0.002 * -7.0, 1e-15);
  EXPECT_DOUBLE_EQ(field.max_drift_mps(), std::hypot(0.025, 0.06));
  // The resolved scenario names the file absolutely and reads back the same.
  const Scenario again = parse_scenario(scenario_to_toml(s), "written");
  EXPECT_EQ(scenario_to_toml(again), scenario_to_toml(s));
}

TEST_F(GriddedCurrentFileTest, VorticesAndBackgroundAreAddedOnTop) {
  ncgen("grid", kMetreGrid);
  const std::string head = std::string(kScenarioHead) + "file = \"grid.nc\"\n";
  const Scenario plain = load(head);
  const Scenario more = load(head + R"(background_mps = [0.01, -0.02]
[[current.vortex]]
centre_m = [3.0, 3.0]
core_radius_m = 2.0
strength_m2ps = 0.5
)");
  Scenario vortex_only = more;
  vortex_only.current.source = CurrentSource::kAnalytic;
  vortex_only.current.file.clear();
  const Vec2 p{1.0, -2.0};
  const Vec2 sum =
      CurrentField(plain).velocity(p, 0.0) + CurrentField(vortex_only).velocity(p, 0.0);
  const Vec2 both = CurrentField(more).velocity(p, 0.0);
  EXPECT_NEAR(both.x, sum.x, 1e-15);
  EXPECT_NEAR(both.y, sum.y, 1e-15);
  EXPECT_NEAR(CurrentField(more).vorticity(p, 0.0),
              CurrentField(plain).vorticity(p, 0.0) + CurrentField(vortex_only).vorticity(p, 0.0),
              1e-15);
}

// The Copernicus/HYCOM-shaped file of tests/data: lon/lat in degrees (latitude descending),
// hours since a date, two depths, shorts with scale_factor, a land patch.
class CopernicusFileTest : public test::NetcdfFiles {
 protected:
  void SetUp() override {
    NetcdfFiles::SetUp();
    const std::filesystem::path root = test::repository_root();
    ASSERT_FALSE(root.empty()) << "set AUVTRACK_SOURCE_DIR to the checkout";
    ncgen("copernicus", test::read_text(root / "tests" / "data" / "copernicus_like.cdl"));
  }

  static constexpr double kLon0 = 10.00035, kLat0 = 43.00025;

  // The file's formula at a point in metres (u = 0.010 + 0.002 i + 0.001 j + 0.005 hours
  // − 0.003 depth_index, v = −0.020 + 0.001 i − 0.002 j + 0.002 hours, with i, j fractional
  // indices from the west and from the north).
  static Vec2 expected(Vec2 p, double hours, int depth) {
    const double lon = kLon0 + p.x / (kEarthRadiusM * std::cos(kLat0 * kDegree)) / kDegree;
    const double lat = kLat0 + p.y / kEarthRadiusM / kDegree;
    const double i = (lon - 10.0) / 0.0001, j = (43.0005 - lat) / 0.0001;
    return {0.010 + 0.002 * i + 0.001 * j + 0.005 * hours - 0.003 * depth,
            -0.020 + 0.001 * i - 0.002 * j + 0.002 * hours};
  }

  std::string scenario(std::string_view extra = "") const {
    return std::string(R"([time]
max_decisions = 100
[auv]
starts_m = [[10.0, 16.0]]
heading_min_rad = 0.0
heading_max_rad = 0.0
[target]
start_m = [-5.0, -5.0]
[current]
source = "netcdf"
file = "copernicus.nc"
origin_lon_lat_deg = [10.00035, 43.00025]
)") + std::string(extra);
  }
};

TEST_F(CopernicusFileTest, LoadsWithLonLatMappedToMetres) {
  const Scenario s = load(scenario());
  const CurrentField loaded(s);
  const GriddedCurrent& grid = *loaded.grid();
  EXPECT_FALSE(grid.is_steady());
  EXPECT_EQ(grid.times_s(), (std::vector<double>{0.0, 3600.0, 7200.0}));
  // x east, y north: ascending after the descending latitudes were reversed.
  EXPECT_NEAR(grid.y_m().front(), -0.00025 * kDegree * kEarthRadiusM, 1e-6);
  EXPECT_NEAR(grid.x_m().back(), 0.00035 * kDegree * kEarthRadiusM * std::cos(kLat0 * kDegree),
              1e-6);
  const CurrentField field(s);
  EXPECT_FALSE(field.is_steady());
  for (const Vec2 p : {Vec2{-10.0, -10.0}, Vec2{3.3, -17.0}, Vec2{-19.0, 12.0}}) {
    for (double t : {0.0, 1800.0, 3600.0}) {
      const Vec2 u = field.velocity(p, t);
      const Vec2 want = expected(p, t / 3600.0, 0);
      EXPECT_NEAR(u.x, want.x, 1e-9) << p.x << " " << p.y << " " << t;
      EXPECT_NEAR(u.y, want.y, 1e-9) << p.x << " " << p.y << " " << t;
    }
  }
  EXPECT_GE(field.max_drift_mps(), 0.029);
}

TEST_F(CopernicusFileTest, DepthIndexAndStartTimeSelectLevelAndInstant) {
  const Scenario s = load(scenario("depth_index = 1\nstart_time = \"2024-01-01T00:30:00\"\n"));
  const CurrentField field(s);
  const Vec2 p{-10.0, -10.0};
  const Vec2 u = field.velocity(p, 0.0);
  const Vec2 want = expected(p, 0.5, 1);
  EXPECT_NEAR(u.x, want.x, 1e-9);
  EXPECT_NEAR(u.y, want.y, 1e-9);
}

TEST_F(CopernicusFileTest, TheLandPatchIsAnObstacle) {
  const Scenario s = load(scenario());
  const CurrentField loaded(s);
  const GriddedCurrent& grid = *loaded.grid();
  // The patch's 4 nodes lie at the north-east corner (one inside the reach of the arena).
  ASSERT_FALSE(grid.land_nodes().empty());
  for (const Vec2 node : grid.land_nodes()) {
    EXPECT_GT(node.x, 20.0);
    EXPECT_GT(node.y, 16.0);
  }
  // An AUV heading east along y = 16 at 0.1 m/s (plus the eastward current) runs into it.
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 1, state);
  const std::vector<double> straight{0.0};
  int first_contact = -1;
  for (int step = 0; step < 100 && first_contact < 0; ++step) {
    step_world(model, state, straight);
    if (state.contacts[0].with_obstacle) first_contact = step;
  }
  ASSERT_GT(first_contact, 0);
  const double reach = grid.land_radius_m() + s.auv.safety_radius_m;
  double nearest = 1e9;
  for (const Vec2 node : grid.land_nodes()) {
    nearest = std::min(nearest, norm(state.auvs[0].position_m - node));
  }
  EXPECT_LT(nearest, reach);
  EXPECT_GT(nearest, reach - 0.2);  // caught within the decision it came into reach
}

TEST_F(CopernicusFileTest, AStartOnLandIsRefused) {
  const std::string text =
      replaced(scenario(), "starts_m = [[10.0, 16.0]]", "starts_m = [[19.0, 18.0]]");
  std::string error;
  try {
    load(text);
  } catch (const ConfigError& e) {
    error = e.what();
  }
  EXPECT_THAT(error, HasSubstr("auv.starts_m[0]"));
  EXPECT_THAT(error, HasSubstr("is on land"));
}

TEST_F(CopernicusFileTest, AnEpisodeBeyondTheFilesTimesIsRefused) {
  const std::string error = load_error(replaced(scenario("start_time = \"2024-01-01T01:59:00\"\n"),
                                                "max_decisions = 100", "max_decisions = 100"));
  EXPECT_THAT(error, HasSubstr("copernicus.nc"));
  EXPECT_THAT(error, HasSubstr("time axis 'time' covers"));
  EXPECT_THAT(error, HasSubstr("does not contain the episode [0, 100] s"));
  EXPECT_THAT(load_error(scenario("start_time = \"2023-12-31T23:59:00\"\n")),
              HasSubstr("does not contain the episode"));
}

TEST_F(CopernicusFileTest, TheGridMustCoverTheArena) {
  const std::string error = load_error("[arena]\nhalf_width_m = 30.0\n" + scenario());
  EXPECT_THAT(error, HasSubstr("current.file"));
  EXPECT_THAT(error, HasSubstr("does not contain the arena |x|, |y| <= 30 m"));
  EXPECT_THAT(error, HasSubstr("origin_lon_lat_deg"));
}

// Every malformed file or setting: the message names the file, the variable and the problem.
struct FileErrorCase {
  const char* name;
  std::string cdl;
  std::string keys;
  std::vector<std::string> fragments;
};

void PrintTo(const FileErrorCase& c, std::ostream* os) { *os << c.name; }

class GriddedCurrentErrorTest : public GriddedCurrentFileTest,
                                public testing::WithParamInterface<FileErrorCase> {};

TEST_P(GriddedCurrentErrorTest, NamesTheFileAndTheProblem) {
  const FileErrorCase& c = GetParam();
  const std::string error = error_of(c.cdl, c.keys);
  ASSERT_FALSE(error.empty());
  EXPECT_THAT(error, HasSubstr("current.file"));
  EXPECT_THAT(error, HasSubstr("grid.nc"));
  for (const std::string& fragment : c.fragments) EXPECT_THAT(error, HasSubstr(fragment));
}

std::string g(std::string_view from, std::string_view to) { return replaced(kMetreGrid, from, to); }

std::string edit(std::string_view text,
                 std::initializer_list<std::pair<std::string_view, std::string_view>> edits) {
  std::string out(text);
  for (const auto& [from, to] : edits) out = replaced(out, from, to);
  return out;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, GriddedCurrentErrorTest,
    testing::Values(
        FileErrorCase{"MissingConfiguredVariable",
                      std::string(kMetreGrid),
                      "u_variable = \"water_u\"\n",
                      {"no variable 'water_u' (current.u_variable)"}},
        FileErrorCase{"NoVelocityFound",
                      edit(kMetreGrid, {{"double v(y, x) ;", "double vv(y, x) ;"},
                                        {"v:units", "vv:units"},
                                        {" v = ", " vv = "}}),
                      "",
                      {"northward_sea_water_velocity", "none is named v, vo or water_v",
                       "current.v_variable"}},
        FileErrorCase{"TwoStandardNames",
                      edit(kMetreGrid, {{"u:units = \"m/s\" ;",
                                         "u:units = \"m/s\" ; u:standard_name = "
                                         "\"eastward_sea_water_velocity\" ;"},
                                        {"v:units = \"m/s\" ;",
                                         "v:units = \"m/s\" ; v:standard_name = "
                                         "\"eastward_sea_water_velocity\" ;"}}),
                      "",
                      {"both have standard_name eastward_sea_water_velocity"}},
        FileErrorCase{"NonMonotonicAxis",
                      g("x = -30, 0, 30", "x = -30, 31, 30"),
                      "",
                      {"axis 'x' is not strictly monotonic (at index 2)"}},
        FileErrorCase{"UnknownAxisUnits",
                      g("x:units = \"m\"", "x:units = \"furlongs\""),
                      "",
                      {"axis variable 'x': unknown units 'furlongs'"}},
        FileErrorCase{
            "NoAxisUnits", g("x:units = \"m\" ;", ""), "", {"axis variable 'x' has no units"}},
        FileErrorCase{"UnknownVelocityUnits",
                      g("u:units = \"m/s\"", "u:units = \"knots\""),
                      "",
                      {"variable 'u': unknown units 'knots'"}},
        FileErrorCase{"MixedDegreesAndMetres",
                      g("y:units = \"m\"", "y:units = \"degrees_north\""),
                      "",
                      {"mix degrees and metres"}},
        FileErrorCase{"GridTooSmall",
                      g("x = -30, 0, 30", "x = -10, 0, 10"),
                      "",
                      {"the grid covers x in [-10, 10] m", "arena |x|, |y| <= 20 m"}},
        FileErrorCase{"DifferentDimensions",
                      g("double v(y, x)", "double v(x, y)"),
                      "",
                      {"variables 'u' and 'v' have different dimensions"}},
        FileErrorCase{"UnknownDimension",
                      edit(kMetreGrid, {{"y = 3 ;", "y = 3 ;\n\tband = 2 ;"},
                                        {"double u(y, x) ;", "double u(y, x, band) ;"},
                                        {"double v(y, x) ;", "double v(y, x, band) ;"},
                                        {" u = ", " u = 0, 0, 0, 0, 0, 0, 0, 0, 0, "},
                                        {" v = ", " v = 0, 0, 0, 0, 0, 0, 0, 0, 0, "}}),
                      "",
                      {"cannot tell which axis dimension 'band' is"}},
        FileErrorCase{
            "OnePointAxis",
            edit(kMetreGrid, {{"x = 3 ;", "x = 1 ;"},
                              {"x = -30, 0, 30", "x = 0"},
                              {"u = -0.005, 0.01, 0.025, -0.005, 0.01, 0.025,", "u = 0.01, 0.01,"},
                              {"v = -0.06, -0.06, -0.06, 0, 0, 0,", "v = 0, 0,"},
                              {"0.06, 0.06, 0.06 ;", "0.06 ;"},
                              {"-0.005, 0.01, 0.025 ;", "0.01 ;"}}),
            "",
            {"axis 'x' has 1 point(s)"}},
        FileErrorCase{
            "TwoDimensionalCoordinate",
            edit(kMetreGrid, {{"double x(x) ;", "double x(y, x) ;"},
                              {"x = -30, 0, 30 ;", "x = -30, 0, 30, -30, 0, 30, -30, 0, 30 ;"}}),
            "",
            {"coordinate variable 'x' must be 1-D"}},
        FileErrorCase{"DepthIndexWithoutDepth",
                      std::string(kMetreGrid),
                      "depth_index = 2\n",
                      {"current.depth_index = 2 but variable 'u' has no depth axis"}},
        FileErrorCase{"StartTimeWithoutTime",
                      std::string(kMetreGrid),
                      "start_time = \"2024-01-01\"\n",
                      {"current.start_time is set but variable 'u' has no time axis"}}),
    [](const testing::TestParamInfo<FileErrorCase>& info) { return std::string(info.param.name); });

TEST_F(GriddedCurrentFileTest, AFileThatIsNotNetcdfIsRefused) {
  std::ofstream(dir_ / "grid.nc") << "not a NetCDF file\n";
  const std::string error = load_error(std::string(kScenarioHead) + "file = \"grid.nc\"\n");
  EXPECT_THAT(error, HasSubstr("grid.nc: cannot open as NetCDF"));
}

TEST_F(GriddedCurrentFileTest, AMissingFileIsRefused) {
  const std::string error = load_error(std::string(kScenarioHead) + "file = \"absent.nc\"\n");
  EXPECT_THAT(error, HasSubstr("current.file"));
  EXPECT_THAT(error, HasSubstr("absent.nc: cannot open: No such file"));
}

TEST_F(GriddedCurrentFileTest, TheKeysMustAgreeWithTheSource) {
  EXPECT_THAT(load_error(kScenarioHead),
              HasSubstr("current.file: must name a NetCDF file when current.source = \"netcdf\""));
  EXPECT_THAT(load_error("[auv]\nstarts_m = [[0.0, 5.0]]\n[current]\nfile = \"grid.nc\"\n"),
              HasSubstr("current.file: is set but current.source is \"analytic\""));
  Scenario s;
  s.auv.starts_m = {{1.0, 1.0}};
  s.current.source = CurrentSource::kNetcdf;
  EXPECT_THROW(validate_scenario(s), ConfigError);
  // The world model reads the grid itself (through io/'s cache): the same error.
  EXPECT_THROW(CurrentField{s}, ConfigError);
}

TEST_F(GriddedCurrentFileTest, ValidationChecksTheGridAgainstAScenarioChangedInCode) {
  ncgen("grid", kMetreGrid);
  Scenario s = load(std::string(kScenarioHead) + "file = \"grid.nc\"\n");
  validate_scenario(s);
  Scenario wider = s;
  wider.arena_half_width_m = 31.0;
  EXPECT_THAT(test::config_error_message([&] { validate_scenario(wider); }),
              HasSubstr("current.file: " + s.current.file +
                        ": the grid covers x in [-30, 30] m, y in [-30, 30] m, which does not "
                        "contain the arena |x|, |y| <= 31 m"));
  Scenario analytic = s;
  analytic.current.source = CurrentSource::kAnalytic;
  EXPECT_THAT(test::config_error_message([&] { validate_scenario(analytic); }),
              HasSubstr("current.file: is set but current.source is \"analytic\""));
}

// A time axis (hours since a date) with packed shorts and fill values, in metres.
constexpr std::string_view kTimeGrid = R"(netcdf timed {
dimensions:
	time = 2 ;
	y = 2 ;
	x = 2 ;
variables:
	double time(time) ;
		time:units = "UNITS" ;
	float x(x) ;
		x:units = "km" ;
	float y(y) ;
		y:units = "km" ;
	short water_u(time, y, x) ;
		water_u:units = "m/s" ;
		water_u:scale_factor = 0.002 ;
		water_u:add_offset = 0.1 ;
		water_u:_FillValue = -30000s ;
	short water_v(time, y, x) ;
		water_v:units = "cm/s" ;
		water_v:missing_value = 999s ;
data:
 time = 0, 6 ;
 x = -1, 1 ;
 y = -1, 1 ;
 water_u = 0, 10, 20, 30, 5, 15, 25, 35 ;
 water_v = 1, 2, 3, 4, 5, 6, 7, 8 ;
}
)";

TEST_F(GriddedCurrentFileTest, ScaleFactorOffsetUnitsAndTimeUnits) {
  ncgen("grid", replaced(kTimeGrid, "UNITS", "hours since 2024-06-01 12:00"));
  const Scenario s = load(std::string(kScenarioHead) + "file = \"grid.nc\"\n");
  const CurrentField loaded(s);
  const GriddedCurrent& grid = *loaded.grid();
  EXPECT_EQ(grid.times_s(), (std::vector<double>{0.0, 6 * 3600.0}));
  EXPECT_EQ(grid.x_m(), (std::vector<double>{-1000.0, 1000.0}));
  const CurrentField field(s);
  // At the south-west node: raw 0 → 0.1 m/s; raw 1 cm/s → 0.01 m/s; 3 h later halfway.
  const Vec2 sw = field.velocity({-1000.0, -1000.0}, 0.0);
  EXPECT_NEAR(sw.x, 0.1, 1e-15);
  EXPECT_NEAR(sw.y, 0.01, 1e-15);
  const Vec2 later = field.velocity({-1000.0, -1000.0}, 3 * 3600.0);
  EXPECT_NEAR(later.x, 0.1 + 0.002 * 2.5, 1e-15);
  EXPECT_NEAR(later.y, 0.03, 1e-15);
}

TEST_F(GriddedCurrentFileTest, FillAndMissingValuesAreLand) {
  std::string cdl = replaced(kTimeGrid, "UNITS", "seconds since 2024-06-01");
  cdl = replaced(cdl, "water_u = 0, 10, 20, 30,", "water_u = 0, 10, -30000, 30,");
  cdl = replaced(cdl, "water_v = 1, 2, 3, 4, 5, 6, 7, 8", "water_v = 1, 2, 3, 4, 5, 999, 7, 8");
  cdl = replaced(cdl, "time = 0, 6", "time = 0, 100000");
  ncgen("grid", cdl);
  const Scenario s =
      load("[arena]\nhalf_width_m = 900.0\n" + std::string(kScenarioHead) + "file = \"grid.nc\"\n");
  const CurrentField loaded(s);
  const std::vector<Vec2>& land = loaded.grid()->land_nodes();
  ASSERT_EQ(land.size(), 2u);
  EXPECT_EQ(land[0].x, 1000.0);  // node (i = 1, j = 0): v missing in frame 1
  EXPECT_EQ(land[0].y, -1000.0);
  EXPECT_EQ(land[1].x, -1000.0);  // node (i = 0, j = 1): u filled in frame 0
  EXPECT_EQ(land[1].y, 1000.0);
  EXPECT_DOUBLE_EQ(loaded.grid()->land_radius_m(), 1000.0);
}

TEST_F(GriddedCurrentFileTest, BadTimeAxesAreRefused) {
  EXPECT_THAT(error_of(replaced(kTimeGrid, "UNITS", "hours after 2024-06-01")),
              HasSubstr("time axis 'time': time units 'hours after 2024-06-01' are not"));
  EXPECT_THAT(error_of(replaced(kTimeGrid, "UNITS", "weeks since 2024-06-01")),
              HasSubstr("unknown unit 'weeks'"));
  EXPECT_THAT(error_of(replaced(replaced(kTimeGrid, "UNITS", "hours since 2024-06-01"),
                                "time = 0, 6", "time = 6, 0")),
              HasSubstr("time axis 'time' is not strictly increasing (at index 1)"));
  EXPECT_THAT(
      error_of(replaced(kTimeGrid, "UNITS", "hours since 2024-06-01"), "start_time = \"noon\"\n"),
      HasSubstr("current.start_time: 'noon' is not a date"));
  EXPECT_THAT(error_of(replaced(kTimeGrid, "time:units = \"UNITS\" ;",
                                "time:units = \"hours since 2024-06-01\" ; time:calendar = "
                                "\"360_day\" ;")),
              HasSubstr("calendar '360_day' is not supported"));
}

}  // namespace
}  // namespace auvtrack
