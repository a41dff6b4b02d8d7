// The built-in scenarios as TOML text. They are parsed by the same loader as user files
// (scenario_loader.cpp); scenario_presets() there lists them.
#pragma once

#include <span>
#include <string_view>

namespace auvtrack {

struct PresetSource {
  std::string_view name;
  // Empty for a complete file; otherwise the preset whose TOML `toml` is layered on: its tables
  // are merged key by key, and any other value (arrays of tables included) replaces the base's.
  std::string_view base;
  std::string_view toml;
};

// Default (`paper`) first; a preset's base comes before it.
std::span<const PresetSource> preset_sources();

}  // namespace auvtrack
