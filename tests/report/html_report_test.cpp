#include "report/html_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../sim/netcdf_fixtures.h"
#include "config/scenario_loader.h"
#include "control/policy.h"
#include "eval/episode_replays.h"
#include "eval/evaluate.h"
#include "eval/reproduce.h"
#include "report/figures.h"
#include "report/report_assets.h"
#include "report/report_inputs.h"
#include "report_test_util.h"
#include "sim/current_field.h"

namespace auvtrack::report {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::read_text;
using testing::ScratchDir;
using testing::write_text;

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

// A short paper scenario: 60 decisions, so that an experiment of the classical policies takes
// well under a second.
const char* kShortScenario = R"(name = "short"
[time]
max_decisions = 60
[auv]
starts_m = [[4.0, 4.0], [4.0, 3.0], [3.0, 4.0]]
)";

// The page's decoding of the replays' base64 little-endian arrays.
std::string unbase64(const nlohmann::json& value) {
  const std::string text = value.get<std::string>();
  static const std::string kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    bits = bits << 6 | static_cast<unsigned>(kAlphabet.find(c));
    count += 6;
    if (count >= 8) {
      count -= 8;
      bytes += static_cast<char>(bits >> count & 0xff);
    }
  }
  return bytes;
}
std::vector<int> int16s(const nlohmann::json& value) {
  const std::string b = unbase64(value);
  std::vector<int> out;
  for (std::size_t i = 0; i + 1 < b.size(); i += 2) {
    out.push_back(static_cast<std::int16_t>(static_cast<unsigned char>(b[i]) |
                                            static_cast<unsigned char>(b[i + 1]) << 8));
  }
  return out;
}
std::vector<int> int32s(const nlohmann::json& value) {
  const std::string b = unbase64(value);
  std::vector<int> out;
  for (std::size_t i = 0; i + 3 < b.size(); i += 4) {
    std::uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = v << 8 | static_cast<unsigned char>(b[i + k]);
    out.push_back(static_cast<std::int32_t>(v));
  }
  return out;
}
std::vector<float> float32s(const nlohmann::json& value) {
  std::vector<float> out;
  for (int bits : int32s(value)) {
    float f = 0.0f;
    std::memcpy(&f, &bits, sizeof f);
    out.push_back(f);
  }
  return out;
}

EpisodeMetrics episode_with_success(double success) {
  EpisodeMetrics m;
  m.num_decisions = 10;
  m.per_auv_success = {success, success};
  return m;
}

TEST(ReplayEpisodesTest, FirstMedianAndWorst) {
  EvaluationResult result;
  for (double s : {0.5, 0.9, 0.1, 0.7, 0.3}) {
    result.episodes.push_back(episode_with_success(s));
    result.returns.push_back(s * 10);
  }
  const std::vector<ReplayEpisode> chosen = choose_replay_episodes(result);
  ASSERT_EQ(chosen.size(), 2u);  // episode 0 (0.5) is the first and the median
  EXPECT_EQ(chosen[0].episode, 0);
  EXPECT_EQ(chosen[0].roles, (std::vector<std::string>{"first", "median"}));
  EXPECT_EQ(chosen[1].episode, 2);
  EXPECT_EQ(chosen[1].roles, (std::vector<std::string>{"worst"}));
}

TEST(ReplayEpisodesTest, TiesGoToTheLowerReturn) {
  EvaluationResult result;
  for (double r : {3.0, 1.0, 2.0}) {
    result.episodes.push_back(episode_with_success(0.5));
    result.returns.push_back(r);
  }
  const std::vector<ReplayEpisode> chosen = choose_replay_episodes(result);
  ASSERT_EQ(chosen.size(), 3u);
  EXPECT_EQ(chosen[1].episode, 1);
  EXPECT_EQ(chosen[1].roles, (std::vector<std::string>{"worst"}));
  EXPECT_EQ(chosen[2].episode, 2);
  EXPECT_EQ(chosen[2].roles, (std::vector<std::string>{"median"}));
  EXPECT_TRUE(choose_replay_episodes(EvaluationResult{}).empty());
}

TEST(ReplayEpisodesTest, WritesTheEpisodesAsEvaluated) {
  const ScratchDir dir("replays-write");
  const Scenario scenario = parse_scenario(kShortScenario, "short.toml");
  const auto policy = make_builtin_policy("lgvf", scenario);
  const EvaluationResult result = evaluate_policy(scenario, *policy, 4, 7);
  write_replay_trajectories(dir.path(), scenario, *policy, 7, result);
  const nlohmann::json index = nlohmann::json::parse(read_text(dir / "replays/replays.json"));
  const std::vector<ReplayEpisode> chosen = choose_replay_episodes(result);
  ASSERT_EQ(index["episodes"].size(), chosen.size());
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const nlohmann::json& e = index["episodes"][k];
    EXPECT_EQ(e["episode"], chosen[k].episode);
    EXPECT_EQ(e["per_auv_success"].get<std::vector<double>>(),
              result.episodes[static_cast<std::size_t>(chosen[k].episode)].per_auv_success);
    const Trajectory t = read_trajectory_csv(dir.path() / "replays" / e["file"].get<std::string>());
    EXPECT_EQ(t.last_step(), 60);
    EXPECT_EQ(t.auvs.size(), 3u);
  }
  // A policy that acts otherwise than the one evaluated is caught, and leaves no file of it.
  const auto other = make_builtin_policy("lgvf-current", scenario);
  const ScratchDir other_dir("replays-other");
  EvaluationResult tampered = result;
  for (EpisodeMetrics& m : tampered.episodes) m.per_auv_success[0] += 0.5;
  EXPECT_CONTAINS(
      error_of([&] { write_replay_trajectories(other_dir.path(), scenario, *other, 7, tampered); }),
      "replayed differently");
  EXPECT_FALSE(fs::exists(other_dir / "replays/replays.json"));
}

TEST(ReportInputsTest, ReplayIndexEntriesAreChecked) {
  const auto entries = parse_replay_index(
      R"({"episodes": [{"episode": 3, "file": "episode3.csv", "roles": ["worst"], "x": 1}]})",
      "r.json");
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].episode, 3);
  EXPECT_EQ(entries[0].file, "episode3.csv");
  EXPECT_EQ(entries[0].roles, nlohmann::json({"worst"}));
  EXPECT_FALSE(entries[0].metrics.contains("file"));
  EXPECT_EQ(entries[0].metrics["x"], 1);
  const auto error = [](const std::string& text) {
    return error_of([&] { parse_replay_index(text, "r.json"); });
  };
  EXPECT_CONTAINS(error("{"), "r.json: not JSON");
  EXPECT_CONTAINS(error("[]"), "r.json: no array 'episodes'");
  EXPECT_CONTAINS(error(R"({"episodes": [1]})"), "episode 0: not an object");
  EXPECT_CONTAINS(error(R"({"episodes": [{"episode": -1, "file": "a.csv"}]})"),
                  "'episode' must be an integer >= 0");
  EXPECT_CONTAINS(error(R"({"episodes": [{"episode": 1}]})"), "no string 'file'");
  EXPECT_CONTAINS(error(R"({"episodes": [{"episode": 1, "file": "../../etc/x.csv"}]})"),
                  "'file' must be a plain .csv file name (got '../../etc/x.csv')");
  EXPECT_CONTAINS(error(R"({"episodes": [{"episode": 1, "file": "a.toml"}]})"), "plain .csv");
  EXPECT_CONTAINS(error(R"({"episodes": [{"episode": 1, "file": "a.csv", "roles": [2]}]})"),
                  "'roles' must be an array of strings");
}

TEST(ReportInputsTest, CsvColumnsByName) {
  std::istringstream good("episode,env_steps,return\n1,60,-5.5\n\n2,120,nan\n");
  const auto rows = parse_csv_columns(good, "m.csv", "env_steps", "return");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::pair<double, double>{60.0, -5.5}));
  EXPECT_TRUE(std::isnan(rows[1].second));
  const auto error = [](const std::string& text) {
    std::istringstream in(text);
    return error_of([&] { parse_csv_columns(in, "m.csv", "env_steps", "return"); });
  };
  EXPECT_CONTAINS(error(""), "m.csv: cannot be read or is empty");
  EXPECT_CONTAINS(error("episode,return\n"), "m.csv:1: no 'env_steps' column");
  EXPECT_CONTAINS(error("env_steps,return\n1,2\n3\n"),
                  "m.csv:3: 'env_steps' and 'return' must be numbers");
  EXPECT_CONTAINS(error("env_steps,return\n1,x\n"), "m.csv:2:");
}

// A real experiment folder of the classical policies (reproduce, no figures).
class HtmlReportTest : public ::testing::Test {
 protected:
  HtmlReportTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {
    write_text(dir_ / "short.toml", kShortScenario);
  }
  fs::path reproduce(int episodes = 5) {
    ReproduceRequest request;
    request.scenario = (dir_ / "short.toml").string();
    request.algorithms = "lgvf,lgvf-current";
    request.seeds = 1;
    request.eval_episodes = episodes;
    request.out = (dir_ / "exp").string();
    request.plain_progress = true;
    request.figures = false;
    EXPECT_TRUE(run_reproduce(request, {}).finished);
    return dir_ / "exp";
  }
  ScratchDir dir_;
};

TEST_F(HtmlReportTest, ReproduceWritesThePageAndItsDataIsTheReports) {
  const fs::path exp = reproduce();
  ASSERT_TRUE(fs::exists(exp / "report.html"));
  const std::string page = read_text(exp / "report.html");
  const nlohmann::json data = read_html_report_data(page);
  const nlohmann::json report = nlohmann::json::parse(read_text(exp / "report.json"));
  EXPECT_EQ(data["kind"], "reproduce");
  ASSERT_EQ(data["experiments"].size(), 1u);
  const nlohmann::json& e = data["experiments"][0];
  // The round trip: every number of the tables is report.json's own.
  EXPECT_EQ(e["algorithms"], report["algorithms"]);
  EXPECT_EQ(e["algorithms"][0]["system_success"]["mean"],
            report["algorithms"][0]["system_success"]["mean"]);
  EXPECT_EQ(data["command"], report["command"]);
  // Both policies have their replays, each episode's metrics as eval.csv has them.
  ASSERT_EQ(e["runs"].size(), 2u);
  for (const nlohmann::json& run : e["runs"]) {
    ASSERT_FALSE(run["replays"].empty()) << run["label"];
    const nlohmann::json& first = run["replays"][0];
    EXPECT_EQ(first["episode"], 0);
    EXPECT_EQ(first["frames"], 61);  // 60 decisions and the start, under the frame limit
    ASSERT_EQ(first["auvs"].size(), 3u);
    // The compact form decodes to the trajectory CSV's numbers, within half a unit.
    const Trajectory csv =
        read_trajectory_csv(exp / run["dir"].get<std::string>() / "trajectory.csv");
    const std::vector<int> steps = int32s(first["step"]);
    ASSERT_EQ(steps.size(), 61u);
    EXPECT_EQ(steps.back(), 60);
    const std::vector<float> times = float32s(first["t"]);
    EXPECT_FLOAT_EQ(times.back(), static_cast<float>(csv.target.back().time_s));
    const double scale = first["position_scale_m"].get<double>();
    const double heading_scale = first["heading_scale_rad"].get<double>();
    for (std::size_t i = 0; i < 3; ++i) {
      const std::vector<int> v = int16s(first["auvs"][i]);
      ASSERT_EQ(v.size(), 3 * 61u);
      for (std::size_t k = 0; k < 61; ++k) {
        const TrajectoryPoint& p = csv.auvs[i][k];
        EXPECT_NEAR(v[3 * k] * scale, p.position_m.x, 0.5 * scale + 1e-12);
        EXPECT_NEAR(v[3 * k + 1] * scale, p.position_m.y, 0.5 * scale + 1e-12);
        EXPECT_NEAR(std::remainder(v[3 * k + 2] * heading_scale - p.heading_rad, 2 * kPi), 0.0,
                    heading_scale);
      }
    }
    EXPECT_LT(scale, 1e-3);
    EXPECT_TRUE(first["instance_toml"].is_null());
  }
  EXPECT_FALSE(e["instances_randomized"].get<bool>());
  EXPECT_CONTAINS(e["scenario_toml"].get<std::string>(), "max_decisions = 60");
  // What this folder lacks is said: no figures, no training curves.
  EXPECT_CONTAINS(data["missing"].dump(), "no figures");
  EXPECT_CONTAINS(e["missing"].dump(), "no training curves");
  EXPECT_EQ(data["charts"].get<bool>(), report_assets().charts);
  // The page's own script and, where built with it, the charting library are inline.
  EXPECT_CONTAINS(page, "auvtrack-data");
  EXPECT_CONTAINS(page, "replay-canvas");
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
}

TEST_F(HtmlReportTest, AFolderWithoutTrajectoriesStillHasAPage) {
  const fs::path exp = reproduce(3);
  for (const char* run : {"lgvf", "lgvf-current"}) {
    fs::remove_all(exp / "runs" / run / "replays");
    fs::remove(exp / "runs" / run / "trajectory.csv");
  }
  fs::remove(exp / "scenario.toml");
  const nlohmann::json data = read_html_report_data(read_text(write_html_report(exp)));
  const nlohmann::json& e = data["experiments"][0];
  EXPECT_TRUE(e["runs"][0]["replays"].empty());
  EXPECT_TRUE(e["scenario"].is_null());
  const std::string missing = e["missing"].dump();
  EXPECT_CONTAINS(missing, "lgvf: no replay trajectories");
  EXPECT_CONTAINS(missing, "no scenario.toml");
}

TEST_F(HtmlReportTest, AnOlderFolderReplaysItsTrajectoryCsv) {
  const fs::path exp = reproduce(3);
  fs::remove_all(exp / "runs" / "lgvf" / "replays");
  const nlohmann::json data = html_report_data(exp);
  const nlohmann::json& run = data["experiments"][0]["runs"][0];
  ASSERT_EQ(run["replays"].size(), 1u);
  EXPECT_EQ(run["replays"][0]["roles"], nlohmann::json({"first"}));
  EXPECT_CONTAINS(data["experiments"][0]["missing"].dump(), "only episode 0 has a trajectory");
}

TEST_F(HtmlReportTest, AnInstanceFileBesideAReplayIsShownWithIt) {
  const fs::path exp = reproduce(2);
  write_text(exp / "runs/lgvf/replays/episode0.toml", "name = \"instance 0\"\n");
  const nlohmann::json data = html_report_data(exp);
  const nlohmann::json& replays = data["experiments"][0]["runs"][0]["replays"];
  EXPECT_EQ(replays[0]["instance_toml"], "name = \"instance 0\"\n");
  for (std::size_t k = 1; k < replays.size(); ++k)
    EXPECT_TRUE(replays[k]["instance_toml"].is_null());
}

TEST_F(HtmlReportTest, LongEpisodesAreDecimatedKeepingTheLast) {
  const fs::path exp = reproduce(2);
  HtmlReportOptions options;
  options.max_replay_frames = 25;
  const nlohmann::json data = html_report_data(exp, options);
  const nlohmann::json& replay = data["experiments"][0]["runs"][0]["replays"][0];
  EXPECT_EQ(replay["decimation"], 3);  // ceil(61 / 25)
  const std::vector<int> steps = int32s(replay["step"]);
  EXPECT_EQ(steps.front(), 0);
  EXPECT_EQ(steps[1], 3);
  EXPECT_EQ(steps.back(), 60);
  EXPECT_EQ(replay["frames"], steps.size());
  EXPECT_LE(steps.size(), 26u);
}

TEST_F(HtmlReportTest, TheFieldIsSampledAtSeveralTimesOnlyWhereItVaries) {
  const fs::path exp = reproduce(2);
  nlohmann::json data = html_report_data(exp);
  const nlohmann::json& steady = data["experiments"][0]["scenario"]["field"];
  EXPECT_TRUE(steady["steady"].get<bool>());
  ASSERT_EQ(steady["snapshots"].size(), 1u);
  EXPECT_EQ(steady["snapshots"][0]["u"].size(), 15u * 15u);
  // The drifting vortices: a snapshot per sampled time, and they differ.
  write_text(exp / "scenario.toml", scenario_to_toml(load_scenario("drifting-vortices")));
  data = html_report_data(exp);
  const nlohmann::json& moving = data["experiments"][0]["scenario"]["field"];
  EXPECT_FALSE(moving["steady"].get<bool>());
  ASSERT_EQ(moving["snapshots"].size(), 9u);
  EXPECT_NE(moving["snapshots"][0]["u"], moving["snapshots"][8]["u"]);
}

// Still water on x, y = −10 … 10 m every 2 m with one land node at (4, 2) (a fill value).
class HtmlReportLandTest : public test::NetcdfFiles {};

TEST_F(HtmlReportLandTest, TheLandOfAGriddedCurrentIsDrawn) {
  std::string axis, u;
  for (int k = -10; k <= 10; k += 2) axis += (k > -10 ? ", " : "") + std::to_string(k);
  for (int j = -10; j <= 10; j += 2) {
    for (int i = -10; i <= 10; i += 2) {
      u += std::string(i > -10 || j > -10 ? ", " : "") + (i == 4 && j == 2 ? "-999" : "0.01");
    }
  }
  const fs::path nc =
      ncgen("land",
            "netcdf land {\ndimensions:\n x = 11 ;\n y = 11 ;\nvariables:\n"
            " double x(x) ;\n  x:units = \"m\" ;\n double y(y) ;\n  y:units = \"m\" ;\n"
            " double u(y, x) ;\n  u:units = \"m/s\" ;\n  u:_FillValue = -999. ;\n"
            " double v(y, x) ;\n  v:units = \"m/s\" ;\n"
            "data:\n x = " +
                axis + " ;\n y = " + axis + " ;\n u = " + u + " ;\n v = " + u + " ;\n}\n");
  const Scenario scenario = load(
      fmt::format("[arena]\nhalf_width_m = 10.0\n[time]\nmax_decisions = 20\n[auv]\nstarts_m = "
                  "[[-4.0, -4.0]]\n[current]\nsource = \"netcdf\"\nfile = \"{}\"\n",
                  nc.string()));
  const CurrentField field(scenario);
  ASSERT_NE(field.grid(), nullptr);
  ASSERT_EQ(field.grid()->land_nodes().size(), 1u);
  const fs::path exp = fs::path(::testing::TempDir()) / "auvtrack-land-report";
  fs::remove_all(exp);
  ReproduceRequest request;
  request.scenario = (nc.parent_path() / "scenario.toml").string();
  request.algorithms = "lgvf";
  request.eval_episodes = 1;
  request.out = exp.string();
  request.plain_progress = true;
  request.figures = false;
  ASSERT_TRUE(run_reproduce(request, {}).finished);
  const nlohmann::json data = read_html_report_data(read_text(exp / "report.html"));
  const nlohmann::json& land = data["experiments"][0]["scenario"]["land"];
  EXPECT_EQ(land["nodes"], nlohmann::json::parse("[[4.0, 2.0]]"));
  EXPECT_EQ(land["radius_m"], field.grid()->land_radius_m());
  fs::remove_all(exp);
}

TEST_F(HtmlReportTest, MarkupInTheDataCannotCloseItsScript) {
  const fs::path exp = reproduce(2);
  std::string toml = read_text(exp / "scenario.toml");
  toml += "# </script><script>alert(1)</script> <!--\n";
  write_text(exp / "scenario.toml", toml);
  const std::string page = read_text(write_html_report(exp));
  const std::size_t data_at = page.find("id=\"auvtrack-data\"");
  ASSERT_NE(data_at, std::string::npos);
  EXPECT_EQ(page.find("alert(1)</script>"), std::string::npos);
  const nlohmann::json data = read_html_report_data(page);
  EXPECT_CONTAINS(data["experiments"][0]["scenario_toml"].get<std::string>(),
                  "</script><script>alert(1)</script> <!--");
}

TEST_F(HtmlReportTest, ErrorsNameTheFolderOrFile) {
  EXPECT_CONTAINS(error_of([&] { html_report_data(dir_ / "absent"); }), "absent: not a folder");
  fs::create_directories(dir_ / "empty");
  EXPECT_CONTAINS(error_of([&] { html_report_data(dir_ / "empty"); }), "not a results folder");
  const fs::path exp = reproduce(2);
  write_text(exp / "runs/lgvf/replays/replays.json", "{\"episodes\": 3}");
  EXPECT_CONTAINS(error_of([&] { html_report_data(exp); }), "replays.json: no array 'episodes'");
  write_text(exp / "report.json", "{not json");
  EXPECT_CONTAINS(error_of([&] { write_html_report(exp); }), "report.json: not JSON");
  // The page it could not rebuild is left as it was.
  EXPECT_TRUE(fs::exists(exp / "report.html"));
  EXPECT_THROW(read_html_report_data("<html></html>"), std::invalid_argument);
}

TEST_F(HtmlReportTest, ASuiteFolderHasEveryTask) {
  const fs::path exp = reproduce(2);
  const fs::path suite = dir_ / "suite";
  fs::create_directories(suite / "tasks");
  fs::copy(exp, suite / "tasks" / "short", fs::copy_options::recursive);
  fs::copy(exp, suite / "tasks" / "again", fs::copy_options::recursive);
  write_text(suite / "suite.json", R"({"command": "auvtrack suite", "tasks": []})");
  const nlohmann::json data = html_report_data(suite);
  EXPECT_EQ(data["kind"], "suite");
  EXPECT_EQ(data["command"], "auvtrack suite");
  ASSERT_EQ(data["experiments"].size(), 2u);
  EXPECT_EQ(data["experiments"][0]["path"], "tasks/again");
  EXPECT_EQ(data["experiments"][1]["path"], "tasks/short");
}

}  // namespace
}  // namespace auvtrack::report
