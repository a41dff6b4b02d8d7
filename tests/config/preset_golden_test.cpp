// Every preset but `paper` is written as its differences from another preset (`base = "paper"`
// plus the keys it changes). tests/data/preset-golden/ keeps each preset as the full,
// self-contained file it was before: loading the preset must give exactly the scenario that the
// full file gives, field for field (scenario_to_toml writes every field with its exact bits).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "config/scenario_loader.h"

namespace auvtrack {
namespace {

std::filesystem::path golden_dir() {
  std::filesystem::path root;
  if (const char* dir = std::getenv("AUVTRACK_SOURCE_DIR")) {
    root = dir;
  } else {
    std::error_code error;
    std::filesystem::path up = std::filesystem::read_symlink("/proc/self/exe", error).parent_path();
    for (; !up.empty() && up != up.root_path(); up = up.parent_path()) {
      if (std::filesystem::exists(up / "tests" / "data" / "preset-golden")) {
        root = up;
        break;
      }
    }
  }
  return root.empty() ? root : root / "tests" / "data" / "preset-golden";
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PresetGoldenTest, EveryPresetLoadsToItsFullGoldenCopy) {
  const std::filesystem::path dir = golden_dir();
  ASSERT_FALSE(dir.empty()) << "cannot find tests/data/preset-golden; set AUVTRACK_SOURCE_DIR";
  std::set<std::string> golden;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    golden.insert(entry.path().stem().string());
  }
  for (const PresetInfo& preset : scenario_presets()) {
    SCOPED_TRACE(preset.name);
    ASSERT_TRUE(golden.count(preset.name))
        << "no golden copy of preset '" << preset.name << "' in tests/data/preset-golden";
    const std::filesystem::path file = dir / (preset.name + ".toml");
    const Scenario from_preset = load_scenario(preset.name);
    const Scenario from_golden = parse_scenario(read_text(file), file.string());
    EXPECT_EQ(scenario_to_toml(from_preset), scenario_to_toml(from_golden));
  }
  EXPECT_EQ(golden.size(), scenario_presets().size()) << "a golden copy without its preset";
}

// The presets other than `paper` are differences: each names a base and is far shorter than the
// full file it stands for.
TEST(PresetGoldenTest, PresetsOtherThanPaperAreDifferences) {
  const std::filesystem::path dir = golden_dir();
  ASSERT_FALSE(dir.empty());
  const std::filesystem::path scenarios =
      dir.parent_path().parent_path().parent_path() / "scenarios";
  for (const PresetInfo& preset : scenario_presets()) {
    if (preset.name == kDefaultScenarioName) continue;
    SCOPED_TRACE(preset.name);
    const std::string text = read_text(scenarios / (preset.name + ".toml"));
    EXPECT_NE(text.find("base = \""), std::string::npos);
    const std::string golden = read_text(dir / (preset.name + ".toml"));
    if (golden.find("base = \"") == std::string::npos) {
      EXPECT_LT(text.size(), golden.size());
    }
  }
}

}  // namespace
}  // namespace auvtrack
