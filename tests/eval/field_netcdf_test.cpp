// `auvtrack field --format netcdf`: a CF file that source = "netcdf" reads back.
#include "eval/field_netcdf.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "core/atomic_file.h"
#include "sim/current_field.h"
#include "sim/gridded_current.h"
#include "sim/world.h"

namespace auvtrack {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

class FieldNetcdfTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) /
           (std::string("auvtrack_field_nc_") +
            testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `base` with its vortices replaced by the gridded current of `file`.
  static Scenario from_file(const Scenario& base, const fs::path& file) {
    Scenario s = base;
    s.current.vortices.clear();
    s.current.background_mps = {};
    s.current.model = CurrentModel::kLambOseen;
    s.current.source = CurrentSource::kNetcdf;
    s.current.file = file.string();
    return parse_scenario(scenario_to_toml(s), "round trip");
  }

  fs::path dir_;
};

std::string text_attribute(int id, int var, const char* name) {
  std::size_t length = 0;
  if (nc_inq_attlen(id, var, name, &length) != NC_NOERR) return "";
  std::string value(length, '\0');
  nc_get_att_text(id, var, name, value.data());
  return value;
}

TEST_F(FieldNetcdfTest, WritesACfFileThatReadsBackNodeForNode) {
  const Scenario paper = load_scenario("paper");
  const fs::path path = dir_ / "paper.nc";
  write_field_netcdf(path, paper, {.grid = 9});
  int id = -1;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &id), NC_NOERR);
  EXPECT_EQ(text_attribute(id, NC_GLOBAL, "Conventions"), "CF-1.8");
  int u = -1, x = -1, t = -1;
  ASSERT_EQ(nc_inq_varid(id, "u", &u), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(id, "x", &x), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(id, "time", &t), NC_NOERR);
  EXPECT_EQ(text_attribute(id, u, "standard_name"), "eastward_sea_water_velocity");
  EXPECT_EQ(text_attribute(id, u, "units"), "m s-1");
  EXPECT_EQ(text_attribute(id, x, "units"), "m");
  EXPECT_EQ(text_attribute(id, t, "units"), "seconds since 1970-01-01 00:00:00");
  nc_close(id);

  const Scenario back = from_file(paper, path);
  const CurrentField original(paper), read(back);
  EXPECT_TRUE(read.is_steady());
  for (int row = 0; row < 9; ++row) {
    for (int col = 0; col < 9; ++col) {
      const Vec2 p{-20.0 + 5.0 * col, -20.0 + 5.0 * row};
      EXPECT_EQ(read.velocity(p, 0.0).x, original.velocity(p, 0.0).x);
      EXPECT_EQ(read.velocity(p, 0.0).y, original.velocity(p, 0.0).y);
    }
  }
  EXPECT_EQ(fs::directory_iterator(dir_)->path(), path);  // no temporary left behind
}

TEST_F(FieldNetcdfTest, AnUnsteadyFieldKeepsItsTimes) {
  Scenario gyre = load_scenario("paper");
  gyre.current.vortices.clear();
  gyre.current.model = CurrentModel::kDoubleGyre;
  gyre.time.max_decisions = 40;
  const fs::path path = dir_ / "gyre.nc";
  write_field_netcdf(path, gyre, {.grid = 41, .time_steps = 5, .time_step_s = 10.0});
  const Scenario back = from_file(gyre, path);
  EXPECT_EQ(CurrentField(back).grid()->times_s(), (std::vector<double>{0, 10, 20, 30, 40}));
  const CurrentField original(gyre), read(back);
  EXPECT_FALSE(read.is_steady());
  for (double t : {0.0, 20.0, 40.0}) {
    EXPECT_EQ(read.velocity({-10.0, 5.0}, t).x, original.velocity({-10.0, 5.0}, t).x) << t;
  }
  // Between the samples: linear in time, close to the analytic flow.
  EXPECT_NEAR(read.velocity({-10.0, 5.0}, 15.0).y, original.velocity({-10.0, 5.0}, 15.0).y, 2e-3);
  // An episode longer than the file is refused.
  gyre.time.max_decisions = 41;
  EXPECT_THROW(from_file(gyre, path), ConfigError);
}

// Trajectories of the AUVs and the target under fixed yaw rates, after `decisions`.
std::vector<Vec2> final_positions(const Scenario& s, int decisions) {
  const WorldModel model(s);
  WorldState state;
  reset_world(model, 7, state);
  const std::vector<double> yaw{0.1, -0.08, 0.06};
  for (int k = 0; k < decisions; ++k) step_world(model, state, yaw);
  std::vector<Vec2> out{state.target.position_m};
  for (const VehicleState& auv : state.auvs) out.push_back(auv.position_m);
  return out;
}

TEST_F(FieldNetcdfTest, TheRoundTripErrorFallsWithRefinement) {
  Scenario paper = load_scenario("paper");
  paper.time.max_decisions = 300;
  const std::vector<Vec2> reference = final_positions(paper, 300);
  std::vector<double> errors;
  for (int grid : {21, 81}) {  // 2 m and 0.5 m
    const fs::path path = dir_ / fmt::format("paper_{}.nc", grid);
    write_field_netcdf(path, paper, {.grid = grid});
    const std::vector<Vec2> positions = final_positions(from_file(paper, path), 300);
    double error = 0.0;
    for (std::size_t k = 0; k < positions.size(); ++k) {
      error = std::max(error, norm(positions[k] - reference[k]));
    }
    errors.push_back(error);
  }
  EXPECT_GT(errors[0], 0.0);
  EXPECT_LT(errors[1], 0.25 * errors[0]);  // second order: 16× for a 4× finer grid
  EXPECT_LT(errors[1], 0.05);
}

TEST_F(FieldNetcdfTest, BadRequestsLeaveNoFile) {
  const Scenario paper = load_scenario("paper");
  const fs::path path = dir_ / "bad.nc";
  EXPECT_THROW(write_field_netcdf(path, paper, {.grid = 1}), std::invalid_argument);
  EXPECT_THROW(write_field_netcdf(path, paper, {.grid = 3, .start_time_s = -1.0}),
               std::invalid_argument);
  EXPECT_THROW(write_field_netcdf(path, paper, {.grid = 3, .time_steps = 0}),
               std::invalid_argument);
  EXPECT_THROW(write_field_netcdf(path, paper, {.grid = 3, .time_steps = 2, .time_step_s = 0.0}),
               std::invalid_argument);
  EXPECT_THROW(write_field_netcdf(path, paper, {.grid = 4001, .time_steps = 100}),
               std::invalid_argument);
  EXPECT_THROW(write_field_netcdf(dir_ / "no" / "such.nc", paper, {.grid = 3}), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir_));
  EXPECT_EQ(live_temp_file_count(), 0);
}

// Issue 27, defect 7: times whose steps are lost in rounding (1 + 1e-300 s is 1 s; 1e17 + 1 s
// is 1e17 s) are refused instead of written into a file the reader refuses; what is written
// reads back.
TEST_F(FieldNetcdfTest, Defect7_TimesTheReaderWouldRefuseAreNotWritten) {
  const Scenario paper = load_scenario("paper");
  const fs::path path = dir_ / "times.nc";
  for (const auto& [start, step] : {std::pair{1.0, 1e-300}, std::pair{1e17, 1.0}}) {
    try {
      write_field_netcdf(path, paper,
                         {.grid = 3, .start_time_s = start, .time_steps = 3, .time_step_s = step});
      ADD_FAILURE() << start << " + k·" << step << " was written";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), testing::HasSubstr("field times"));
      EXPECT_THAT(e.what(), testing::HasSubstr("not strictly increasing (at index 1"));
    }
  }
  EXPECT_TRUE(fs::is_empty(dir_));
  // The largest start whose unit steps are still distinct doubles: written and read back.
  Scenario gyre = paper;
  gyre.time.max_decisions = 1;
  write_field_netcdf(path, gyre,
                     {.grid = 3, .start_time_s = 1e15, .time_steps = 3, .time_step_s = 100.0});
  EXPECT_EQ(CurrentField(from_file(gyre, path)).grid()->times_s(),
            (std::vector<double>{0, 100, 200}));
}

}  // namespace
}  // namespace auvtrack
