#include "report/figures.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "control/policy.h"
#include "eval/evaluate.h"
#include "report/gnuplot.h"
#include "report_test_util.h"
#include "sim/current_field.h"

namespace auvtrack::report {
namespace {

namespace fs = std::filesystem;
using testing::data_rows;
using testing::error_of;
using testing::file_names;
using testing::read_text;
using testing::ScopedEnv;
using testing::ScratchDir;
using testing::write_text;

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

const char* kTwoAuvScenario = R"(name = "two"
[time]
max_decisions = 40
[auv]
starts_m = [[4.0, 4.0], [4.0, 3.0]]
)";

const char* kTwoAuvTrajectory =
    "step,t,vehicle,x,y,heading\n"
    "0,0,target,0,0,0\n0,0,auv0,4,4,3\n0,0,auv1,4,3,3\n"
    "1,1,target,0.1,0,0\n1,1,auv0,3.9,4,3\n1,1,auv1,3.9,3,3\n"
    "2,2,target,0.2,0.05,0\n2,2,auv0,3.8,4,3\n2,2,auv1,3.8,3,3\n";

Trajectory two_auv_trajectory() {
  std::istringstream in(kTwoAuvTrajectory);
  return parse_trajectory_csv(in, "two.csv");
}

// Every test that checks scripts and data uses the stand-in gnuplot: fast, and independent of
// whether gnuplot is installed; the Real* tests run the real one.
class ReportFiguresTest : public ::testing::Test {
 protected:
  ReportFiguresTest()
      : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()),
        fake_("AUVTRACK_GNUPLOT", testing::write_fake_gnuplot(dir_.path()).string()) {
    fs::create_directory(dir_ / "out");
  }
  fs::path out(const std::string& name) const { return dir_ / "out" / name; }
  ScratchDir dir_;
  ScopedEnv fake_;
};

// ---------------------------------------------------------------------------------------------
// trajectory CSV

TEST(ReportTrajectoryCsvTest, ReadsEveryVehicle) {
  const Trajectory t = two_auv_trajectory();
  ASSERT_EQ(t.target.size(), 3u);
  ASSERT_EQ(t.auvs.size(), 2u);
  EXPECT_EQ(t.last_step(), 2);
  EXPECT_EQ(t.target[2].position_m.x, 0.2);
  EXPECT_EQ(t.target[2].position_m.y, 0.05);
  EXPECT_EQ(t.auvs[1][1].position_m.x, 3.9);
  EXPECT_EQ(t.auvs[1][1].heading_rad, 3.0);
  EXPECT_EQ(t.auvs[0][2].time_s, 2.0);
}

TEST(ReportTrajectoryCsvTest, ErrorsNameTheLine) {
  auto parse = [](const std::string& text) {
    return error_of([&] {
      std::istringstream in(text);
      parse_trajectory_csv(in, "t.csv");
    });
  };
  EXPECT_CONTAINS(parse("x,y\n"), "t.csv:1: expected the header 'step,t,vehicle,x,y,heading'");
  EXPECT_CONTAINS(parse(""), "t.csv: empty file");
  const std::string header = "step,t,vehicle,x,y,heading\n";
  EXPECT_CONTAINS(parse(header + "0,0,target,0,0,0\n1,1,auv0,0,0,0\n"),
                  "t.csv:3: auv0: expected step 0");
  EXPECT_CONTAINS(parse(header + "0,0,boat,0,0,0\n"), "t.csv:2: vehicle must be target or auv<i>");
  EXPECT_CONTAINS(parse(header + "0,0,target,zero,0,0\n"), "t.csv:2: x: expected a finite number");
  EXPECT_CONTAINS(parse(header + "0,0,target,0,0\n"), "t.csv:2: expected 6 comma-separated");
  EXPECT_CONTAINS(parse(header + "0,0,target,0,0,0\n0,0,auv0,0,0,0\n1,1,target,0,0,0\n"),
                  "t.csv: auv0 has 1 rows but the target has 2");
  EXPECT_CONTAINS(parse(header), "no target rows");
}

TEST_F(ReportFiguresTest, TrajectoryMustMatchTheScenario) {
  EXPECT_CONTAINS(error_of([&] {
                    draw_trajectory_figure(load_scenario("paper"), two_auv_trajectory(),
                                           out("t.png"));
                  }),
                  "the trajectory has 2 AUVs but scenario 'paper' has 3");
  EXPECT_TRUE(file_names(dir_ / "out").empty());
}

// ---------------------------------------------------------------------------------------------
// Fig. 2

TEST_F(ReportFiguresTest, FieldFigureData) {
  const Scenario paper = load_scenario("paper");
  draw_field_figure(paper, 0.0, 5, out("field.png"));
  EXPECT_EQ(file_names(dir_ / "out"),
            (std::vector<std::string>{"field.arrows.dat", "field.field.dat", "field.gp",
                                      "field.obstacles.dat", "field.png", "field.svg",
                                      "field.vortices.dat"}));
  const std::vector<std::string> grid = data_rows(out("field.field.dat"));
  ASSERT_EQ(grid.size(), 25u);
  EXPECT_EQ(grid.front().substr(0, 7), "-20 -20");
  EXPECT_EQ(grid.back().substr(0, 5), "20 20");
  const double centre_speed = norm(CurrentField(paper.current).velocity({0.0, 0.0}, 0.0));
  EXPECT_EQ(grid[12], "0 0 " + data_number(centre_speed));
  const double corner_speed = norm(CurrentField(paper.current).velocity({10.0, -20.0}, 0.0));
  EXPECT_EQ(grid[3], "10 -20 " + data_number(corner_speed));
  EXPECT_EQ(data_rows(out("field.obstacles.dat")), (std::vector<std::string>{"7 8 1.85"}));
  const std::vector<std::string> vortices = data_rows(out("field.vortices.dat"));
  ASSERT_EQ(vortices.size(), 3u);
  EXPECT_EQ(vortices[0], "15.7 1 0.4 0.02");
  EXPECT_EQ(data_rows(out("field.arrows.dat")).size(),
            static_cast<std::size_t>(kFieldArrowsPerSide * kFieldArrowsPerSide));

  const std::string script = read_text(out("field.gp"));
  EXPECT_CONTAINS(script, "gnuplot field.gp");
  EXPECT_CONTAINS(script, "set output 'field.png'");
  EXPECT_CONTAINS(script, "set output 'field.svg'");
  EXPECT_CONTAINS(script, "'field.field.dat' using 1:2:3 with image");
  EXPECT_CONTAINS(script, "'field.obstacles.dat' using 1:2:3 with circles");
  EXPECT_CONTAINS(script, "set xrange [-20:20]");
  EXPECT_EQ(script.find(dir_.path().string()), std::string::npos) << "paths must be relative";
}

TEST_F(ReportFiguresTest, FieldFigureFollowsDriftingVortices) {
  Scenario s = parse_scenario(std::string(kTwoAuvScenario) + R"(
[[current.vortex]]
centre_m = [1.0, 2.0]
core_radius_m = 1.0
strength_m2ps = 0.5
drift_mps = [0.1, 0.0]
viscosity_m2ps = 0.01
)",
                              "drift.toml");
  draw_field_figure(s, 10.0, 3, out("f.png"));
  EXPECT_EQ(data_rows(out("f.vortices.dat")),
            (std::vector<std::string>{"2 2 " + data_number(std::sqrt(1.4)) + " 0.5"}));
  EXPECT_FALSE(fs::exists(out("f.obstacles.dat")));  // the scenario has none
  EXPECT_EQ(data_rows(out("f.field.dat")).size(), 9u);
}

TEST_F(ReportFiguresTest, FieldFigureDrawsAMovingObstacleWhereItIsThen) {
  Scenario s = load_scenario("paper");
  s.obstacles[0].velocity_mps = {0.1, -0.2};
  draw_field_figure(s, 10.0, 3, out("f.png"));
  EXPECT_EQ(data_rows(out("f.obstacles.dat")), (std::vector<std::string>{"8 6 1.85"}));
}

TEST_F(ReportFiguresTest, FieldFigureArguments) {
  const Scenario paper = load_scenario("paper");
  EXPECT_THROW(draw_field_figure(paper, 0.0, 1, out("f.png")), std::invalid_argument);
  EXPECT_THROW(draw_field_figure(paper, -1.0, 5, out("f.png")), std::invalid_argument);
  EXPECT_CONTAINS(error_of([&] { draw_field_figure(paper, 0.0, 5, out("f.jpg")); }),
                  "must be a file name ending in .png");
  EXPECT_CONTAINS(error_of([&] { draw_field_figure(paper, 0.0, 5, out("no/f.png")); }),
                  "does not exist");
  EXPECT_TRUE(file_names(dir_ / "out").empty());
}

TEST_F(ReportFiguresTest, MissingGnuplotLeavesNothing) {
  ScopedEnv missing("AUVTRACK_GNUPLOT", "/nonexistent");
  const std::string message =
      error_of([&] { draw_field_figure(load_scenario("paper"), 0.0, 5, out("f.png")); });
  EXPECT_CONTAINS(message, "gnuplot not found");
  EXPECT_CONTAINS(message, "install the Debian package gnuplot-nox (apt-get install gnuplot-nox)");
  EXPECT_TRUE(file_names(dir_ / "out").empty());
}

// ---------------------------------------------------------------------------------------------
// Fig. 3

TEST_F(ReportFiguresTest, TrajectoryFigureData) {
  const Scenario s = parse_scenario(kTwoAuvScenario, "two.toml");
  write_text(dir_ / "two.csv", kTwoAuvTrajectory);
  draw_trajectory_figure(s, dir_ / "two.csv", out("traj.png"));
  EXPECT_EQ(
      file_names(dir_ / "out"),
      (std::vector<std::string>{"traj.field.dat", "traj.gp", "traj.markers.dat", "traj.paths.dat",
                                "traj.png", "traj.standoff.dat", "traj.svg"}));
  const std::vector<std::string> paths = data_rows(out("traj.paths.dat"));
  ASSERT_EQ(paths.size(), 9u);
  EXPECT_EQ(paths[0], "0 0 0 0");
  EXPECT_EQ(paths[2], "2 0.2 0.05 0");
  EXPECT_EQ(paths[3], "0 4 4 3");
  EXPECT_EQ(paths[8], "2 3.8 3 3");
  EXPECT_EQ(data_rows(out("traj.markers.dat")),
            (std::vector<std::string>{"target 0 0 0.2 0.05", "auv0 4 4 3.8 4", "auv1 4 3 3.8 3"}));
  EXPECT_EQ(data_rows(out("traj.standoff.dat")), (std::vector<std::string>{"0.2 0.05 2"}));
  const std::string script = read_text(out("traj.gp"));
  EXPECT_CONTAINS(script, "'traj.paths.dat' index 0 using 2:3 with lines lt 1 title 'target'");
  EXPECT_CONTAINS(script, "'traj.paths.dat' index 2 using 2:3 with lines lt 3 title 'AUV 2'");
  EXPECT_CONTAINS(script, "set linetype 1 lc rgb '#2ca02c' lw 3");
  EXPECT_CONTAINS(script, "standoff circle r0 = 2 m");
  EXPECT_EQ(data_rows(out("traj.field.dat")).size(), 61u * 61u);
}

// ---------------------------------------------------------------------------------------------
// Fig. 4

TEST(ReportMovingAverageTest, TrailingWindowSkipsNaN) {
  const std::vector<double> v = {1, 2, 3, 4, std::nan(""), 6};
  const std::vector<double> m = trailing_moving_average(v, 3);
  const std::vector<double> expected = {1, 1.5, 2, 3, 3.5, 5};
  ASSERT_EQ(m.size(), expected.size());
  for (std::size_t k = 0; k < m.size(); ++k) EXPECT_DOUBLE_EQ(m[k], expected[k]) << k;
  EXPECT_EQ(trailing_moving_average(v, 1)[3], 4.0);
  EXPECT_TRUE(std::isnan(trailing_moving_average(v, 1)[4]));
  EXPECT_THROW(trailing_moving_average(v, 0), std::invalid_argument);
}

void write_runs(const fs::path& dir) {
  fs::create_directories(dir / "runs" / "masac-seed1");
  fs::create_directories(dir / "runs" / "masac-seed2");
  fs::create_directories(dir / "runs" / "mappo-seed1");
  fs::create_directories(dir / "runs" / "notes");
  write_text(dir / "runs" / "masac-seed1" / "metrics.csv",
             "episode,return,system_success,alpha\n1,1,0,0.5\n2,2,0,0.5\n3,3,1,0.5\n4,4,1,\n");
  write_text(dir / "runs" / "masac-seed2" / "metrics.csv",
             "episode,return,system_success,alpha\n1,3,0,0.5\n2,4,1,0.5\n3,5,1,0.5\n4,6,1,0.5\n");
  write_text(dir / "runs" / "mappo-seed1" / "metrics.csv",
             "episode,return,system_success\n1,10,0\n2,20,1\n");
}

TEST_F(ReportFiguresTest, CurveBandsAverageSmoothedSeeds) {
  write_runs(dir_.path());
  const std::vector<CurveBand> bands = training_curve_bands(dir_.path(), "return", 2);
  ASSERT_EQ(bands.size(), 2u);
  EXPECT_EQ(bands[0].algorithm, "mappo");
  EXPECT_EQ(bands[0].seeds, (std::vector<int>{1}));
  EXPECT_EQ(bands[0].mean, (std::vector<double>{10, 15}));
  EXPECT_EQ(bands[0].lo, bands[0].mean);  // one seed: no spread
  EXPECT_EQ(bands[0].hi, bands[0].mean);
  const CurveBand& masac = bands[1];
  EXPECT_EQ(masac.algorithm, "masac");
  EXPECT_EQ(masac.seeds, (std::vector<int>{1, 2}));
  EXPECT_EQ(masac.episode, (std::vector<double>{1, 2, 3, 4}));
  // seed 1 smoothed: 1, 1.5, 2.5, 3.5; seed 2: 3, 3.5, 4.5, 5.5
  const std::vector<double> mean = {2, 2.5, 3.5, 4.5};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(masac.mean[k], mean[k]);
    EXPECT_EQ(masac.count[k], 2);
    EXPECT_LE(masac.lo[k], masac.mean[k]);
    EXPECT_GE(masac.hi[k], masac.mean[k]);
    EXPECT_GE(masac.lo[k], mean[k] - 1.0);  // within the seeds' range
    EXPECT_LE(masac.hi[k], mean[k] + 1.0);
    EXPECT_LT(masac.lo[k], masac.hi[k]);
  }
  // A column that only some runs have: the others are left out.
  const std::vector<CurveBand> alpha = training_curve_bands(dir_.path(), "alpha", 20);
  ASSERT_EQ(alpha.size(), 1u);
  EXPECT_EQ(alpha[0].algorithm, "masac");
  EXPECT_EQ(alpha[0].mean, (std::vector<double>{0.5, 0.5, 0.5, 0.5}));
}

TEST_F(ReportFiguresTest, CurveErrors) {
  EXPECT_CONTAINS(error_of([&] { training_curve_bands(dir_.path(), "return"); }),
                  "is not a directory (expected");
  write_runs(dir_.path());
  const std::string unknown = error_of([&] { training_curve_bands(dir_.path(), "nosuch"); });
  EXPECT_CONTAINS(unknown, "metric 'nosuch' is not a column of any metrics.csv");
  EXPECT_CONTAINS(unknown, "columns: episode, return, system_success, alpha");
  write_text(dir_ / "runs" / "mappo-seed1" / "metrics.csv", "episode,return\n1,x\n");
  EXPECT_CONTAINS(error_of([&] { training_curve_bands(dir_.path(), "return"); }),
                  "mappo-seed1/metrics.csv:2: return: not a number ('x')");
  EXPECT_TRUE(file_names(dir_ / "out").empty());
}

TEST_F(ReportFiguresTest, LongCurvesAreThinned) {
  fs::create_directories(dir_ / "runs" / "masac-seed1");
  std::string csv = "episode,return\n";
  for (int e = 1; e <= 2500; ++e) csv += fmt::format("{},{}\n", e, e);
  write_text(dir_ / "runs" / "masac-seed1" / "metrics.csv", csv);
  const std::vector<CurveBand> bands = training_curve_bands(dir_.path(), "return", 1);
  ASSERT_EQ(bands.size(), 1u);
  EXPECT_LE(bands[0].episode.size(), static_cast<std::size_t>(kMaxCurvePoints));
  EXPECT_EQ(bands[0].episode.back(), 2500.0);
  EXPECT_EQ(bands[0].mean.back(), 2500.0);
}

TEST_F(ReportFiguresTest, CurvesFigureData) {
  write_runs(dir_.path());
  draw_training_curves(dir_.path(), "system_success", out("curves.png"), 2);
  EXPECT_EQ(file_names(dir_ / "out"), (std::vector<std::string>{"curves.curves.dat", "curves.gp",
                                                                "curves.png", "curves.svg"}));
  const std::vector<std::string> rows = data_rows(out("curves.curves.dat"));
  ASSERT_EQ(rows.size(), 6u);  // mappo 2 episodes, masac 4
  EXPECT_EQ(rows[0], "1 0 0 0 1");
  EXPECT_EQ(rows[1], "2 0.5 0.5 0.5 1");
  EXPECT_EQ(rows[2].substr(0, 4), "1 0 ");
  const std::string script = read_text(out("curves.gp"));
  EXPECT_CONTAINS(script, "'curves.curves.dat' index 1 using 1:3:4 with filledcurves lt 2");
  EXPECT_CONTAINS(script, "title 'masac (2 seeds)'");
  EXPECT_CONTAINS(script, "system_success (moving average of 2 episodes)");
  EXPECT_CONTAINS(script, "95% bootstrap CI over seeds");
  EXPECT_CONTAINS(script, "set yrange [0:1]");
}

// ---------------------------------------------------------------------------------------------
// Fig. 5

const char* kReport = R"({"scenario": "paper", "algorithms": [
  {"name": "masac",
   "per_auv_success": [{"mean": 0.5, "ci95": [0.4, 0.6], "iqm": 0.5},
                       {"mean": 0.7, "ci95": [0.6, 0.8], "iqm": 0.7}],
   "system_success": {"mean": 0.9, "ci95": [0.85, 0.95], "iqm": 0.9}},
  {"name": "lgvf",
   "per_auv_success": {"mean": [0.97, null], "ci95": [[0.95, 0.99], [null, null]]},
   "system_success": {"mean": 0.98, "ci95": [0.96, 1.0]}}]})";

TEST_F(ReportFiguresTest, SuccessReportIsRead) {
  write_text(dir_ / "report.json", kReport);
  const std::vector<AlgorithmSuccess> a = read_success_report(dir_ / "report.json");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].name, "masac");
  ASSERT_EQ(a[0].per_auv.size(), 2u);
  EXPECT_EQ(a[0].per_auv[1].mean, 0.7);
  EXPECT_EQ(a[0].per_auv[1].lo, 0.6);
  EXPECT_EQ(a[0].system.hi, 0.95);
  EXPECT_EQ(a[1].per_auv[0].lo, 0.95);
  EXPECT_TRUE(std::isnan(a[1].per_auv[1].mean));

  draw_success_bars(dir_ / "report.json", out("success.png"));
  EXPECT_EQ(data_rows(out("success.success.dat")),
            (std::vector<std::string>{"\"masac\"  0.5 0.4 0.6  0.7 0.6 0.8  0.9 0.85 0.95",
                                      "\"lgvf\"  0.97 0.95 0.99  NaN NaN NaN  0.98 0.96 1"}));
  const std::string script = read_text(out("success.gp"));
  EXPECT_CONTAINS(script, "set style histogram errorbars");
  EXPECT_CONTAINS(script, "'success.success.dat' using 2:3:4:xtic(1) lt 1 title 'AUV 1'");
  EXPECT_CONTAINS(script, "'' using 8:9:10 lt 3 title 'system'");
}

TEST_F(ReportFiguresTest, MalformedReportIsAnError) {
  auto error_for = [&](const std::string& text) {
    write_text(dir_ / "bad.json", text);
    return error_of([&] { draw_success_bars(dir_ / "bad.json", out("s.png")); });
  };
  EXPECT_CONTAINS(error_for("{not json"), "bad.json: invalid JSON");
  EXPECT_CONTAINS(error_for("{}"), "algorithms: missing");
  EXPECT_CONTAINS(error_for(R"({"algorithms": []})"), "algorithms: expected a non-empty array");
  EXPECT_CONTAINS(error_for(R"({"algorithms": [{"name": "m", "per_auv_success": []}]})"),
                  "algorithms[0].per_auv_success: no AUVs");
  EXPECT_CONTAINS(
      error_for(R"({"algorithms": [{"name": "m", "per_auv_success": [{"mean": 1, "ci95": [1]}],
                  "system_success": {"mean": 1, "ci95": [0, 1]}}]})"),
      "algorithms[0].per_auv_success[0].ci95: expected [lo, hi]");
  EXPECT_CONTAINS(
      error_for(
          R"({"algorithms": [{"name": "m", "per_auv_success": [{"mean": 1, "ci95": [0, 1]}]}]})"),
      "algorithms[0].system_success: missing");
  EXPECT_CONTAINS(error_of([&] { read_success_report(dir_ / "nosuch.json"); }),
                  "cannot read report");
  EXPECT_TRUE(file_names(dir_ / "out").empty());
}

// ---------------------------------------------------------------------------------------------
// suite and sweep: system success per task

TEST_F(ReportFiguresTest, SuiteSuccessGroupsTasks) {
  write_text(dir_ / "suite.json", R"({"algorithms": ["masac", "lgvf"], "tasks": [
      {"name": "paper", "algorithms": [
        {"name": "masac", "system_success": {"mean": 0.9, "ci95": [0.8, 1]}},
        {"name": "lgvf", "system_success": {"mean": 0.95, "ci95": [0.9, 0.97]}}]},
      {"name": "hard", "algorithms": [
        {"name": "masac", "system_success": {"mean": 0.5, "ci95": [0.4, 0.6]}}]}]})");
  draw_suite_success(dir_ / "suite.json", out("suite.png"));
  EXPECT_EQ(read_text(out("suite.suite.dat")),
            "# task  masac_mean lo hi  lgvf_mean lo hi  (NaN: policy not run on the task)\n"
            "\"paper\"  0.9 0.8 1  0.95 0.9 0.97\n\"hard\"  0.5 0.4 0.6  NaN NaN NaN\n");
  const std::string script = read_text(out("suite.gp"));
  EXPECT_CONTAINS(script, "'suite.suite.dat' using 2:3:4:xtic(1) lt 1 title 'masac'");
  EXPECT_CONTAINS(script, "'' using 5:6:7 lt 2 title 'lgvf'");
  EXPECT_CONTAINS(script, "set title 'System success per task: mean");
}

TEST_F(ReportFiguresTest, SweepSuccessShowsTheBestPointsFirst) {
  nlohmann::json sweep = {{"tasks", {"paper", "hard"}},
                          {"points", nlohmann::json::array()},
                          {"ranking", nlohmann::json::array()}};
  const auto task = [](double mean) {
    return nlohmann::json{{"system_success", {{"mean", mean}, {"ci95", {mean - 0.125, mean}}}}};
  };
  // 25 points; the ranking lists them from the last to the first.
  for (int p = 0; p < 25; ++p) {
    const double m = 0.5 + p / 64.0;  // exact in binary: the data file shows it as written
    sweep["points"].push_back(
        {{"id", fmt::format("p{:02}", p)}, {"tasks", {task(m), task(m / 2)}}});
    sweep["ranking"].insert(sweep["ranking"].begin(), fmt::format("p{:02}", p));
  }
  write_text(dir_ / "sweep.json", sweep.dump());
  draw_sweep_success(dir_ / "sweep.json", out("sweep.png"));
  const std::vector<std::string> rows = data_rows(out("sweep.sweep.dat"));
  ASSERT_EQ(rows.size(), kSweepFigurePoints);
  EXPECT_EQ(rows.front(), "\"p24\"  0.875 0.75 0.875  0.4375 0.3125 0.4375");
  EXPECT_EQ(rows.back(), "\"p05\"  0.578125 0.453125 0.578125  0.2890625 0.1640625 0.2890625");
  const std::string script = read_text(out("sweep.gp"));
  EXPECT_CONTAINS(script, "'sweep.sweep.dat' using 2:3:4:xtic(1) lt 1 title 'paper'");
  EXPECT_CONTAINS(script, "'' using 5:6:7 lt 2 title 'hard'");
  EXPECT_CONTAINS(script, "set title 'System success of the points, best first");
}

TEST_F(ReportFiguresTest, MalformedSweepReportIsAnError) {
  auto error_for = [&](const std::string& text) {
    write_text(dir_ / "bad.json", text);
    return error_of([&] { draw_sweep_success(dir_ / "bad.json", out("s.png")); });
  };
  EXPECT_CONTAINS(error_for("{not json"), "bad.json: invalid JSON");
  EXPECT_CONTAINS(error_for("{}"), "tasks: missing");
  EXPECT_CONTAINS(error_for(R"({"tasks": ["t"], "points": []})"), "ranking: missing");
  EXPECT_CONTAINS(error_for(R"({"tasks": ["t"], "points": [], "ranking": ["p00"]})"),
                  "ranking[0]: names no point");
  EXPECT_CONTAINS(
      error_for(R"({"tasks": ["t"], "points": [{"id": "p00", "tasks": []}], "ranking": ["p00"]})"),
      "points[0].tasks: expected one entry per task");
  EXPECT_CONTAINS(error_for(R"({"tasks": ["t"], "ranking": ["p00"],
                  "points": [{"id": "p00", "tasks": [{"system_success": {"mean": 1}}]}]})"),
                  "points[0].tasks[0].system_success.ci95: missing");
  EXPECT_CONTAINS(error_of([&] { draw_sweep_success(dir_ / "nosuch.json", out("s.png")); }),
                  "cannot read sweep report");
  EXPECT_TRUE(file_names(dir_ / "out").empty());
}

// ---------------------------------------------------------------------------------------------
// animated replay

TEST(ReportReplayTest, DefaultFrameCountIsBounded) {
  EXPECT_EQ(default_frame_every(0), 1);
  EXPECT_EQ(default_frame_every(199), 1);
  EXPECT_EQ(default_frame_every(1961), 10);
  for (int last : {1, 2, 198, 199, 200, 201, 1000, 1961, 2000, 123457}) {
    const int every = default_frame_every(last);
    const int frames = (last + every - 1) / every + 1;
    EXPECT_LE(frames, kMaxGifFrames) << last;
    EXPECT_GE(frames, std::min(last + 1, kMaxGifFrames / 2)) << last;
  }
}

TEST_F(ReportFiguresTest, ReplayData) {
  const Scenario s = parse_scenario(kTwoAuvScenario, "two.toml");
  render_episode_gif(s, two_auv_trajectory(), out("replay.gif"), 2);
  EXPECT_EQ(file_names(dir_ / "out"),
            (std::vector<std::string>{"replay.frames.dat", "replay.gif", "replay.gp",
                                      "replay.paths.dat"}));  // no current: no arrows
  EXPECT_EQ(data_rows(out("replay.frames.dat")),
            (std::vector<std::string>{"0 0 0 0 0 4 4 4 3", "1 2 2 0.2 0.05 3.8 4 3.8 3"}));
  const std::string script = read_text(out("replay.gp"));
  EXPECT_CONTAINS(script, "set terminal gif animate");
  EXPECT_CONTAINS(script, "set output 'replay.gif'");
  EXPECT_CONTAINS(script, "frames = 2");
  EXPECT_CONTAINS(script, "every ::0::decision using 2:3 with lines lt 3");
  EXPECT_CONTAINS(script, "set xrange [-22.5:22.5]");  // room for the standoff circle

  const std::vector<TrajectoryPoint> one_point = {{0, 0.0, {}, 0.0}};
  EXPECT_CONTAINS(error_of([&] {
                    render_episode_gif(load_scenario("paper"), Trajectory{one_point, {{}, {}, {}}},
                                       out("paper.gif"));
                  }),
                  "the trajectory has 0 points of auv0 but 1 of the target");
  render_episode_gif(load_scenario("paper"),
                     Trajectory{one_point, {one_point, one_point, one_point}}, out("paper.gif"));
  EXPECT_EQ(data_rows(out("paper.arrows.dat")).size(),
            static_cast<std::size_t>(kFieldArrowsPerSide * kFieldArrowsPerSide));
  EXPECT_EQ(data_rows(out("paper.vortices.dat")).size(), 3u);
  EXPECT_CONTAINS(read_text(out("paper.gp")), "'paper.arrows.dat' index 0 using 1:2:3:4");
  EXPECT_THROW(render_episode_gif(s, two_auv_trajectory(), out("r.gif"), -1),
               std::invalid_argument);
  EXPECT_CONTAINS(error_of([&] { render_episode_gif(s, two_auv_trajectory(), out("r.png")); }),
                  "ending in .gif");
}

// ---------------------------------------------------------------------------------------------
// the real gnuplot

class ReportRealGnuplotTest : public ::testing::Test {
 protected:
  ReportRealGnuplotTest()
      : dir_(std::string("real-") +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()),
        no_override_("AUVTRACK_GNUPLOT", std::nullopt) {}
  void SetUp() override {
    if (!testing::real_gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  }
  // Both images exist and start as PNG and SVG do.
  void expect_png_and_svg(const std::string& stem) {
    EXPECT_EQ(read_text(dir_ / (stem + ".png")).substr(0, 4), "\x89PNG") << stem;
    EXPECT_NE(read_text(dir_ / (stem + ".svg")).find("<svg"), std::string::npos) << stem;
  }
  ScratchDir dir_;
  ScopedEnv no_override_;
};

TEST_F(ReportRealGnuplotTest, DrawsEveryFigure) {
  const Scenario paper = load_scenario("paper");
  draw_field_figure(paper, 0.0, 21, dir_ / "fig2.png");
  expect_png_and_svg("fig2");

  std::ostringstream csv;
  write_trajectory_header(csv);
  std::unique_ptr<Policy> lgvf = make_builtin_policy("lgvf", paper);
  evaluate_policy(paper, *lgvf, 1, 7, &csv);
  std::istringstream in(csv.str());
  draw_trajectory_figure(paper, parse_trajectory_csv(in, "lgvf"), dir_ / "fig3.png");
  expect_png_and_svg("fig3");

  write_runs(dir_.path());
  draw_training_curves(dir_.path(), "return", dir_ / "fig4.png");
  expect_png_and_svg("fig4");

  write_text(dir_ / "report.json", kReport);
  draw_success_bars(dir_ / "report.json", dir_ / "fig5.png");
  expect_png_and_svg("fig5");

  // The kept script redraws both images on its own, in its folder.
  fs::remove(dir_ / "fig3.png");
  fs::remove(dir_ / "fig3.svg");
  run_gnuplot(dir_.path(), "fig3.gp");
  expect_png_and_svg("fig3");
  for (const std::string& name : file_names(dir_.path())) {
    EXPECT_EQ(name.find("staging"), std::string::npos) << name;
  }
}

TEST_F(ReportRealGnuplotTest, RendersAnAnimatedGif) {
  const Scenario s = parse_scenario(kTwoAuvScenario, "two.toml");
  std::ostringstream csv;
  write_trajectory_header(csv);
  std::unique_ptr<Policy> lgvf = make_builtin_policy("lgvf", s);
  evaluate_policy(s, *lgvf, 1, 3, &csv);
  std::istringstream in(csv.str());
  render_episode_gif(s, parse_trajectory_csv(in, "lgvf"), dir_ / "replay.gif", 4);
  const std::string gif = read_text(dir_ / "replay.gif");
  EXPECT_EQ(gif.substr(0, 6), "GIF89a");
  EXPECT_CONTAINS(gif, "NETSCAPE2.0");  // the looping extension of an animation
}

}  // namespace
}  // namespace auvtrack::report
