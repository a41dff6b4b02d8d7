// The [sensing] table: its keys read back, its errors, and the suite's range-only scenario file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "error_cases.h"

namespace auvtrack {
namespace {

using test::ErrorCase;

std::string ParseError(std::string_view text) {
  return test::config_error_of([&] { parse_scenario(text, "cfg.toml"); });
}

TEST(SensingConfig, DefaultIsPerfect) {
  const Scenario paper = load_scenario("paper");
  EXPECT_EQ(paper.sensing.mode, SensingMode::kPerfect);
  EXPECT_EQ(Scenario{}.sensing.mode, SensingMode::kPerfect);
}

TEST(SensingConfig, ReadsEveryKey) {
  const Scenario s = parse_scenario(R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "range-only"
range_sigma_m = 0.25
bearing_sigma_rad = 0.5
max_range_m = 12.0
detection_probability = 0.75
measurement_period_s = 3.0
sharing_delay_s = 2.0
estimator = "particle"
process_noise_m2ps3 = 1e-4
particles = 500
prior_mean_m = [1.0, -2.0]
prior_position_sigma_m = 4.0
prior_velocity_sigma_mps = 0.02
)",
                                    "cfg.toml");
  const SensingConfig& c = s.sensing;
  EXPECT_EQ(c.mode, SensingMode::kRangeOnly);
  EXPECT_EQ(c.range_sigma_m, 0.25);
  EXPECT_EQ(c.bearing_sigma_rad, 0.5);
  EXPECT_EQ(c.max_range_m, 12.0);
  EXPECT_EQ(c.detection_probability, 0.75);
  EXPECT_EQ(c.measurement_period_s, 3.0);
  EXPECT_EQ(c.sharing_delay_s, 2.0);
  EXPECT_EQ(c.estimator, TargetEstimatorKind::kParticle);
  EXPECT_EQ(c.process_noise_m2ps3, 1e-4);
  EXPECT_EQ(c.particles, 500);
  EXPECT_EQ(c.prior_mean_m.x, 1.0);
  EXPECT_EQ(c.prior_mean_m.y, -2.0);
  EXPECT_EQ(c.prior_position_sigma_m, 4.0);
  EXPECT_EQ(c.prior_velocity_sigma_mps, 0.02);
  EXPECT_EQ(scenario_to_toml(parse_scenario(scenario_to_toml(s), "again")), scenario_to_toml(s));
}

// A period that is not a whole number of decisions is fine while sensing is perfect: the
// perfect default never depends on the time keys.
TEST(SensingConfig, PerfectModeIgnoresTheTimingRelations) {
  EXPECT_EQ(ParseError(R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
measurement_period_s = 0.25
)"),
            "");
}

// The decision interval of these texts is 1 s (the default time table).
constexpr ErrorCase kSensingErrorCases[] = {
    {"UnknownMode", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "sonar"
)",
     "cfg.toml:4:", "sensing.mode", "range-only"},
    {"UnknownEstimator", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
estimator = "kalman"
)",
     "cfg.toml:4:", "sensing.estimator", "particle"},
    {"NegativeRangeSigma", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
range_sigma_m = -0.1
)",
     "cfg.toml:4:", "sensing.range_sigma_m", "must be in [0, 1000]"},
    {"NegativeBearingSigma", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
bearing_sigma_rad = -0.01
)",
     "cfg.toml:4:", "sensing.bearing_sigma_rad", "must be in [0, "},
    {"ZeroMaxRange", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
max_range_m = 0.0
)",
     "cfg.toml:4:", "sensing.max_range_m", "must be in (0, "},
    {"DetectionProbabilityAboveOne", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
detection_probability = 1.5
)",
     "cfg.toml:4:", "sensing.detection_probability", "must be in [0, 1]"},
    {"DetectionProbabilityNegative", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
detection_probability = -0.1
)",
     "cfg.toml:4:", "sensing.detection_probability", "must be in [0, 1]"},
    {"ZeroPeriod", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
measurement_period_s = 0.0
)",
     "cfg.toml:4:", "sensing.measurement_period_s", "must be in (0, "},
    {"PeriodNotAMultipleOfTheDecision", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "range-bearing"
measurement_period_s = 2.5
)",
     "cfg.toml:5:", "sensing.measurement_period_s",
     "must be a positive whole multiple of the decision interval"},
    {"PeriodShorterThanTheDecision", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "range-only"
measurement_period_s = 0.5
)",
     "cfg.toml:5:", "sensing.measurement_period_s", "positive whole multiple"},
    {"PeriodAfterTheDecisionChanged", R"([auv]
starts_m = [[16.0, 16.0]]
[time]
substeps_per_decision = 7
[sensing]
mode = "range-only"
)",
     "cfg.toml:", "sensing.measurement_period_s", "= 0.7000000000000001 s (got 1)"},
    {"NegativeDelay", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
sharing_delay_s = -1.0
)",
     "cfg.toml:4:", "sensing.sharing_delay_s", "must be in [0, "},
    {"DelayNotAMultipleOfTheDecision", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "range-only"
sharing_delay_s = 0.5
)",
     "cfg.toml:5:", "sensing.sharing_delay_s", "must be a whole multiple of the decision"},
    {"NegativeProcessNoise", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
process_noise_m2ps3 = -1e-6
)",
     "cfg.toml:4:", "sensing.process_noise_m2ps3", "must be in [0, "},
    {"TooFewParticles", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
particles = 5
)",
     "cfg.toml:4:", "sensing.particles", "must be in [10, "},
    {"FractionalParticles", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
particles = 100.5
)",
     "cfg.toml:4:", "sensing.particles", "integer"},
    {"ZeroPriorSigma", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
prior_position_sigma_m = 0.0
)",
     "cfg.toml:4:", "sensing.prior_position_sigma_m", "must be in (0, "},
    {"ZeroPriorVelocitySigma", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
prior_velocity_sigma_mps = 0.0
)",
     "cfg.toml:4:", "sensing.prior_velocity_sigma_mps", "must be in (0, "},
    {"NonFinitePriorMean", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
prior_mean_m = [nan, 0.0]
)",
     "cfg.toml:4:", "sensing.prior_mean_m", "finite"},
    {"ParticleFilterWithoutRangeNoise", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "range-only"
estimator = "particle"
range_sigma_m = 0.0
)",
     "cfg.toml:6:", "sensing.range_sigma_m", "must be > 0 with the particle estimator"},
    {"ParticleFilterWithoutBearingNoise", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
mode = "range-bearing"
estimator = "particle"
bearing_sigma_rad = 0.0
)",
     "cfg.toml:6:", "sensing.bearing_sigma_rad", "must be > 0 with the particle estimator"},
    {"UnknownSensingKey", R"([auv]
starts_m = [[16.0, 16.0]]
[sensing]
range_noise_m = 0.1
)",
     "cfg.toml:4:", "sensing.range_noise_m", "unknown key"},
};
AUVTRACK_ERROR_CASE_TESTS(SensingErrorTest, kSensingErrorCases, ParseError);

// `relative` found above the working directory or the test executable (the source tree), or
// nothing (a build outside it).
std::optional<std::filesystem::path> FindInRepository(const std::filesystem::path& relative) {
  std::error_code error;
  std::vector<std::filesystem::path> starts = {std::filesystem::current_path(error)};
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) starts.push_back(exe.parent_path());
  for (std::filesystem::path dir : starts) {
    for (; !dir.empty(); dir = dir.parent_path()) {
      if (std::filesystem::exists(dir / relative, error)) return dir / relative;
      if (dir == dir.root_path()) break;
    }
  }
  return std::nullopt;
}

// The suite's range-only scenario file, through the file loader.
TEST(SensingScenarioFile, RangeOnlySonarLoads) {
  const std::optional<std::filesystem::path> path =
      FindInRepository("scenarios/range-only-sonar.toml");
  if (!path) GTEST_SKIP() << "scenarios/range-only-sonar.toml not found above the build directory";
  const Scenario s = load_scenario(path->string());
  EXPECT_EQ(s.name, "range-only-sonar");
  EXPECT_EQ(s.sensing.mode, SensingMode::kRangeOnly);
  EXPECT_EQ(s.sensing.range_sigma_m, 0.1);
  EXPECT_EQ(s.sensing.max_range_m, 15.0);
  EXPECT_EQ(s.sensing.detection_probability, 0.8);
  EXPECT_EQ(s.sensing.measurement_period_s, 2.0);
  // Everything but [sensing] and the name is the paper preset.
  Scenario paper = load_scenario("paper");
  paper.name = s.name;
  paper.description = s.description;
  paper.sensing = s.sensing;
  EXPECT_EQ(scenario_to_toml(s), scenario_to_toml(paper));
}

}  // namespace
}  // namespace auvtrack
