#include "env/observation_layout.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "control/policy.h"
#include "core/atomic_file.h"
#include "env/tracking_env.h"
#include "io/field_netcdf_writer.h"
#include "sim/gridded_current.h"

namespace auvtrack {
namespace {

// FNV-1a over 32-bit words.
struct Fnv1a {
  std::uint64_t value = 1469598103934665603ull;
  void add(std::uint32_t word) {
    for (int b = 0; b < 4; ++b) {
      value ^= (word >> (8 * b)) & 0xffu;
      value *= 1099511628211ull;
    }
  }
  void add(const std::string& text) {
    for (unsigned char c : text) add(static_cast<std::uint32_t>(c));
    add(0xffffffffu);
  }
};

struct Variant {
  const char* name;
  GuidanceObservation guidance;
  bool arena_edge;
  ObservationFrame frame;
};

constexpr Variant kVariants[] = {
    {"as-is", GuidanceObservation::kOff, false, ObservationFrame::kBody},
    {"ccw+edge", GuidanceObservation::kCounterClockwise, true, ObservationFrame::kBody},
    {"cw+world", GuidanceObservation::kClockwise, false, ObservationFrame::kWorld},
    {"reversing+edge", GuidanceObservation::kReversing, true, ObservationFrame::kBody},
    {"avoiding+edge+world", GuidanceObservation::kReversingAvoiding, true,
     ObservationFrame::kWorld},
};

// The observations (and their labels) of the first 200 decisions of every preset and optional
// segment, under the lgvf controller, as one checksum per case.
std::uint64_t observation_checksum(const std::string& preset, const Variant& variant) {
  Scenario s = load_scenario(preset);
  s.observation.guidance = variant.guidance;
  s.observation.arena_edge = variant.arena_edge;
  s.observation.frame = variant.frame;
  TrackingEnv env(s);
  Fnv1a hash;
  for (const std::string& label : env.observation_labels()) hash.add(label);
  hash.add(static_cast<std::uint32_t>(env.observation_size()));
  const std::unique_ptr<Policy> policy = make_builtin_policy("lgvf", s);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  std::vector<double> actions(env.num_agents());
  for (std::uint64_t seed : {7u, 8u}) {
    env.reset(seed);
    policy->reset(env, seed);
    for (int t = 0; t < 200 && !env.done(); ++t) {
      env.write_observations(obs.data());
      for (float x : obs) hash.add(std::bit_cast<std::uint32_t>(x));
      policy->act(env, actions);
      env.step(std::span<const double>(actions));
    }
  }
  return hash.value;
}

// The observation bits of every preset and optional segment, pinned: a segment whose writer,
// order or labels change by one bit fails here.
TEST(ObservationLayoutTest, ObservationsOfEveryPresetAndOptionalSegmentArePinned) {
  struct Expected {
    const char* preset;
    const char* variant;
    std::uint64_t checksum;
  };
  const Expected expected[] = {
      {"paper", "as-is", 0x3488e1b7c2cd2b01ull},
      {"paper", "ccw+edge", 0xc9b21d6521f1c993ull},
      {"paper", "cw+world", 0x5fb8d95f7c537c12ull},
      {"paper", "reversing+edge", 0xc9b21d6521f1c993ull},
      {"paper", "avoiding+edge+world", 0xa3c6702e1e528f5dull},
      {"drifting-vortices", "as-is", 0xc51da956fc6f8db7ull},
      {"drifting-vortices", "ccw+edge", 0x9076fe076c390555ull},
      {"drifting-vortices", "cw+world", 0x35074628aef6ff17ull},
      {"drifting-vortices", "reversing+edge", 0x9076fe076c390555ull},
      {"drifting-vortices", "avoiding+edge+world", 0x39914d71ab4f5a36ull},
      {"evasive-target", "as-is", 0xac9caf1f08331a46ull},
      {"evasive-target", "ccw+edge", 0x30ba0206f327d864ull},
      {"evasive-target", "cw+world", 0x1aa21c059d37a74dull},
      {"evasive-target", "reversing+edge", 0x30ba0206f327d864ull},
      {"evasive-target", "avoiding+edge+world", 0xe35ee3fa67ccc370ull},
      {"five-auvs", "as-is", 0x8c56f7e235605b15ull},
      {"five-auvs", "ccw+edge", 0x574a23e9ea2e43e7ull},
      {"five-auvs", "cw+world", 0x4ebac7d5f8feda91ull},
      {"five-auvs", "reversing+edge", 0x574a23e9ea2e43e7ull},
      {"five-auvs", "avoiding+edge+world", 0xb06b29eed8fb6140ull},
      {"obstacle-field", "as-is", 0x1e6c9102fe54bd78ull},
      {"obstacle-field", "ccw+edge", 0x9b2ed970a48fc4faull},
      {"obstacle-field", "cw+world", 0x4ca4a4d2d0f5ce79ull},
      {"obstacle-field", "reversing+edge", 0x9b2ed970a48fc4faull},
      {"obstacle-field", "avoiding+edge+world", 0xa39de0f6ef135782ull},
      {"paper-literal", "as-is", 0xeaba5de24803b53dull},
      {"paper-literal", "ccw+edge", 0x88e4df2741e5502eull},
      {"paper-literal", "cw+world", 0x215fdfe1556c4f05ull},
      {"paper-literal", "reversing+edge", 0x88e4df2741e5502eull},
      {"paper-literal", "avoiding+edge+world", 0x32ac4e415bfc2aa7ull},
      {"double-gyre-random", "as-is", 0x354f71bf7990073eull},
      {"double-gyre-random", "ccw+edge", 0xa4c209ff033362fdull},
      {"double-gyre-random", "cw+world", 0x9840015470685c7ull},
      {"double-gyre-random", "reversing+edge", 0xa4c209ff033362fdull},
      {"double-gyre-random", "avoiding+edge+world", 0xd7e378d3f79dac5ull},
      {"drifting-vortices-random", "as-is", 0xb2970f1e3ddebdaaull},
      {"drifting-vortices-random", "ccw+edge", 0xfebcd39a2a57fc63ull},
      {"drifting-vortices-random", "cw+world", 0x17bb28c2ce5047d8ull},
      {"drifting-vortices-random", "reversing+edge", 0xfebcd39a2a57fc63ull},
      {"drifting-vortices-random", "avoiding+edge+world", 0x7775080fa1aeab8aull},
      {"evasive-target-random", "as-is", 0x80a5499ae10f6c11ull},
      {"evasive-target-random", "ccw+edge", 0x69cbed2b0524c886ull},
      {"evasive-target-random", "cw+world", 0x5beffdb320495020ull},
      {"evasive-target-random", "reversing+edge", 0x69cbed2b0524c886ull},
      {"evasive-target-random", "avoiding+edge+world", 0x914e6f19bb8017fcull},
      {"five-auvs-random", "as-is", 0x79c7953bd9203eb1ull},
      {"five-auvs-random", "ccw+edge", 0xa7b35dcb730bf690ull},
      {"five-auvs-random", "cw+world", 0xed15a61516d52ebbull},
      {"five-auvs-random", "reversing+edge", 0xa7b35dcb730bf690ull},
      {"five-auvs-random", "avoiding+edge+world", 0xddc5e162c623ad06ull},
      {"obstacle-field-random", "as-is", 0x331c5a356843f333ull},
      {"obstacle-field-random", "ccw+edge", 0x1a9eb0fcb943c3daull},
      {"obstacle-field-random", "cw+world", 0xcacac83388de023cull},
      {"obstacle-field-random", "reversing+edge", 0x1a9eb0fcb943c3daull},
      {"obstacle-field-random", "avoiding+edge+world", 0xa67debe166aac85ull},
      {"paper-random", "as-is", 0x77628724977ffaffull},
      {"paper-random", "ccw+edge", 0x9cc560e14720c16full},
      {"paper-random", "cw+world", 0xedafbccec4898e84ull},
      {"paper-random", "reversing+edge", 0x9cc560e14720c16full},
      {"paper-random", "avoiding+edge+world", 0x8ea78db3f746b5f2ull},
      {"range-only-sonar-random", "as-is", 0x661f0f20f4f0fdc3ull},
      {"range-only-sonar-random", "ccw+edge", 0xc37d4d056268847ull},
      {"range-only-sonar-random", "cw+world", 0xdec2c156933985ccull},
      {"range-only-sonar-random", "reversing+edge", 0xc37d4d056268847ull},
      {"range-only-sonar-random", "avoiding+edge+world", 0xe3c5e3277bb02621ull},
      {"strong-currents-random", "as-is", 0xa41fc52d5615db38ull},
      {"strong-currents-random", "ccw+edge", 0x5bd06bec0d07abfaull},
      {"strong-currents-random", "cw+world", 0xe257378fe7f4fdfeull},
      {"strong-currents-random", "reversing+edge", 0x5bd06bec0d07abfaull},
      {"strong-currents-random", "avoiding+edge+world", 0x2ff8209ee20c8d5aull},
      {"paper-mirrored", "as-is", 0xf451b9df3c5d3e0cull},
      {"paper-mirrored", "ccw+edge", 0x28b681f5a312cbfeull},
      {"paper-mirrored", "cw+world", 0xcf8a71552d448573ull},
      {"paper-mirrored", "reversing+edge", 0x28b681f5a312cbfeull},
      {"paper-mirrored", "avoiding+edge+world", 0xd900f6867fb4aa2ull},
      {"strong-currents", "as-is", 0x74204a7db5beb898ull},
      {"strong-currents", "ccw+edge", 0xbd074d48addd2495ull},
      {"strong-currents", "cw+world", 0xfd55fa54a386ec75ull},
      {"strong-currents", "reversing+edge", 0xbd074d48addd2495ull},
      {"strong-currents", "avoiding+edge+world", 0x66e083ba0fa9009full},
      {"double-gyre", "as-is", 0x2739d1132b4869cfull},
      {"double-gyre", "ccw+edge", 0xfb2deb123bcfe6a5ull},
      {"double-gyre", "cw+world", 0x47c507d5a60428bfull},
      {"double-gyre", "reversing+edge", 0xfb2deb123bcfe6a5ull},
      {"double-gyre", "avoiding+edge+world", 0x85133a9e7bbe8c9dull},
      {"range-only-sonar", "as-is", 0xf9751fef52a7ebc3ull},
      {"range-only-sonar", "ccw+edge", 0x14543b4a027d98ecull},
      {"range-only-sonar", "cw+world", 0x2fa63e9325760eull},
      {"range-only-sonar", "reversing+edge", 0x14543b4a027d98ecull},
      {"range-only-sonar", "avoiding+edge+world", 0xd87a85805a86f488ull},
  };
  int checked = 0;
  for (const PresetInfo& preset : scenario_presets()) {
    for (const Variant& variant : kVariants) {
      const Expected* e = nullptr;
      for (const Expected& x : expected) {
        if (preset.name == x.preset && std::string(variant.name) == x.variant) e = &x;
      }
      const std::uint64_t checksum = observation_checksum(preset.name, variant);
      if (e == nullptr) {
        // The entry to add for a new preset.
        ADD_FAILURE() << "no checksum for preset " << preset.name << ", " << variant.name << ": {\""
                      << preset.name << "\", \"" << variant.name << "\", 0x" << std::hex << checksum
                      << "ull},";
        continue;
      }
      EXPECT_EQ(checksum, e->checksum) << preset.name << ", " << variant.name;
      ++checked;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(std::size(expected)));
}

TEST(ObservationLayoutTest, SizeLabelsAndOffsetsDeriveFromTheSegments) {
  Scenario s = load_scenario("paper");
  s.observation.guidance = GuidanceObservation::kOff;
  s.observation.arena_edge = false;
  const ObservationLayout plain(s);
  EXPECT_EQ(plain.size(), 13 + 3 * (s.num_auvs() - 1) + 3 * static_cast<int>(s.obstacles.size()));
  EXPECT_EQ(plain.offset_of("guidance"), -1);
  EXPECT_EQ(plain.offset_of("edge_normal"), -1);
  EXPECT_EQ(plain.offset_of("other_auv"), 13);
  s.observation.guidance = GuidanceObservation::kReversing;
  s.observation.arena_edge = true;
  const ObservationLayout full(s);
  EXPECT_EQ(full.size(), plain.size() + 5);
  EXPECT_EQ(full.offset_of("guidance"), 13);
  EXPECT_EQ(full.offset_of("edge_normal"), 15);
  EXPECT_EQ(full.offset_of("edge_clearance"), 17);
  EXPECT_EQ(full.offset_of("other_auv"), 18);
  const std::vector<std::string> labels = full.labels();
  ASSERT_EQ(static_cast<int>(labels.size()), full.size());
  EXPECT_EQ(labels[0], "target_rel_x");
  EXPECT_EQ(labels[13], "guidance_x");
  EXPECT_EQ(labels[17], "edge_clearance");
  EXPECT_EQ(labels[18], "auv+1_rel_x");
  EXPECT_EQ(labels[23], "auv+2_clearance");
  EXPECT_EQ(labels[24], "obstacle0_rel_x");
  EXPECT_EQ(labels.back(), fmt::format("obstacle{}_clearance", s.obstacles.size() - 1));
  // Every placed segment covers its own run of elements, in list order, without gaps.
  int next = 0;
  for (const ObservationLayout::Placement& p : full.placements()) {
    EXPECT_EQ(p.offset, next) << p.segment->name;
    EXPECT_EQ(p.count, segment_count(*p.segment, s)) << p.segment->name;
    next += p.size();
  }
  EXPECT_EQ(next, full.size());
  // A lone AUV without obstacles observes no repeated segment.
  Scenario alone;
  alone.auv.starts_m = {{1.0, 1.0}};
  EXPECT_EQ(ObservationLayout(alone).size(), 13);
  EXPECT_EQ(ObservationLayout(alone).offset_of("other_auv"), -1);
  EXPECT_EQ(TrackingEnv(alone).observation_labels(), ObservationLayout(alone).labels());
}

TEST(ObservationLayoutTest, EverySegmentIsDeclaredCompletely) {
  std::set<SegmentWriterKind> writers;
  std::set<std::string_view> names;
  for (const ObservationSegment& segment : observation_segments()) {
    EXPECT_TRUE(writers.insert(segment.writer).second) << segment.name << ": writer used twice";
    EXPECT_TRUE(names.insert(segment.name).second) << segment.name << ": name used twice";
    EXPECT_FALSE(segment.name.empty());
    EXPECT_GE(segment.width, 1) << segment.name;
    EXPECT_LE(segment.width, ObservationSegment::kMaxElements) << segment.name;
    for (int e = 0; e < ObservationSegment::kMaxElements; ++e) {
      EXPECT_EQ(segment.labels[e].empty(), e >= segment.width) << segment.name << " " << e;
      EXPECT_EQ(segment.labels[e].find("{}") != std::string_view::npos,
                e < segment.width && segment.repeat != SegmentRepeat::kOnce)
          << segment.name << " " << e;
    }
    EXPECT_FALSE(segment.scale.empty()) << segment.name;
    EXPECT_FALSE(segment.meaning.empty()) << segment.name;
  }
}

// A steady, still grid over the arena |x|, |y| <= 20 m, nodes every 10 m (land disks of radius
// 5 m), with land (NaN, which the reader takes as missing) at the given (i, j) nodes, written as
// a NetCDF file by the field export's writer.
std::string still_grid(const std::vector<std::pair<int, int>>& land) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("auvtrack-obs-{}", ::getpid());
  std::filesystem::create_directories(dir);
  std::string name = "still";
  for (const auto& [i, j] : land) name += fmt::format("-{}{}", i, j);
  const std::filesystem::path path = dir / (name + ".nc");
  write_field_lattice(
      path, {.axis_m = {-20.0, -10.0, 0.0, 10.0, 20.0}, .times_s = {0.0}, .title = "still"},
      [&](std::size_t, std::span<double> u, std::span<double> v, std::span<double> w) {
        std::fill(u.begin(), u.end(), 0.0);
        std::fill(v.begin(), v.end(), 0.0);
        std::fill(w.begin(), w.end(), 0.0);
        for (const auto& [i, j] : land) u[j * 5 + i] = std::nan("");
      });
  return path.string();
}

Scenario on_grid(const std::string& file) {
  Scenario s;
  s.auv.starts_m = {{2.0, 1.0}, {-15.0, -12.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.5 * kPi;
  s.current.source = CurrentSource::kNetcdf;
  s.current.file = file;
  return s;
}

TEST(ObservationLayoutTest, TheNearestLandDiskIsObservedOnlyWithLand) {
  Scenario analytic;
  analytic.auv.starts_m = {{2.0, 1.0}, {-15.0, -12.0}};
  const ObservationLayout plain(analytic);
  // A grid without land: the same segments and size as no grid at all.
  const ObservationLayout dry(on_grid(still_grid({})));
  EXPECT_EQ(dry.size(), plain.size());
  EXPECT_EQ(dry.labels(), plain.labels());
  EXPECT_EQ(dry.offset_of("land"), -1);
  // Land at (10, 10) and (−20, −20): three more elements, last.
  Scenario s = on_grid(still_grid({{3, 3}, {0, 0}}));
  s.observation.frame = ObservationFrame::kWorld;
  const ObservationLayout wet(s);
  ASSERT_EQ(wet.size(), plain.size() + 3);
  EXPECT_EQ(wet.offset_of("land"), plain.size());
  const std::vector<std::string> labels = wet.labels();
  EXPECT_EQ(std::vector<std::string>(labels.end() - 3, labels.end()),
            (std::vector<std::string>{"land_rel_x", "land_rel_y", "land_clearance"}));

  TrackingEnv env(s);
  env.reset(1);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  env.write_observations(obs.data());
  const int at = wet.offset_of("land");
  const double s_m = s.observation.position_scale_m, r0 = s.reward.standoff_radius_m;
  const double r = s.auv.safety_radius_m, r_l = 5.0;
  // AUV 0 at (2, 1): the node (10, 10), 8 m east and 9 m north.
  EXPECT_FLOAT_EQ(obs[at], static_cast<float>(8.0 / s_m));
  EXPECT_FLOAT_EQ(obs[at + 1], static_cast<float>(9.0 / s_m));
  EXPECT_FLOAT_EQ(obs[at + 2], static_cast<float>(std::tanh((std::sqrt(145.0) - r_l - r) / r0)));
  // AUV 1 at (−15, −12): the node (−20, −20).
  const float* other = obs.data() + env.observation_size();
  EXPECT_FLOAT_EQ(other[at], static_cast<float>(-5.0 / s_m));
  EXPECT_FLOAT_EQ(other[at + 1], static_cast<float>(-8.0 / s_m));
  EXPECT_FLOAT_EQ(other[at + 2], static_cast<float>(std::tanh((std::sqrt(89.0) - r_l - r) / r0)));
  // In the body frame (heading north) the offset (8, 9) is 9 ahead and 8 to starboard.
  s.observation.frame = ObservationFrame::kBody;
  TrackingEnv body(s);
  body.reset(1);
  body.write_observations(obs.data());
  EXPECT_NEAR(obs[at], 9.0 / s_m, 1e-6);
  EXPECT_NEAR(obs[at + 1], -8.0 / s_m, 1e-6);
  EXPECT_FLOAT_EQ(obs[at + 2], static_cast<float>(std::tanh((std::sqrt(145.0) - r_l - r) / r0)));
}

// The repository's root: AUVTRACK_SOURCE_DIR, or the first folder above the test executable
// (the build folder lies inside the checkout) that holds this library's sources.
std::filesystem::path source_dir() {
  if (const char* dir = std::getenv("AUVTRACK_SOURCE_DIR")) return dir;
  std::error_code error;
  std::filesystem::path dir = std::filesystem::read_symlink("/proc/self/exe", error).parent_path();
  for (; !dir.empty() && dir != dir.root_path(); dir = dir.parent_path()) {
    if (std::filesystem::exists(dir / "src" / "env" / "observation_layout.cpp")) return dir;
  }
  return {};
}

TEST(ObservationLayoutTest, TheReferenceDocIsGeneratedFromTheSegments) {
  const std::filesystem::path root = source_dir();
  ASSERT_FALSE(root.empty()) << "cannot find the repository from the test executable; set "
                                "AUVTRACK_SOURCE_DIR to the checkout";
  const std::filesystem::path path = root / "docs" / "reference" / "observation.md";
  const std::string generated = observation_reference_markdown();
  if (std::getenv("AUVTRACK_REGENERATE_DOCS") != nullptr) {
    std::filesystem::create_directories(path.parent_path());
    write_file_atomically(path, generated);
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), generated)
      << path << " differs from the segment list of src/env/observation_layout.cpp; regenerate "
      << "it with: AUVTRACK_REGENERATE_DOCS=1 build/auvtrack_tests "
         "--gtest_filter='ObservationLayoutTest.*'";
}

}  // namespace
}  // namespace auvtrack
