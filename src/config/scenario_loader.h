// Reading, validating and writing scenarios as TOML (docs/reference/scenario-keys.md lists the
// keys, generated from the field lists of scenario_loader.cpp).
//
// A scenario file starts from the default-constructed Scenario: every key is optional except
// auv.starts_m. A top-level `base = "NAME"` layers the file on the preset NAME instead (its
// tables merged key by key onto the preset's, any other value, arrays of tables included,
// replacing the preset's); scenarios/strong-currents.toml is such a file. Unknown keys, wrong
// types, non-finite numbers and out-of-range values are errors whose message names the file,
// line, column and key, e.g.
//   my.toml:12:15: auv.speed_mps: must be in (0, 100] (got -1)
// (a file with `base` is read as the merged table, which has no positions: its errors name the
// file and the key, not the line).
// scenario_to_toml writes every field, so that parse_scenario(scenario_to_toml(s)) == s exactly.
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "config/config_error.h"
#include "config/scenario.h"
#include "io/netcdf_current_reader.h"

namespace auvtrack {

// Parses TOML text; `source_name` (a path, or e.g. "preset 'paper'") prefixes error messages.
// A relative current.file is taken from `base_directory` (empty: the working directory) and
// stored absolute; with current.source = "netcdf" the file is read here through io/'s grid
// cache (docs/currents.md), its errors are ConfigErrors at current.file, and
// current.file_checksum is filled in (or, when given, checked against the file).
Scenario parse_scenario(std::string_view toml_text, std::string_view source_name,
                        const std::filesystem::path& base_directory = {});

// Reads a scenario from a table already parsed by toml++ (e.g. the [scenario] table of a larger
// file) and validates it; positions in errors come from the table's nodes.
Scenario scenario_from_table(const toml::table& table, std::string_view source_name,
                             const std::filesystem::path& base_directory = {});

// A preset name (see scenario_presets()) gives that preset; anything else is read as a file path
// (a relative current.file is then taken from the file's folder).
// A preset name wins over a file of the same name (write "./paper" for the file).
// Only a regular file of at most 16 MiB is read (config_detail::kMaxConfigFileBytes): a FIFO, a
// device, a directory or a larger file is a ConfigError naming the path and the reason.
Scenario load_scenario(const std::string& preset_name_or_path);

// Semantic checks of a Scenario however it was built: ranges, finiteness and start geometry.
// Throws ConfigError("key: message"), e.g. "auv.speed_mps: must be in (0, 100] (got -1)".
void validate_scenario(const Scenario& scenario);

// What the world model reads for a scenario with current.source = "netcdf": the file, its
// variables and placement, the episode's duration, the arena and current.max_memory_mib.
GriddedCurrentRequest current_grid_request(const Scenario& scenario);
// The grid of such a scenario through io/'s cache (read once per file and request), checked
// against the scenario like the loader checks it; null for current.source = "analytic".
// Throws ConfigError naming current.file (and current.file_checksum when the file changed).
std::shared_ptr<const CurrentGrid> load_scenario_grid(const Scenario& scenario);

// The full resolved configuration in the file schema (keys sorted within each table).
toml::table scenario_to_table(const Scenario& scenario);
// scenario_to_table as TOML text; doubles are written in the shortest form that reads back to
// the same bits (toml++'s own printer uses 17 significant digits: 0.10000000000000001).
std::string scenario_to_toml(const Scenario& scenario);

// The reference of the scenario keys as Markdown (docs/reference/scenario-keys.md is this text):
// per key its type, value in the `paper` preset, unit, allowed range and meaning.
std::string scenario_keys_markdown();

// The names of [auv] model, in declaration order (config/scenario.h: VehicleModel).
std::vector<std::string> vehicle_model_names();

struct PresetInfo {
  std::string name;
  std::string description;
};

inline constexpr std::string_view kDefaultScenarioName = "paper";

// The built-in scenarios: the files scenarios/*.toml, `paper` (the default) first, the others
// by name (src/config/presets.h).
const std::vector<PresetInfo>& scenario_presets();

}  // namespace auvtrack
