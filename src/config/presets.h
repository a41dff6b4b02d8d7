// The built-in scenarios: the files scenarios/<name>.toml of the repository, embedded at build
// time as TOML text (cmake/embed_scenarios.cmake generates the definition of preset_sources()).
// They are parsed by the same loader as user files (scenario_loader.cpp), a top-level
// `base = "NAME"` included; scenario_presets() there lists them.
#pragma once

#include <span>
#include <string_view>

namespace auvtrack {

struct PresetSource {
  std::string_view name;  // the file name without .toml
  std::string_view toml;  // the file's text
};

// `paper` (the default) first, the others sorted by name.
std::span<const PresetSource> preset_sources();

}  // namespace auvtrack
