// Reading, validating and writing training configurations and run files as TOML.
//
// A train file holds a [train] table whose keys are TrainConfig's field names (train_config.h;
// docs/reference/train-keys.md lists them), each optional, and optionally a top-level `base` naming
// the preset that the file overrides (default "tuned"):
//   base = "paper"
//   [train]
//   hidden_sizes = [256, 256]
//   algorithm = "masac"          # "masac" | "maddpg" | "mappo"
// TrainConfig::preset is set by the loader (the base), never by a [train] key. Unknown keys, wrong
// types, non-finite numbers and out-of-range values are ConfigError with the scenario loader's
// form, e.g.
//   my.toml:4:9: train.gamma: must be in (0, 1) (got 1.5)
//
// A run file (DIR/config.toml of a training run) records everything a run was made from:
//   seed = 42          # required, an integer in [0, 2^63)
//   [scenario]         # required: the scenario schema (scenario_loader.h), as a table
//   [train]            # required: the [train] keys, plus `preset` (the base the run started from)
// Only inside a run file does [train] accept `preset`; the keys of [train] are read on top of that
// preset (default "tuned"), so a hand-written run file may leave keys out.
//
// The writers list every field, so parse_train_config(train_config_to_toml(c)) == c and
// parse_run_config(run_config_to_toml(r)) == r exactly (doubles bit for bit).
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "config/config_error.h"
#include "config/scenario.h"
#include "config/train_config.h"

namespace auvtrack {

// ---------------------------------------------------------------------------------------------
// train files

// Parses a train file; `source_name` (a path, or e.g. "train preset 'paper'") prefixes errors.
TrainConfig parse_train_config(std::string_view toml_text, std::string_view source_name);

// Reads the content of a [train] table already parsed by toml++ on top of `base` and validates
// the result; `preset` is not accepted as a key (the result keeps base.preset). Keys are named
// "train.key"; positions in errors come from the table's nodes.
TrainConfig train_config_from_table(const toml::table& train_table, std::string_view source_name,
                                    TrainConfig base);

// A preset name (see train_config_presets()) gives that preset; anything else is read as a file
// path, by the rules of load_scenario (a preset name wins; write "./paper" for the file; only a
// regular file of at most 16 MiB is read).
TrainConfig load_train_config(const std::string& preset_name_or_path);

// Semantic checks of a TrainConfig however it was built: ranges and finiteness.
// Throws ConfigError("key: message"), e.g. "train.gamma: must be in (0, 1) (got 1)".
void validate_train_config(const TrainConfig& config);

// The [train] keys that `auvtrack train` also takes as flags, each generated from its field
// row: "--total-steps" for total_steps, its help the key's meaning, unit and range. The list of
// such keys is declared once (kTrainFlagKeys, train_config_loader.cpp).
struct TrainFlag {
  std::string key;   // "total_steps"
  std::string flag;  // "--total-steps"
  std::string help;  // "... [decisions, [0, 1e+15]; train.total_steps]"
  bool integer = false;
  double min = 0.0;  // the key's range (integers: the flag refuses values outside it)
  double max = 0.0;
};
const std::vector<TrainFlag>& train_flags();
// A flag's key → its value as given on the command line.
using TrainOverrides = std::map<std::string, std::string>;
// `base` with the overrides applied, each read and checked as that key of a train file is
// (ranges and the cross-key checks); errors are ConfigErrors naming the key, e.g.
// "command line: train.stop_at_success: must be in [0, 1] (got 2)". A key that is not a flag's,
// or a value that is not a number, is a ConfigError too.
TrainConfig apply_train_overrides(const TrainConfig& base, const TrainOverrides& overrides);

// Every field as the content of a [train] table (keys sorted), `preset` included: the form of a
// run file's [train] table.
toml::table train_config_to_table(const TrainConfig& config);
// A train file: `base = "<config.preset>"` and a [train] table with every other field; doubles
// in the shortest form that reads back to the same bits.
std::string train_config_to_toml(const TrainConfig& config);

// The reference of the [train] keys as Markdown (docs/reference/train-keys.md is this text):
// per key its type, tuned default, `paper` value, unit, allowed range and meaning.
std::string train_keys_markdown();

struct TrainPresetInfo {
  std::string name;
  std::string description;
};

inline constexpr std::string_view kDefaultTrainPresetName = "tuned";

// The built-in train configurations, default first: "tuned" (TrainConfig's defaults) and "paper"
// (Table I as printed; SAC's usual values for what the paper does not give).
const std::vector<TrainPresetInfo>& train_config_presets();

// ---------------------------------------------------------------------------------------------
// run files

struct RunConfig {
  Scenario scenario;
  TrainConfig train;
  std::uint64_t seed = 0;
};

// TOML integers are signed 64-bit: the largest seed a run file can hold.
inline constexpr std::uint64_t kMaxRunSeed =
    static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

// The name of the run file in a run directory.
inline constexpr std::string_view kRunConfigFileName = "config.toml";

// Throws ConfigError("seed: must be < 2^63 ...") for a seed above kMaxRunSeed.
void validate_run_seed(std::uint64_t seed);

// Sets scenario.observation.guidance and .arena_edge as train.guidance_observation and
// train.arena_observation ask (kScenario: leaves it). Called once when a run is created, before its
// config.toml is written.
void apply_learner_observation(const TrainConfig& train, Scenario& scenario);

// `seed = K`, then the [scenario] (scenario_to_table) and [train] (train_config_to_table) tables.
// Throws ConfigError for a seed above kMaxRunSeed.
std::string run_config_to_toml(const RunConfig& run);

// Parses a run file; errors name the key with its table ("scenario.auv.speed_mps",
// "train.gamma"). A missing seed, [scenario] or [train] is an error.
RunConfig parse_run_config(std::string_view toml_text, std::string_view source_name);

// Reads the run file `path`, or `path`/config.toml when `path` is a directory (a run directory).
// The file is read as by load_scenario (a regular file of at most 16 MiB).
RunConfig load_run_config(const std::string& path);

}  // namespace auvtrack
