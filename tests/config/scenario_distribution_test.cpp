// Scenario distributions (config/scenario_distribution.h): the distribution values, the
// randomizers of [random], the train and test instance streams and the errors.
#include "config/scenario_distribution.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "config/scenario_loader.h"
#include "config/tasks.h"
#include "config/train_config_loader.h"
#include "error_cases.h"

namespace auvtrack {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPeakFactor = 0.6381726863389514;  // max of (1 − e^{−x²})/x

Scenario Parse(std::string_view text) { return parse_scenario(text, "cfg.toml"); }

std::string ParseError(std::string_view text) {
  return test::config_error_of([&] { Parse(text); });
}

std::string Text(const Scenario& s) { return scenario_to_toml(s); }

void ExpectSamePoint(Vec2 a, Vec2 b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
}

constexpr std::string_view kLeaves = R"(
[target]
speed_mps = { uniform = [0.005, 0.02] }
heading_rad = { normal = [0.0, 1.0], clip = [-1.5, 1.5] }
motion = { choice = ["straight", "random-turn"] }
[time]
max_decisions = { int = [100, 110] }
[auv]
starts_m = [[{ uniform = [10.0, 12.0] }, 16.0], [16.0, 15.0]]
)";

TEST(ScenarioDistribution, AFileWithoutDistributionsIsFixed) {
  const Scenario s = load_scenario("paper");
  EXPECT_FALSE(is_distribution(s));
  const InstanceDraw draw = draw_instance(s, InstanceSplit::kTest, 7);
  EXPECT_EQ(draw.attempts, 1);
  EXPECT_EQ(Text(draw.scenario), Text(s));
}

TEST(ScenarioDistribution, LeavesDrawWithinTheirSupportAndVary) {
  const Scenario s = Parse(kLeaves);
  ASSERT_TRUE(is_distribution(s));
  std::set<double> speeds, starts;
  std::set<std::string> motions;
  std::set<int> lengths;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const Scenario i = draw_instance(s, InstanceSplit::kTrain, seed).scenario;
    EXPECT_FALSE(is_distribution(i));
    EXPECT_GE(i.target.speed_mps, 0.005);
    EXPECT_LE(i.target.speed_mps, 0.02);
    EXPECT_GE(i.target.heading_rad, -1.5);
    EXPECT_LE(i.target.heading_rad, 1.5);
    EXPECT_GE(i.time.max_decisions, 100);
    EXPECT_LE(i.time.max_decisions, 110);
    EXPECT_GE(i.auv.starts_m[0].x, 10.0);
    EXPECT_LE(i.auv.starts_m[0].x, 12.0);
    EXPECT_EQ(i.auv.starts_m[0].y, 16.0);
    EXPECT_EQ(i.auv.starts_m[1].x, 16.0);
    speeds.insert(i.target.speed_mps);
    starts.insert(i.auv.starts_m[0].x);
    motions.insert(i.target.motion == TargetMotion::kStraight ? "straight" : "random-turn");
    lengths.insert(i.time.max_decisions);
  }
  EXPECT_GT(speeds.size(), 190U);
  EXPECT_GT(starts.size(), 190U);
  EXPECT_EQ(motions.size(), 2U);
  EXPECT_EQ(lengths.size(), 11U);  // every integer of [100, 110]
}

TEST(ScenarioDistribution, TheSameSeedGivesTheSameInstanceAndTheSplitsDiffer) {
  const Scenario s = Parse(kLeaves);
  EXPECT_EQ(Text(draw_instance(s, InstanceSplit::kTest, 42).scenario),
            Text(draw_instance(s, InstanceSplit::kTest, 42).scenario));
  EXPECT_NE(Text(draw_instance(s, InstanceSplit::kTest, 42).scenario),
            Text(draw_instance(s, InstanceSplit::kTrain, 42).scenario));
  EXPECT_NE(Text(draw_instance(s, InstanceSplit::kTest, 42).scenario),
            Text(draw_instance(s, InstanceSplit::kTest, 43).scenario));
}

TEST(ScenarioDistribution, TrainAndTestInstanceSeedsNeverOverlap) {
  std::set<std::uint64_t> train, test;
  for (std::uint64_t seed = 0; seed < 20000; ++seed) {
    train.insert(instance_seed(InstanceSplit::kTrain, seed));
    test.insert(instance_seed(InstanceSplit::kTest, seed));
    EXPECT_EQ(instance_seed(InstanceSplit::kTrain, seed) % 2, 0U);
    EXPECT_EQ(instance_seed(InstanceSplit::kTest, seed) % 2, 1U);
  }
  EXPECT_EQ(train.size(), 20000U);  // distinct episode seeds give distinct instance seeds
  for (std::uint64_t t : test) EXPECT_EQ(train.count(t), 0U);
}

TEST(ScenarioDistribution, TheDistributionIsWrittenAndReadsBackToTheSameDraws) {
  const Scenario s = Parse(kLeaves);
  const std::string written = Text(s);
  EXPECT_THAT(written, HasSubstr("speed_mps = { uniform = [0.005, 0.02] }"));
  EXPECT_THAT(written, HasSubstr("starts_m = [[{ uniform = [10.0, 12.0] }, 16.0], [16.0, 15.0]]"));
  const Scenario again = parse_scenario(written, "written.toml");
  ASSERT_TRUE(is_distribution(again));
  EXPECT_EQ(Text(again), written);
  for (std::uint64_t seed : {0, 1, 99}) {
    EXPECT_EQ(Text(draw_instance(s, InstanceSplit::kTest, seed).scenario),
              Text(draw_instance(again, InstanceSplit::kTest, seed).scenario));
  }
}

TEST(ScenarioDistribution, AnInstanceFileReadsBackToTheSameInstance) {
  const Scenario s = load_scenario("paper-random");
  const Scenario instance = draw_instance(s, InstanceSplit::kTest, 5).scenario;
  const Scenario read = parse_scenario(Text(instance), "instance.toml");
  EXPECT_FALSE(is_distribution(read));
  EXPECT_EQ(Text(read), Text(instance));
}

TEST(ScenarioDistribution, TheRunFileKeepsTheDistributionAndTheLearnersObservation) {
  RunConfig run;
  run.seed = 3;
  run.scenario = load_scenario("paper-random");
  run.scenario.observation.arena_edge = true;
  const RunConfig back = parse_run_config(run_config_to_toml(run), "config.toml");
  ASSERT_TRUE(is_distribution(back.scenario));
  EXPECT_TRUE(back.scenario.observation.arena_edge);
  const Scenario i = draw_instance(back.scenario, InstanceSplit::kTrain, 11).scenario;
  EXPECT_TRUE(i.observation.arena_edge);
  EXPECT_EQ(Text(i), Text(draw_instance(run.scenario, InstanceSplit::kTrain, 11).scenario));
}

TEST(ScenarioDistribution, PaperRandomVariesWhatItSays) {
  const Scenario s = load_scenario("paper-random");
  ASSERT_TRUE(is_distribution(s));
  std::set<int> vortex_counts;
  bool mirrored_sense = false, both_senses = false;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const Scenario i = draw_instance(s, InstanceSplit::kTest, seed).scenario;
    SCOPED_TRACE(seed);
    EXPECT_LE(norm(i.target.start_m), 6.0 + 1e-9);  // a rotation about the centre keeps it
    EXPECT_GE(i.target.speed_mps, 0.005);
    EXPECT_LE(i.target.speed_mps, 0.02);
    vortex_counts.insert(static_cast<int>(i.current.vortices.size()));
    int positive = 0;
    for (const Vortex& v : i.current.vortices) {
      EXPECT_GE(v.core_radius_m, 0.3);
      EXPECT_LE(v.core_radius_m, 1.5);
      const double peak = std::abs(v.strength_m2ps) / (2 * kPi * v.core_radius_m) * kPeakFactor;
      EXPECT_LE(peak, 0.0051 + 1e-12);
      positive += v.strength_m2ps > 0 ? 1 : 0;
    }
    if (positive > 0 && positive < static_cast<int>(i.current.vortices.size())) {
      both_senses = true;
    }
    ASSERT_EQ(i.obstacles.size(), 1U);
    const Obstacle& o = i.obstacles[0];
    EXPECT_GE(o.radius_m, 1.0);
    EXPECT_LE(o.radius_m, 2.5);
    // Clear of every start and of the target's straight path.
    for (const Vec2 p : i.auv.starts_m) EXPECT_GE(norm(p - o.centre_m), o.radius_m + 1.0);
    const double length = i.target.speed_mps * i.decision_dt_s() * i.time.max_decisions;
    const Vec2 dir{std::cos(i.target.heading_rad), std::sin(i.target.heading_rad)};
    for (int k = 0; k <= 100; ++k) {
      const Vec2 p = i.target.start_m + (length * k / 100.0) * dir;
      EXPECT_GE(norm(p - o.centre_m), o.radius_m + 2.5 - 1e-6);
    }
    // The AUVs start 10-25 m from the target (the cluster's radius 1.5 m around its centre).
    const Vec2 centre = (1.0 / 3.0) * (i.auv.starts_m[0] + i.auv.starts_m[1] + i.auv.starts_m[2]);
    EXPECT_GE(norm(centre - i.target.start_m), 10.0 - 1.5);
    EXPECT_LE(norm(centre - i.target.start_m), 25.0 + 1.5);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < a; ++b) EXPECT_GE(norm(i.auv.starts_m[a] - i.auv.starts_m[b]), 0.8);
    }
    mirrored_sense = mirrored_sense || i.auv.yaw_rate_min_radps != -kPi / 3;
  }
  EXPECT_EQ(vortex_counts, (std::set<int>{1, 2, 3, 4}));
  EXPECT_TRUE(both_senses);
  EXPECT_FALSE(mirrored_sense);  // symmetric yaw limits stay as they are under reflection
}

TEST(ScenarioDistribution, ReflectionMirrorsTheGeometryAndTheVortexSense) {
  const Scenario s = Parse(R"(
[random]
reflection = true
[[current.vortex]]
centre_m = [5.0, 1.0]
core_radius_m = 1.0
strength_m2ps = 0.05
[target]
heading_rad = 0.5
[auv]
starts_m = [[10.0, 10.0]]
)");
  int mirrored = 0, kept = 0;
  for (std::uint64_t seed = 0; seed < 64; ++seed) {
    const Scenario i = draw_instance(s, InstanceSplit::kTrain, seed).scenario;
    if (i.auv.starts_m[0].x < 0) {
      ++mirrored;
      EXPECT_EQ(i.auv.starts_m[0].x, -10.0);
      EXPECT_EQ(i.current.vortices[0].centre_m.x, -5.0);
      EXPECT_EQ(i.current.vortices[0].strength_m2ps, -0.05);
      EXPECT_DOUBLE_EQ(i.target.heading_rad, kPi - 0.5);
    } else {
      ++kept;
      EXPECT_EQ(i.current.vortices[0].strength_m2ps, 0.05);
      EXPECT_EQ(i.target.heading_rad, 0.5);
    }
  }
  EXPECT_GT(mirrored, 10);
  EXPECT_GT(kept, 10);
}

// The paper-mirrored preset is `paper` reflected x → −x, as the reflection randomizer does it.
TEST(ScenarioDistribution, PaperMirroredIsThePaperReflected) {
  const Scenario mirrored = load_scenario("paper-mirrored");
  const Scenario s = Parse("base = \"paper\"\n[random]\nreflection = true\n");
  bool found = false;
  for (std::uint64_t seed = 0; seed < 32 && !found; ++seed) {
    const Scenario i = draw_instance(s, InstanceSplit::kTest, seed).scenario;
    if (i.auv.starts_m[0].x > 0) continue;
    found = true;
    ASSERT_EQ(i.auv.starts_m.size(), mirrored.auv.starts_m.size());
    for (std::size_t a = 0; a < i.auv.starts_m.size(); ++a) {
      ExpectSamePoint(i.auv.starts_m[a], mirrored.auv.starts_m[a]);
    }
    EXPECT_NEAR(i.target.heading_rad, mirrored.target.heading_rad, 1e-15);
    EXPECT_NEAR(i.auv.heading_min_rad, mirrored.auv.heading_min_rad, 1e-15);
    EXPECT_NEAR(i.auv.heading_max_rad, mirrored.auv.heading_max_rad, 1e-15);
    ASSERT_EQ(i.current.vortices.size(), mirrored.current.vortices.size());
    for (std::size_t v = 0; v < i.current.vortices.size(); ++v) {
      ExpectSamePoint(i.current.vortices[v].centre_m, mirrored.current.vortices[v].centre_m);
      EXPECT_EQ(i.current.vortices[v].strength_m2ps, mirrored.current.vortices[v].strength_m2ps);
      EXPECT_EQ(i.current.vortices[v].core_radius_m, mirrored.current.vortices[v].core_radius_m);
    }
    ASSERT_EQ(i.obstacles.size(), 1U);
    ExpectSamePoint(i.obstacles[0].centre_m, mirrored.obstacles[0].centre_m);
  }
  EXPECT_TRUE(found);
}

TEST(ScenarioDistribution, InfeasibleDrawsAreRedrawnAndCounted) {
  // Half the starts land inside the obstacle: those draws are refused and redrawn.
  const Scenario s = Parse(R"(
[target]
start_m = [10.0, 10.0]
[[obstacle]]
centre_m = [0.0, 0.0]
radius_m = 2.0
[auv]
starts_m = [[{ uniform = [-4.0, 4.0] }, 0.0]]
)");
  long long attempts = 0;
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    const InstanceDraw draw = draw_instance(s, InstanceSplit::kTest, seed);
    EXPECT_GE(std::abs(draw.scenario.auv.starts_m[0].x), 2.05);
    attempts += draw.attempts;
  }
  // P(feasible) = 1.9/4 per draw: about 2.1 draws per instance.
  EXPECT_GT(attempts, 400 * 1.7);
  EXPECT_LT(attempts, 400 * 2.6);
}

TEST(ScenarioDistribution, ADistributionWithNoFeasibleDrawIsAClearError) {
  const std::string message = ParseError(R"(
[random]
max_attempts = 20
[target]
start_m = [10.0, 10.0]
[[obstacle]]
centre_m = [0.0, 0.0]
radius_m = 5.0
[auv]
starts_m = [[{ uniform = [-1.0, 1.0] }, 0.0]]
)");
  EXPECT_THAT(message, StartsWith("cfg.toml: no feasible instance in 20 draws"));
  EXPECT_THAT(message, HasSubstr("inside obstacle[0]"));
}

TEST(ScenarioDistribution, AVaryingObstacleCountNeedsNearestObstacles) {
  const char* text = R"(
[random.obstacles]
count = { int = [1, 3] }
centre_m = [{ uniform = [-15.0, 15.0] }, { uniform = [-15.0, 15.0] }]
radius_m = 1.0
[auv]
starts_m = [[16.0, 16.0]]
)";
  EXPECT_THAT(ParseError(text), HasSubstr("observation.nearest_obstacles: must be >= 1"));
  const Scenario s = Parse(std::string(text) + "[observation]\nnearest_obstacles = 2\n");
  std::set<std::size_t> counts;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    counts.insert(draw_instance(s, InstanceSplit::kTrain, seed).scenario.obstacles.size());
  }
  EXPECT_EQ(counts, (std::set<std::size_t>{1, 2, 3}));
}

const test::ErrorCase kDistributionErrors[] = {
    {"support outside the range",
     "[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { uniform = [-1.0, 1.0] }\n",
     "cfg.toml:3:13:", "auv.speed_mps", "leaves the key's allowed range (0, 100]"},
    {"normal without clip",
     "[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { normal = [0.1, 0.01] }\n",
     "cfg.toml:3:13:", "auv.speed_mps", "normal needs clip = [lo, hi]"},
    {"lo above hi", "[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { uniform = [0.2, 0.1] }\n",
     "cfg.toml:3:", "auv.speed_mps", "needs lo <= hi"},
    {"two kinds",
     "[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { uniform = [0.1, 0.2], int = [1, 2] }\n",
     "cfg.toml:3:13:", "auv.speed_mps", "exactly one of uniform, normal, choice, int"},
    {"clip without normal",
     "[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { uniform = [0.1, 0.2], clip = [0.1, 0.2] }\n",
     "cfg.toml:3:", "auv.speed_mps", "clip applies to normal only"},
    {"uniform on an integer key",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[time]\nmax_decisions = { uniform = [10.0, 20.0] }\n",
     "cfg.toml:4:17:", "time.max_decisions", "is an integer key"},
    {"a whole vector",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[target]\nstart_m = { uniform = [0.0, 1.0] }\n",
     "cfg.toml:4:11:", "target.start_m", "one distribution per component"},
    {"an unknown choice",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[target]\nmotion = { choice = [\"straight\", \"zigzag\"] "
     "}\n",
     "cfg.toml:4:10:", "target.motion", "choice value 1 (\"zigzag\")"},
    {"a number choice for a string key",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[target]\nmotion = { uniform = [0.0, 1.0] }\n",
     "cfg.toml:4:10:", "target.motion", "only { choice = [...] }"},
    {"random observation",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[observation]\nposition_scale_m = { uniform = [10.0, 20.0] "
     "}\n",
     "cfg.toml:4:", "observation.position_scale_m", "cannot be random"},
    {"an unknown randomizer key",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[random]\nrotatoin = \"any\"\n",
     "cfg.toml:4:", "random.rotatoin", "did you mean 'rotation'?"},
    {"a bad rotation", "[auv]\nstarts_m = [[16.0, 16.0]]\n[random]\nrotation = \"some\"\n",
     "cfg.toml:4:", "random.rotation", "must be one of \"none\", \"any\", \"quarter-turns\""},
    {"vortices without a magnitude",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[random.vortices]\ncount = 2\ncentre_m = [0.0, "
     "0.0]\ncore_radius_m = 1.0\n",
     "cfg.toml:", "random.vortices.peak_speed_mps",
     "give exactly one of peak_speed_mps and strength_m2ps"},
    {"a negative radius",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[random.obstacles]\ncount = 1\ncentre_m = [0.0, "
     "0.0]\nradius_m = { uniform = [-1.0, 1.0] }\n",
     "cfg.toml:6:", "random.obstacles.radius_m", "leaves the allowed range (0, 1000000]"},
    {"a float count",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[random.obstacles]\ncount = { uniform = [1.0, 2.0] "
     "}\ncentre_m = [0.0, 0.0]\nradius_m = 1.0\n",
     "cfg.toml:", "random.obstacles.count", "must be an integer or { int = [lo, hi] }"},
    {"transform of the double gyre",
     "[auv]\nstarts_m = [[16.0, 16.0]]\n[current]\nmodel = \"double-gyre\"\n[random]\nrotation = "
     "\"any\"\n",
     "cfg.toml:", "random.rotation", "apply only to the Lamb–Oseen current"},
    {"a misspelt key beside a distribution",
     "[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { uniform = [0.1, 0.2] }\nsped = 1.0\n",
     "cfg.toml:", "auv.sped", "unknown key"},
};

class DistributionErrorTest : public ::testing::TestWithParam<test::ErrorCase> {};

TEST_P(DistributionErrorTest, NamesTheFileTheKeyAndTheProblem) {
  const test::ErrorCase& c = GetParam();
  const std::string message = ParseError(c.toml);
  EXPECT_THAT(message, StartsWith(c.where)) << message;
  EXPECT_THAT(message, HasSubstr(c.key)) << message;
  EXPECT_THAT(message, HasSubstr(c.message)) << message;
}

INSTANTIATE_TEST_SUITE_P(Cases, DistributionErrorTest, ::testing::ValuesIn(kDistributionErrors),
                         [](const auto& info) {
                           std::string name = info.param.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

// Every suite task has its distribution version, which draws feasible instances of both splits.
TEST(ScenarioDistribution, EverySuiteTaskHasADistributionVersion) {
  for (const TaskSpec& task : kSuiteTasks) {
    const std::string name = std::string(task.name) + std::string(kDistributionTaskSuffix);
    SCOPED_TRACE(name);
    const Scenario fixed = load_scenario(std::string(task.name));
    const Scenario s = load_scenario(name);
    ASSERT_TRUE(is_distribution(s));
    EXPECT_EQ(s.num_auvs(), fixed.num_auvs());
    EXPECT_EQ(s.sensing.mode, fixed.sensing.mode);
    EXPECT_EQ(s.current.model, fixed.current.model);
    long long attempts = 0;
    std::set<std::string> distinct;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      for (const InstanceSplit split : {InstanceSplit::kTrain, InstanceSplit::kTest}) {
        const InstanceDraw draw = draw_instance(s, split, seed);
        attempts += draw.attempts;
        distinct.insert(Text(draw.scenario));
        EXPECT_GT(draw.scenario.observation.nearest_obstacles, 0);
      }
    }
    EXPECT_EQ(distinct.size(), 40U);
    EXPECT_LT(attempts, 40 * 20) << "more than 95% of the draws refused";
  }
}

TEST(ScenarioDistribution, SplitNames) {
  EXPECT_EQ(parse_split("test"), InstanceSplit::kTest);
  EXPECT_EQ(parse_split("train"), InstanceSplit::kTrain);
  EXPECT_EQ(split_name(InstanceSplit::kTest), "test");
  EXPECT_THROW(parse_split("validation"), std::invalid_argument);
}

}  // namespace
}  // namespace auvtrack
