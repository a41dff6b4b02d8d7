// The field lists: the key references generated from them, the range of every numeric key, the
// presets' output and the paper preset's pinned keys.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "config/field_list.h"
#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "error_cases.h"

namespace auvtrack {
namespace {

using config_detail::KeyInfo;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// ---------------------------------------------------------------------------------------------
// The key references in docs/reference/ are generated from the field lists.

// `relative` (a path in the repository) found above the working directory or the test
// executable, or nothing (a build outside the source tree).
std::optional<std::filesystem::path> FindInRepository(const std::filesystem::path& relative) {
  std::error_code error;
  std::vector<std::filesystem::path> starts = {std::filesystem::current_path(error)};
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) starts.push_back(exe.parent_path());
  for (std::filesystem::path dir : starts) {
    for (; !dir.empty(); dir = dir.parent_path()) {
      if (std::filesystem::exists(dir / relative, error) &&
          std::filesystem::exists(dir / "src/config/field_list.h", error)) {
        return dir / relative;
      }
      if (dir == dir.root_path()) break;
    }
  }
  return std::nullopt;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The first line where `a` and `b` differ, for the failure message.
std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream as(a), bs(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(as, la));
    const bool more_b = static_cast<bool>(std::getline(bs, lb));
    if (!more_a && !more_b) return "(no line differs; line endings?)";
    if (!more_a || !more_b || la != lb) {
      return "line " + std::to_string(line) + ":\n  committed: " + (more_a ? la : "(end)") +
             "\n  generated: " + (more_b ? lb : "(end)");
    }
  }
}

// Compares docs/reference/<name> with `generated`; with AUVTRACK_UPDATE_DOCS=DIR set, writes
// `generated` to DIR/<name> instead.
void ExpectCommittedReference(const std::string& name, const std::string& generated) {
  if (const char* update = std::getenv("AUVTRACK_UPDATE_DOCS"); update && *update) {
    const std::filesystem::path path = std::filesystem::path(update) / name;
    std::ofstream out(path, std::ios::binary);
    out << generated;
    out.close();
    ASSERT_TRUE(out) << "cannot write " << path;
    std::cout << "wrote " << path << "\n";
    return;
  }
  const std::optional<std::filesystem::path> path =
      FindInRepository(std::filesystem::path("docs/reference") / name);
  if (!path) {
    GTEST_SKIP() << "docs/reference/" << name << " not found above the build directory";
  }
  const std::string committed = ReadFile(*path);
  EXPECT_TRUE(committed == generated)
      << "docs/reference/" << name
      << " is not what the field lists generate. Regenerate it from the repository root with\n"
         "  AUVTRACK_UPDATE_DOCS=docs/reference build/auvtrack_tests "
         "--gtest_filter='ConfigKeyDocs.*'\nFirst difference at "
      << FirstDifference(committed, generated);
}

TEST(ConfigKeyDocs, TrainKeysAreTheCommittedReference) {
  ExpectCommittedReference("train-keys.md", train_keys_markdown());
}

TEST(ConfigKeyDocs, ScenarioKeysAreTheCommittedReference) {
  ExpectCommittedReference("scenario-keys.md", scenario_keys_markdown());
}

// Every leaf key of a resolved scenario table with its value as the writer prints it; arrays of
// tables element by element ("obstacle[1].radius_m").
void FlattenScenario(const toml::table& table, const std::string& prefix,
                     std::map<std::string, std::string>& out) {
  for (auto&& [key, node] : table) {
    const std::string path =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      FlattenScenario(*sub, path, out);
    } else if (const toml::array* array = node.as_array();
               array && !array->empty() && array->is_array_of_tables()) {
      for (std::size_t i = 0; i < array->size(); ++i) {
        FlattenScenario(*array->get(i)->as_table(), path + "[" + std::to_string(i) + "]", out);
      }
    } else {
      toml::table one;
      one.insert(key.str(), node);
      const std::string text = config_detail::format_toml(one);  // "key = value\n"
      const std::size_t start = text.find(" = ") + 3;
      out[path] = text.substr(start, text.find_last_not_of('\n') + 1 - start);
    }
  }
}

// docs/reference/suite-keys.md: per preset other than paper, every key whose resolved value
// differs from paper's (name and description aside).
std::string SuiteKeysMarkdown() {
  std::map<std::string, std::string> paper;
  FlattenScenario(scenario_to_table(load_scenario(std::string(kDefaultScenarioName))), "", paper);
  std::string md =
      "<!-- Generated by tests/config/config_keys_test.cpp (SuiteKeysMarkdown) from the resolved\n"
      "     scenario presets: do not edit. Regenerate with\n"
      "     AUVTRACK_UPDATE_DOCS=docs/reference build/auvtrack_tests "
      "--gtest_filter='ConfigKeyDocs.*' -->\n"
      "# How the presets differ from `paper`\n\n"
      "Every key whose value in the resolved preset (`auvtrack scenarios`, scenarios/NAME.toml) "
      "differs from the `paper` preset's; `name` and `description` aside. Array-of-table "
      "elements are numbered from 0; \"(none)\" marks an element one of the two lacks. "
      "docs/suite.md describes the tasks.\n";
  for (const PresetInfo& preset : scenario_presets()) {
    if (preset.name == kDefaultScenarioName) continue;
    std::map<std::string, std::string> keys;
    FlattenScenario(scenario_to_table(load_scenario(preset.name)), "", keys);
    md += "\n## `" + preset.name + "`\n\n" + preset.description + "\n\n";
    md += "| key | `paper` | `" + preset.name + "` |\n|---|---|---|\n";
    std::map<std::string, std::string> all = paper;
    all.insert(keys.begin(), keys.end());
    for (const auto& [key, unused] : all) {
      if (key == "name" || key == "description") continue;
      const auto a = paper.find(key);
      const auto b = keys.find(key);
      const std::string in_paper = a == paper.end() ? "(none)" : "`" + a->second + "`";
      const std::string in_preset = b == keys.end() ? "(none)" : "`" + b->second + "`";
      if (in_paper != in_preset) md += "| `" + key + "` | " + in_paper + " | " + in_preset + " |\n";
    }
  }
  return md;
}

TEST(ConfigKeyDocs, SuiteKeysAreTheCommittedReference) {
  ExpectCommittedReference("suite-keys.md", SuiteKeysMarkdown());
}

TEST(ConfigKeyDocs, EveryKeyHasARowWithItsRangeAndMeaning) {
  const std::string train = train_keys_markdown();
  for (const KeyInfo& key : config_detail::train_keys(TrainConfig{})) {
    SCOPED_TRACE(key.path);
    EXPECT_FALSE(key.meaning.empty());
    EXPECT_THAT(train, HasSubstr("| `" + key.key + "` | " + key.type + " |"));
    if (key.is_number) {
      EXPECT_THAT(train, HasSubstr("`" + key.range + "`"));
    }
  }
  const std::string scenario = scenario_keys_markdown();
  for (const KeyInfo& key : config_detail::scenario_keys(load_scenario("paper"))) {
    SCOPED_TRACE(key.path);
    EXPECT_FALSE(key.meaning.empty());
    EXPECT_THAT(scenario, HasSubstr("| `" + key.key + "` | " + key.type + " |"));
  }
  EXPECT_THAT(train, HasSubstr("\n## [train]\n"));
  EXPECT_THAT(train, HasSubstr("| `actor_lr` | float | `0.001` | `0.0003` | - | `(0, 1]` |"));
  EXPECT_THAT(train,
              HasSubstr("| `threads` | integer (32-bit) | `2` | `2` | threads | `1 or 2` |"));
  EXPECT_THAT(train,
              HasSubstr("| `algorithm` | \"masac\" \\| \"maddpg\" \\| \"matd3\" \\| \"mappo\" |"));
  EXPECT_THAT(scenario, HasSubstr("\n## [[current.vortex]]\n"));
  EXPECT_THAT(scenario, HasSubstr("\n## [current.drag]\n"));
  EXPECT_THAT(scenario, HasSubstr("| `centre_m` | [x, y] floats | required | m |"));
  EXPECT_THAT(scenario, HasSubstr("| `speed_mps` | float | `0.1` | m/s | `(0, 100]` |"));
}

// ---------------------------------------------------------------------------------------------
// Every numeric key has finite limits; the value just beyond each is refused, naming the key.

std::vector<KeyInfo> NumericKeys(std::vector<KeyInfo> keys) {
  std::erase_if(keys, [](const KeyInfo& key) { return !key.is_number; });
  return keys;
}

TEST(ConfigLimits, EveryNumericKeyHasFiniteLimits) {
  std::vector<KeyInfo> keys = NumericKeys(config_detail::train_keys(TrainConfig{}));
  const std::vector<KeyInfo> scenario = NumericKeys(config_detail::scenario_keys(Scenario{}));
  keys.insert(keys.end(), scenario.begin(), scenario.end());
  for (const KeyInfo& key : keys) {
    SCOPED_TRACE(key.path);
    EXPECT_TRUE(key.bounds.bounded());
    EXPECT_LT(key.bounds.min, key.bounds.max);
    // float32 holds the limits.
    EXPECT_LE(std::abs(key.bounds.max), 1e15);
    EXPECT_LE(std::abs(key.bounds.min), 1e15);
  }
}

// The value just beyond a limit of `key`: the open limit itself, else the next number out.
double Beyond(const KeyInfo& key, bool above) {
  const config_detail::Bounds& b = key.bounds;
  const double limit = above ? b.max : b.min;
  const bool open = above ? b.max_open : b.min_open;
  if (open) return limit;
  if (key.integer) return limit + (above ? 1.0 : -1.0);
  return std::nextafter(limit, above ? std::numeric_limits<double>::infinity()
                                     : -std::numeric_limits<double>::infinity());
}

// The node that `key` is written as with the value `value`.
toml::array OneElement(toml::array element) {
  toml::array out;
  out.push_back(std::move(element));
  return out;
}

void SetValue(toml::table& table, const KeyInfo& key, double value) {
  // The table the key is in: follow the path; for an array of tables, its first element.
  toml::table* at = &table;
  std::string rest = key.table;
  while (!rest.empty()) {
    const std::size_t dot = rest.find('.');
    const std::string part = rest.substr(0, dot);
    rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
    toml::node* node = at->get(part);
    ASSERT_NE(node, nullptr) << part;
    at = node->is_array() ? (*node->as_array())[0].as_table() : node->as_table();
    ASSERT_NE(at, nullptr) << part;
  }
  const auto number = [&]() -> toml::array {
    toml::array a;
    if (key.integer) {
      a.push_back(static_cast<std::int64_t>(value));
    } else {
      a.push_back(value);
    }
    return a;
  };
  if (key.is_vector && key.is_list) {
    at->insert_or_assign(key.key, OneElement(toml::array{value, 0.0}));
  } else if (key.is_vector) {
    at->insert_or_assign(key.key, toml::array{0.0, value});
  } else if (key.is_list) {
    at->insert_or_assign(key.key, number());
  } else if (key.integer) {
    at->insert_or_assign(key.key, static_cast<std::int64_t>(value));
  } else {
    at->insert_or_assign(key.key, value);
  }
}

// "current.vortex[].centre_m" -> "current.vortex[0].centre_m"; lists name their first element.
std::string ErrorKey(const KeyInfo& key) {
  std::string path = key.path;
  if (const std::size_t at = path.find("[]"); at != std::string::npos) path.replace(at, 2, "[0]");
  if (key.is_list) path += "[0]";
  return path;
}

TEST(ConfigLimits, JustBeyondEachTrainLimitIsRefused) {
  for (const KeyInfo& key : NumericKeys(config_detail::train_keys(TrainConfig{}))) {
    for (const bool above : {false, true}) {
      SCOPED_TRACE(key.path + (above ? " above " : " below ") + key.range);
      toml::table document{{"train", train_config_to_table(TrainConfig{})}};
      toml::table& train = *document["train"].as_table();
      train.erase("preset");
      SetValue(document, key, Beyond(key, above));
      const std::string error = test::config_error_of(
          [&] { train_config_from_table(train, "limits.toml", TrainConfig{}); });
      EXPECT_THAT(error, AllOf(StartsWith("limits.toml: " + ErrorKey(key) + ": must be "),
                               HasSubstr(key.range)));
    }
  }
}

TEST(ConfigLimits, JustBeyondEachScenarioLimitIsRefused) {
  const Scenario paper = load_scenario("paper");
  for (const KeyInfo& key : NumericKeys(config_detail::scenario_keys(paper))) {
    for (const bool above : {false, true}) {
      SCOPED_TRACE(key.path + (above ? " above " : " below ") + key.range);
      toml::table table = scenario_to_table(paper);
      SetValue(table, key, Beyond(key, above));
      const std::string error =
          test::config_error_of([&] { scenario_from_table(table, "limits.toml"); });
      EXPECT_THAT(error, AllOf(StartsWith("limits.toml: " + ErrorKey(key) + ": must be "),
                               HasSubstr(key.range)));
    }
  }
}

std::string TrainError(std::string_view text) {
  return test::config_error_of([&] { parse_train_config(text, "cfg.toml"); });
}

std::string ScenarioError(std::string_view text) {
  return test::config_error_of([&] { parse_scenario(text, "cfg.toml"); });
}

// Values that passed validation and then failed inside LibTorch or gave NaN.
TEST(ConfigLimits, ValuesThatOverflowFloat32AreRefused) {
  EXPECT_EQ(TrainError("[train]\nactor_lr = 1e300\n"),
            "cfg.toml:2:12: train.actor_lr: must be in (0, 1] (got 1e+300)");
  EXPECT_EQ(TrainError("[train]\ngrad_clip_norm = 1e300\n"),
            "cfg.toml:2:18: train.grad_clip_norm: must be in [0, 1000000] (got 1e+300)");
  EXPECT_EQ(TrainError("[train]\nclip_ratio = 1e300\n"),
            "cfg.toml:2:14: train.clip_ratio: must be in (0, 10] (got 1e+300)");
  EXPECT_EQ(TrainError("[train]\nvalue_clip = 1e300\n"),
            "cfg.toml:2:14: train.value_clip: must be in [0, 1000] (got 1e+300)");
  EXPECT_EQ(TrainError("[train]\nbuffer_size = 4611686018427387904\n"),
            "cfg.toml:2:15: train.buffer_size: must be in [1, 100000000] (got "
            "4611686018427387904)");

  constexpr std::string_view kStarts = "[auv]\nstarts_m = [[16.0, 16.0]]\n";
  const std::pair<std::string_view, std::string_view> cases[] = {
      {"[time]\nphysics_dt_s = 1e300\n", "time.physics_dt_s: must be in (0, 10]"},
      {"[[current.vortex]]\ncentre_m = [1.0, 1.0]\ncore_radius_m = 1.0\nstrength_m2ps = 1e300\n",
       "current.vortex[0].strength_m2ps: must be in [-10000, 10000]"},
      {"[auv]\nspeed_mps = 1e300\n", "auv.speed_mps: must be in (0, 100]"},
      {"[target]\nspeed_mps = 1e300\n", "target.speed_mps: must be in [0, 100]"},
      {"[reward]\nstandoff_radius_m = 1e300\n",
       "reward.standoff_radius_m: must be in (0, 1000000]"},
      {"[reward]\nformation_mu = 1e300\n", "reward.formation_mu: must be in [-1000, 1000]"},
      {"[reward]\nformation_distance_m = 1e300\n",
       "reward.formation_distance_m: must be in [0, 1000000]"},
  };
  for (const auto& [text, message] : cases) {
    SCOPED_TRACE(text);
    // The [auv] case adds its key to the starts' table.
    const std::string file = text.starts_with("[auv]")
                                 ? std::string(kStarts) + std::string(text.substr(6))
                                 : std::string(kStarts) + std::string(text);
    EXPECT_THAT(ScenarioError(file),
                AllOf(StartsWith("cfg.toml:"), HasSubstr(std::string(message) + " (got 1e+300)")));
  }
}

// ---------------------------------------------------------------------------------------------
// Relations between keys point at the key the file wrote.

TEST(ConfigRelations, PointAtTheKeyInTheFile) {
  // noise_end keeps the tuned default (0.05); the file wrote noise_start on line 3.
  EXPECT_EQ(TrainError("[train]\nepisodes = 3\nnoise_start = 0.01\n"),
            "cfg.toml:3:15: train.noise_end: must be <= train.noise_start (got 0.05 > 0.01)");
  EXPECT_EQ(TrainError("[train]\nnoise_end = 0.5\n"),
            "cfg.toml:2:13: train.noise_end: must be <= train.noise_start (got 0.5 > 0.3)");
  EXPECT_EQ(TrainError("[train]\nbatch_size = 2000000\n"),
            "cfg.toml:2:14: train.buffer_size: must be >= train.batch_size (got 1000000 < "
            "2000000)");
  EXPECT_EQ(TrainError("[train]\nnum_envs = 4\nrollout_steps = 1\n"),
            "cfg.toml:3:17: train.minibatches: must be <= train.rollout_steps * train.num_envs = "
            "4 (got 8)");
  EXPECT_EQ(TrainError("[train]\nnum_envs = 4096\nrollout_steps = 1000000\n"),
            "cfg.toml:3:17: train.rollout_steps: must be <= 100000000 / train.num_envs = 24414 "
            "(got 1000000)");
  EXPECT_EQ(ScenarioError("[auv]\nstarts_m = [[16.0, 16.0]]\nyaw_rate_max_radps = -2.0\n"),
            "cfg.toml:3:22: auv.yaw_rate_min_radps: must be <= auv.yaw_rate_max_radps (got "
            "-1.0471975511965976 > -2)");
  EXPECT_EQ(ScenarioError("[auv]\nstarts_m = [[16.0, 16.0]]\n[success]\nband_outer_m = 1.0\n"),
            "cfg.toml:4:16: success.band_inner_m: must be < success.band_outer_m (got 1.8 >= 1)");
}

// ---------------------------------------------------------------------------------------------
// The writers' output for the presets.

// scenario_to_toml and train_config_to_toml of the presets as the hand-written schema code
// wrote them before the field lists: the field lists write the same bytes (the train presets'
// text was compared byte for byte when the lists replaced that code; the test below lets a new
// [train] key add its line).
constexpr std::pair<std::string_view, std::string_view> kScenarioGolden[] = {
    {"paper",
     R"golden(description = "Table I / Section IV with the time-scale reading of docs/model.md: decisions every 1 s, 2000 s episodes"
name = "paper"
terminate_on_collision = false

[arena]
half_width_m = 20.0

[auv]
heading_bias_rad = 0.0
heading_max_rad = 4.71238898038469
heading_min_rad = 3.141592653589793
model = "kinematic"
safety_radius_m = 0.05
speed_mps = 0.1
starts_m = [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]]
surge = "held"
surge_max_mps = 0.2
surge_min_mps = 0.0
yaw_rate_max_radps = 1.0471975511965976
yaw_rate_min_radps = -1.0471975511965976

[auv.dynamics]
added_inertia_yaw_kgm2 = 0.222
added_mass_surge_kg = 6.36
added_mass_sway_kg = 7.12
autopilot_period_s = 0.1
damping_surge_linear = 13.7
damping_surge_quadratic = 141.0
damping_sway_linear = 0.0
damping_sway_quadratic = 217.0
damping_yaw_linear = 0.0
damping_yaw_quadratic = 1.5
failed_thruster = 1
failed_thruster_auv = 0
hold_sway = true
inertia_z_kgm2 = 0.37
integration_steps = 2
mass_kg = 13.5
surge_time_constant_s = 1.0
sway_time_constant_s = 1.0
thrust_forward_max_n = 30.4
thrust_reverse_max_n = 30.4
thruster_angle_rad = 0.7853981633974483
thruster_time_constant_s = 0.1
thruster_x_m = 0.156
thruster_y_m = 0.111
vehicle = "bluerov2"
yaw_rate_time_constant_s = 0.5

[current]
background_mps = [0.0, 0.0]
coupling = "advection"
depth_index = 0
file = ""
file_checksum = ""
max_memory_mib = 1024
model = "lamb-oseen"
origin_lon_lat_deg = [0.0, 0.0]
scale = 1.0
source = "analytic"
start_time = ""
u_variable = ""
v_variable = ""

[current.double_gyre]
amplitude_mps = 0.05
angular_frequency_radps = 0.01
epsilon = 0.25

[current.drag]
drag_coefficient = 1.0
gain_mps_per_n = 1.0
reference_radius_m = 0.05
water_density_kgpm3 = 1025.0

[[current.vortex]]
centre_m = [15.7, 1.0]
core_radius_m = 0.4
drift_mps = [0.0, 0.0]
strength_m2ps = 0.02
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [-5.9, -5.3]
core_radius_m = 1.0
drift_mps = [0.0, 0.0]
strength_m2ps = 0.05
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [10.0, 5.2]
core_radius_m = 0.4
drift_mps = [0.0, 0.0]
strength_m2ps = 0.02
viscosity_m2ps = 0.0

[mpc]
clearance_margin_m = 0.15
current_forecast = "gradient"
current_history_decisions = 5
discount = 0.97
guidance_candidates = true
horizon_decisions = 40
iterations = 2
noise_radps = 0.35
oracle_substeps = 2
samples = 40
temperature = 0.5
terminal_weight = 5.0
threads = 1
weight_arena_exit = 5000.0
weight_clearance = 5.0
weight_contact = 200.0
weight_distance = 0.1
weight_outside_band = 1.0
weight_spacing = 1.0

[observation]
arena_edge = false
frame = "body"
guidance = "off"
nearest_obstacles = 0
position_scale_m = 20.0

[[obstacle]]
centre_m = [7.0, 8.0]
radius_m = 1.85
velocity_mps = [0.0, 0.0]

[reward]
collision_auv = -5.0
collision_obstacle = -9.0
collision_target = -5.0
follow_a = 6.0
follow_c = -25.0
formation_distance_m = 0.0
formation_mu = 0.1
mode = "team"
standoff_radius_m = 2.0
weight_approach = 1.0
weight_collision = 1.0
weight_follow = 1.0
weight_formation = 1.0

[sensing]
bearing_sigma_rad = 0.02
detection_probability = 1.0
estimator = "ekf"
max_range_m = 15.0
measurement_period_s = 1.0
mode = "perfect"
particles = 2000
prior_mean_m = [0.0, 0.0]
prior_position_sigma_m = 10.0
prior_velocity_sigma_mps = 0.05
process_noise_m2ps3 = 1e-06
range_sigma_m = 0.1
sharing_delay_s = 0.0

[success]
band_inner_m = 1.8
band_outer_m = 2.2

[target]
evasive_range_m = 5.0
heading_rad = 2.827433388230814
max_turn_rate_radps = 0.05
motion = "straight"
safety_radius_m = 0.05
speed_mps = 0.01
start_m = [0.0, 0.0]
turn_interval_s = 50.0

[time]
max_decisions = 2000
physics_dt_s = 0.1
substeps_per_decision = 10
)golden"},
    {"paper-literal",
     R"golden(description = "Table I / Section IV as printed: decision = physics step = 0.1 s, 2000 steps (infeasible: docs/model.md#time-scale)"
name = "paper-literal"
terminate_on_collision = false

[arena]
half_width_m = 20.0

[auv]
heading_bias_rad = 0.0
heading_max_rad = 4.71238898038469
heading_min_rad = 3.141592653589793
model = "kinematic"
safety_radius_m = 0.05
speed_mps = 0.1
starts_m = [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]]
surge = "held"
surge_max_mps = 0.2
surge_min_mps = 0.0
yaw_rate_max_radps = 1.0471975511965976
yaw_rate_min_radps = -1.0471975511965976

[auv.dynamics]
added_inertia_yaw_kgm2 = 0.222
added_mass_surge_kg = 6.36
added_mass_sway_kg = 7.12
autopilot_period_s = 0.1
damping_surge_linear = 13.7
damping_surge_quadratic = 141.0
damping_sway_linear = 0.0
damping_sway_quadratic = 217.0
damping_yaw_linear = 0.0
damping_yaw_quadratic = 1.5
failed_thruster = 1
failed_thruster_auv = 0
hold_sway = true
inertia_z_kgm2 = 0.37
integration_steps = 2
mass_kg = 13.5
surge_time_constant_s = 1.0
sway_time_constant_s = 1.0
thrust_forward_max_n = 30.4
thrust_reverse_max_n = 30.4
thruster_angle_rad = 0.7853981633974483
thruster_time_constant_s = 0.1
thruster_x_m = 0.156
thruster_y_m = 0.111
vehicle = "bluerov2"
yaw_rate_time_constant_s = 0.5

[current]
background_mps = [0.0, 0.0]
coupling = "advection"
depth_index = 0
file = ""
file_checksum = ""
max_memory_mib = 1024
model = "lamb-oseen"
origin_lon_lat_deg = [0.0, 0.0]
scale = 1.0
source = "analytic"
start_time = ""
u_variable = ""
v_variable = ""

[current.double_gyre]
amplitude_mps = 0.05
angular_frequency_radps = 0.01
epsilon = 0.25

[current.drag]
drag_coefficient = 1.0
gain_mps_per_n = 1.0
reference_radius_m = 0.05
water_density_kgpm3 = 1025.0

[[current.vortex]]
centre_m = [15.7, 1.0]
core_radius_m = 0.4
drift_mps = [0.0, 0.0]
strength_m2ps = 0.02
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [-5.9, -5.3]
core_radius_m = 1.0
drift_mps = [0.0, 0.0]
strength_m2ps = 0.05
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [10.0, 5.2]
core_radius_m = 0.4
drift_mps = [0.0, 0.0]
strength_m2ps = 0.02
viscosity_m2ps = 0.0

[mpc]
clearance_margin_m = 0.15
current_forecast = "gradient"
current_history_decisions = 5
discount = 0.97
guidance_candidates = true
horizon_decisions = 40
iterations = 2
noise_radps = 0.35
oracle_substeps = 2
samples = 40
temperature = 0.5
terminal_weight = 5.0
threads = 1
weight_arena_exit = 5000.0
weight_clearance = 5.0
weight_contact = 200.0
weight_distance = 0.1
weight_outside_band = 1.0
weight_spacing = 1.0

[observation]
arena_edge = false
frame = "body"
guidance = "off"
nearest_obstacles = 0
position_scale_m = 20.0

[[obstacle]]
centre_m = [7.0, 8.0]
radius_m = 1.85
velocity_mps = [0.0, 0.0]

[reward]
collision_auv = -5.0
collision_obstacle = -9.0
collision_target = -5.0
follow_a = 6.0
follow_c = -25.0
formation_distance_m = 0.0
formation_mu = 0.1
mode = "team"
standoff_radius_m = 2.0
weight_approach = 1.0
weight_collision = 1.0
weight_follow = 1.0
weight_formation = 1.0

[sensing]
bearing_sigma_rad = 0.02
detection_probability = 1.0
estimator = "ekf"
max_range_m = 15.0
measurement_period_s = 1.0
mode = "perfect"
particles = 2000
prior_mean_m = [0.0, 0.0]
prior_position_sigma_m = 10.0
prior_velocity_sigma_mps = 0.05
process_noise_m2ps3 = 1e-06
range_sigma_m = 0.1
sharing_delay_s = 0.0

[success]
band_inner_m = 1.8
band_outer_m = 2.2

[target]
evasive_range_m = 5.0
heading_rad = 2.827433388230814
max_turn_rate_radps = 0.05
motion = "straight"
safety_radius_m = 0.05
speed_mps = 0.01
start_m = [0.0, 0.0]
turn_interval_s = 50.0

[time]
max_decisions = 2000
physics_dt_s = 0.1
substeps_per_decision = 1
)golden"},
    {"strong-currents",
     R"golden(description = "paper with Fig. 2's vortices (radii 4, 10, 4 m; strengths 8, 20, 8 m²/s; docs/model.md#current-strength)"
name = "strong-currents"
terminate_on_collision = false

[arena]
half_width_m = 20.0

[auv]
heading_bias_rad = 0.0
heading_max_rad = 4.71238898038469
heading_min_rad = 3.141592653589793
model = "kinematic"
safety_radius_m = 0.05
speed_mps = 0.1
starts_m = [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]]
surge = "held"
surge_max_mps = 0.2
surge_min_mps = 0.0
yaw_rate_max_radps = 1.0471975511965976
yaw_rate_min_radps = -1.0471975511965976

[auv.dynamics]
added_inertia_yaw_kgm2 = 0.222
added_mass_surge_kg = 6.36
added_mass_sway_kg = 7.12
autopilot_period_s = 0.1
damping_surge_linear = 13.7
damping_surge_quadratic = 141.0
damping_sway_linear = 0.0
damping_sway_quadratic = 217.0
damping_yaw_linear = 0.0
damping_yaw_quadratic = 1.5
failed_thruster = 1
failed_thruster_auv = 0
hold_sway = true
inertia_z_kgm2 = 0.37
integration_steps = 2
mass_kg = 13.5
surge_time_constant_s = 1.0
sway_time_constant_s = 1.0
thrust_forward_max_n = 30.4
thrust_reverse_max_n = 30.4
thruster_angle_rad = 0.7853981633974483
thruster_time_constant_s = 0.1
thruster_x_m = 0.156
thruster_y_m = 0.111
vehicle = "bluerov2"
yaw_rate_time_constant_s = 0.5

[current]
background_mps = [0.0, 0.0]
coupling = "advection"
depth_index = 0
file = ""
file_checksum = ""
max_memory_mib = 1024
model = "lamb-oseen"
origin_lon_lat_deg = [0.0, 0.0]
scale = 1.0
source = "analytic"
start_time = ""
u_variable = ""
v_variable = ""

[current.double_gyre]
amplitude_mps = 0.05
angular_frequency_radps = 0.01
epsilon = 0.25

[current.drag]
drag_coefficient = 1.0
gain_mps_per_n = 1.0
reference_radius_m = 0.05
water_density_kgpm3 = 1025.0

[[current.vortex]]
centre_m = [15.7, 1.0]
core_radius_m = 4.0
drift_mps = [0.0, 0.0]
strength_m2ps = 8.0
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [-5.9, -5.3]
core_radius_m = 10.0
drift_mps = [0.0, 0.0]
strength_m2ps = 20.0
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [10.0, 5.2]
core_radius_m = 4.0
drift_mps = [0.0, 0.0]
strength_m2ps = 8.0
viscosity_m2ps = 0.0

[mpc]
clearance_margin_m = 0.15
current_forecast = "gradient"
current_history_decisions = 5
discount = 0.97
guidance_candidates = true
horizon_decisions = 40
iterations = 2
noise_radps = 0.35
oracle_substeps = 2
samples = 40
temperature = 0.5
terminal_weight = 5.0
threads = 1
weight_arena_exit = 5000.0
weight_clearance = 5.0
weight_contact = 200.0
weight_distance = 0.1
weight_outside_band = 1.0
weight_spacing = 1.0

[observation]
arena_edge = false
frame = "body"
guidance = "off"
nearest_obstacles = 0
position_scale_m = 20.0

[[obstacle]]
centre_m = [7.0, 8.0]
radius_m = 1.85
velocity_mps = [0.0, 0.0]

[reward]
collision_auv = -5.0
collision_obstacle = -9.0
collision_target = -5.0
follow_a = 6.0
follow_c = -25.0
formation_distance_m = 0.0
formation_mu = 0.1
mode = "team"
standoff_radius_m = 2.0
weight_approach = 1.0
weight_collision = 1.0
weight_follow = 1.0
weight_formation = 1.0

[sensing]
bearing_sigma_rad = 0.02
detection_probability = 1.0
estimator = "ekf"
max_range_m = 15.0
measurement_period_s = 1.0
mode = "perfect"
particles = 2000
prior_mean_m = [0.0, 0.0]
prior_position_sigma_m = 10.0
prior_velocity_sigma_mps = 0.05
process_noise_m2ps3 = 1e-06
range_sigma_m = 0.1
sharing_delay_s = 0.0

[success]
band_inner_m = 1.8
band_outer_m = 2.2

[target]
evasive_range_m = 5.0
heading_rad = 2.827433388230814
max_turn_rate_radps = 0.05
motion = "straight"
safety_radius_m = 0.05
speed_mps = 0.01
start_m = [0.0, 0.0]
turn_interval_s = 50.0

[time]
max_decisions = 2000
physics_dt_s = 0.1
substeps_per_decision = 10
)golden"},
};

constexpr std::pair<std::string_view, std::string_view> kTrainGolden[] = {
    {"tuned",
     R"golden(base = "tuned"

[train]
actor_agent_index = false
actor_lr = 0.001
algorithm = "masac"
alpha = 0.2
alpha_lr = 0.0003
arena_observation = "on"
auto_alpha = true
band_bonus = 2.0
batch_size = 256
bootstrap_on_arena_exit = true
buffer_size = 1000000
checkpoint_every = 10
clip_ratio = 0.2
collision_penalty_multiplier = 20.0
critic_lr = 0.001
critic_view = "agent-centred"
entropy_coef = 0.0
episodes = 500
eval_episodes = 10
eval_every = 0
eval_seed = 1000
gae_lambda = 0.95
gamma = 0.95
grad_clip_norm = 0.0
guidance_observation = "reversing-avoiding"
hidden_sizes = [64, 64]
minibatches = 8
noise_clip = 0.5
noise_decay_steps = 100000
noise_end = 0.05
noise_start = 0.3
num_envs = 1
policy_delay = 2
policy_noise = 0.2
ppo_epochs = 10
ppo_lr = 0.0003
reward_decomposition = "per-agent"
reward_scale = 0.1
rollout_steps = 2048
separation_distance_m = 1.0
separation_penalty = 10.0
shared_actor = true
standoff_penalty_per_m = 1.0
stop_at_success = 0.0
target_entropy = -1.0
tau = 0.005
termination_penalty = 100.0
threads = 2
total_steps = 0
update_kernels = "fused"
updates_per_step = 1.0
value_clip = 0.2
value_coef = 0.5
warmup_steps = 5000
)golden"},
    {"paper",
     R"golden(base = "paper"

[train]
actor_agent_index = true
actor_lr = 0.0003
algorithm = "masac"
alpha = 0.2
alpha_lr = 0.0003
arena_observation = "scenario"
auto_alpha = true
band_bonus = 0.0
batch_size = 256
bootstrap_on_arena_exit = false
buffer_size = 1000000
checkpoint_every = 10
clip_ratio = 0.2
collision_penalty_multiplier = 1.0
critic_lr = 0.0003
critic_view = "joint"
entropy_coef = 0.0
episodes = 500
eval_episodes = 10
eval_every = 0
eval_seed = 1000
gae_lambda = 0.95
gamma = 0.99
grad_clip_norm = 0.0
guidance_observation = "scenario"
hidden_sizes = [256, 256]
minibatches = 8
noise_clip = 0.5
noise_decay_steps = 100000
noise_end = 0.05
noise_start = 0.3
num_envs = 1
policy_delay = 2
policy_noise = 0.2
ppo_epochs = 10
ppo_lr = 0.0003
reward_decomposition = "scenario"
reward_scale = 1.0
rollout_steps = 2048
separation_distance_m = 0.5
separation_penalty = 0.0
shared_actor = false
standoff_penalty_per_m = 0.0
stop_at_success = 0.0
target_entropy = -1.0
tau = 0.005
termination_penalty = 0.0
threads = 2
total_steps = 0
update_kernels = "fused"
updates_per_step = 1.0
value_clip = 0.2
value_coef = 0.5
warmup_steps = 5000
)golden"},
};

TEST(ConfigOutput, ScenarioPresetsWriteTheSameBytesAsTheHandWrittenSchema) {
  for (const auto& [name, text] : kScenarioGolden) {
    SCOPED_TRACE(name);
    EXPECT_EQ(scenario_to_toml(load_scenario(std::string(name))), text);
  }
}

// Lines of `text`.
std::vector<std::string> Lines(std::string_view text) {
  std::vector<std::string> lines;
  std::istringstream in{std::string(text)};
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Every line as before, in the same order; a key added to the field list adds its line.
TEST(ConfigOutput, TrainPresetsWriteEveryLineAsTheHandWrittenSchema) {
  for (const auto& [name, text] : kTrainGolden) {
    SCOPED_TRACE(name);
    const std::vector<std::string> written =
        Lines(train_config_to_toml(load_train_config(std::string(name))));
    std::size_t at = 0;
    for (const std::string& line : Lines(text)) {
      while (at < written.size() && written[at] != line) ++at;
      EXPECT_LT(at, written.size()) << "missing or out of order: " << line;
      if (at < written.size()) ++at;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The preset texts: the paper preset is a [train] table (its resolved values are pinned by the
// golden lines above, so it does not move when the tuned defaults do), tuned is empty.
TEST(ConfigPresets, PresetTextsAreTrainTables) {
  const toml::table paper =
      toml::parse(config_detail::train_preset_toml("paper"), std::string_view("paper"));
  const toml::table* train = paper["train"].as_table();
  ASSERT_NE(train, nullptr);
  EXPECT_TRUE(train->contains("gamma"));
  EXPECT_TRUE(config_detail::train_preset_toml("tuned").find("[train]") != std::string::npos);
  EXPECT_EQ(config_detail::train_preset_toml("best"), "");
}

}  // namespace
}  // namespace auvtrack
