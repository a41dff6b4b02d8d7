// Internal: the TOML machinery shared by the config loaders (scenario_loader.cpp,
// train_config_loader.cpp). Not part of the public API; include the loaders' headers instead.
//
// Reading: TableReader reads the keys of one table by name with type checks, records where each
// value was (SourceMap) and rejects the keys it was never asked for, suggesting the closest known
// one. Checker validates values after reading and points its errors at the file position of the
// key. Every error is a ConfigError of the form
//   file:line:col: key.path: message
// Writing: format_toml prints a table with the shortest doubles that read back to the same bits.
#pragma once

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/config_error.h"
#include "config/scenario.h"
#include "core/vec2.h"

namespace auvtrack::config_detail {

// ---------------------------------------------------------------------------------------------
// names and suggestions

// One allowed string of an enum-valued key.
template <class E>
struct EnumName {
  std::string_view name;
  E value;
};

// The name of `value` in `names`; "invalid" (which then fails to parse) for a value only reachable
// through a cast.
template <class E, std::size_t N>
std::string_view name_of(const std::array<EnumName<E>, N>& names, E value) {
  for (const EnumName<E>& entry : names) {
    if (entry.value == value) return entry.name;
  }
  return "invalid";
}

// `"a", "b", "c"`
template <class Range>
std::string quoted_list(const Range& names) {
  std::string out;
  for (const auto& name : names) {
    if (!out.empty()) out += ", ";
    out += fmt::format("\"{}\"", name);
  }
  return out;
}

// Levenshtein distance.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The key path of `key` inside the table at `path`: "key" at the root, else "path.key".
std::string join_path(const std::string& path, std::string_view key);

// The candidate closest to `word` when it is close enough to be a typo of it, else "".
template <class Range>
std::string_view closest_match(std::string_view word, const Range& candidates) {
  std::string_view best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (std::string_view candidate : candidates) {
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

// "a string", "an integer", ... for "expected X, got Y" messages.
std::string_view describe(const toml::node& node);

// ---------------------------------------------------------------------------------------------
// reading

// Where each key of a parsed document was, so that errors found after reading (validation) can
// point at the offending value. Keys are full paths: "auv.speed_mps", "obstacle[1].radius_m".
class SourceMap {
 public:
  explicit SourceMap(std::string_view source_name) : source_name_(source_name) {}

  void add(std::string key, const toml::source_region& region);
  // Whether `key` itself has a position (was in the file).
  bool has(std::string_view key) const { return positions_.find(key) != positions_.end(); }

  // "file:line:col: " of `key`, or of the closest enclosing table or element that has a
  // position (a key left at its default has none), or "file: ".
  std::string prefix(std::string_view key) const;

  // "file:line:col: ", or "file: " for an unknown position.
  std::string at(const toml::source_position& position) const;

 private:
  std::string source_name_;
  std::map<std::string, toml::source_position, std::less<>> positions_;
};

// Reads the keys of one table by name, converting and type-checking each value, recording the
// position of each in the SourceMap; reject_unknown_keys() then fails on any key never asked for.
// Keys absent from the table leave the output untouched (the caller's default).
// Key names are kept as string_views: pass string literals (or strings that outlive the reader).
class TableReader {
 public:
  // `path` is the table's key path ("" for the root, "auv", "obstacle[0]"); `position` is where
  // the table starts (none for a table absent from the file).
  TableReader(const toml::table& table, std::string path, toml::source_position position,
              SourceMap& sources)
      : table_(table), path_(std::move(path)), position_(position), sources_(sources) {}

  void read(std::string_view key, std::string& out);
  void read(std::string_view key, bool& out);
  // Floats are not accepted for integer keys.
  void read(std::string_view key, int& out);
  void read(std::string_view key, std::int64_t& out);
  // Integers are accepted for floating-point keys.
  void read(std::string_view key, double& out);
  void read(std::string_view key, Vec2& out);
  void read(std::string_view key, std::vector<Vec2>& out);
  // An array of integers, each within the range of int.
  void read(std::string_view key, std::vector<int>& out);
  template <class E, std::size_t N>
  void read(std::string_view key, E& out, const std::array<EnumName<E>, N>& names) {
    const Found found = find(key);
    if (!found) return;
    const std::string& text = value_of<std::string>(*found.node, found.path, "a string");
    std::vector<std::string_view> allowed;
    for (const EnumName<E>& entry : names) {
      if (entry.name == text) {
        out = entry.value;
        return;
      }
      allowed.push_back(entry.name);
    }
    fail_unknown_value(*found.node, found.path, text, allowed);
  }
  // A string that must be one of `allowed` (e.g. a preset name).
  void read_one_of(std::string_view key, std::string& out,
                   std::span<const std::string_view> allowed);

  // Runs read_fields(TableReader&) on the sub-table `key`, or on an empty table when the file
  // has none (so that its required keys are still reported), then rejects its unknown keys.
  template <class Fn>
  void table(std::string_view key, Fn&& read_fields) {
    TableReader reader = sub_table(key);
    read_fields(reader);
    reader.reject_unknown_keys();
  }

  // Runs read_fields(TableReader&) on each table of the array of tables `key` ([[key]]).
  template <class Fn>
  void table_array(std::string_view key, Fn&& read_fields) {
    const toml::array* array = find_table_array(key);
    if (!array) return;
    for (std::size_t i = 0; i < array->size(); ++i) {
      TableReader reader = element_table(*array, key, i);
      read_fields(reader);
      reader.reject_unknown_keys();
    }
  }

  bool contains(std::string_view key) const { return table_.contains(key); }
  // Marks `key` as known without reading it (a caller reads its value another way).
  void accept(std::string_view key) { known_.push_back(key); }

  // "file:line:col: path.key: required key is missing" (at the table's position); `what` names
  // the kind of thing ("table" gives "required table is missing").
  void require(std::string_view key, std::string_view what = "key") const;

  // Fails with "file:line:col: path.key: message" at `key` (which must be in the table).
  [[noreturn]] void fail_at_key(std::string_view key, std::string_view message) const;
  // Fails with "file:line:col: unknown key 'path.key'", adding " (did you mean 'suggestion'?)"
  // unless `suggestion` is empty.
  [[noreturn]] void fail_unknown_key(std::string_view key, std::string_view suggestion) const;

  // Fails on the first key never asked for, suggesting the closest known key of this table.
  void reject_unknown_keys() const;

  const std::string& path() const { return path_; }
  // The full path of `key` in this table: "key" at the root, else "path.key".
  std::string path_of(std::string_view key) const;

 private:
  // A key present in the table: its node and full path (built once, for the source map and
  // any message). Empty (node nullptr, no path) when absent.
  struct Found {
    const toml::node* node = nullptr;
    std::string path;
    explicit operator bool() const { return node != nullptr; }
  };
  // `key`'s node and path; either way `key` becomes a known key of this table.
  Found find(std::string_view key);

  TableReader sub_table(std::string_view key);
  const toml::array* find_table_array(std::string_view key);
  TableReader element_table(const toml::array& array, std::string_view key, std::size_t index);

  [[noreturn]] void fail(const toml::node& node, const std::string& path,
                         std::string_view message) const;
  [[noreturn]] void fail_unknown_value(const toml::node& node, const std::string& path,
                                       std::string_view text,
                                       std::span<const std::string_view> allowed) const;

  template <class T>
  const T& value_of(const toml::node& node, const std::string& path,
                    std::string_view expected) const {
    const toml::value<T>* value = node.as<T>();
    if (!value) fail(node, path, fmt::format("expected {}, got {}", expected, describe(node)));
    return value->get();
  }

  int int_value(const toml::node& node, const std::string& path) const;
  double number(const toml::node& node, const std::string& path) const;
  Vec2 vec2(const toml::node& node, const std::string& path) const;

  const toml::table& table_;
  std::string path_;
  toml::source_position position_;
  SourceMap& sources_;
  std::vector<std::string_view> known_;  // keys asked for (string literals of the schema)
};

// ---------------------------------------------------------------------------------------------
// validation

// Throws ConfigError("[file:line:col: ]prefix+key: message"); the position is looked up when the
// value came from a file (`sources` non-null). `key_prefix` (e.g. "scenario.") is put in front of
// every key, for a schema embedded as a table of a larger file.
class Checker {
 public:
  explicit Checker(const SourceMap* sources, std::string key_prefix = {})
      : sources_(sources), key_prefix_(std::move(key_prefix)) {}

  [[noreturn]] void fail(std::string_view key, std::string_view message) const;
  // fail(key, message), positioned at the first of `position_keys` that is in the file (for a
  // relation between keys: the key the file wrote), else as fail(key, ...).
  [[noreturn]] void fail_at(std::initializer_list<std::string_view> position_keys,
                            std::string_view key, std::string_view message) const;
  void finite(std::string_view key, double value) const;
  void finite(std::string_view key, Vec2 value) const;
  void at_least(std::string_view key, std::int64_t value, std::int64_t minimum) const;

 private:
  const SourceMap* sources_;
  std::string key_prefix_;
};

// ---------------------------------------------------------------------------------------------
// writing

// Shortest text that reads back to the same double; TOML floats need a '.' or an exponent.
std::string format_double(double value);

// One value as TOML text (strings quoted with escapes, doubles as format_double).
std::string format_value(const toml::node& node);

// `table` as TOML text: in each table its values first (keys in the table's order, which for
// toml::table is sorted), then its [sub.tables] and [[arrays.of.tables]]; doubles as by
// format_double (toml++'s own printer uses 17 significant digits: 0.10000000000000001). The
// schemas' keys are all bare.
std::string format_toml(const toml::table& table);

// ---------------------------------------------------------------------------------------------
// files and presets

// toml::parse, with syntax errors as ConfigError("file:line:col: TOML syntax error: ...").
toml::table parse_toml(std::string_view text, std::string_view source_name);

// Tables are merged key by key; any other value of `overlay` replaces the base's.
void merge_into(toml::table& base, const toml::table& overlay);

// The largest config file read_text_file reads (scenario, train and run files are a few KiB).
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{16} << 20;

// The whole file, or ConfigError("cannot read {what} file '{path}': {reason}"). Only regular
// files of at most kMaxConfigFileBytes are read (reading at most one byte more): a FIFO, a device
// or a directory is refused without reading it ("is a FIFO, not a regular file"), and so is a
// larger file ("is N bytes, more than the 16 MiB limit of config files").
std::string read_text_file(const std::string& path, std::string_view what);

// The name-versus-path rule of the loaders: a name that is not a preset is read as a file when it
// has a directory separator, ends in ".toml" or names an existing file or directory.
bool looks_like_path(const std::string& name);

// ConfigError("unknown {what} '{name}': neither a preset ("a", "b") nor an existing file
// (did you mean 'a'?)").
ConfigError unknown_preset_error(std::string_view what, std::string_view name,
                                 std::span<const std::string_view> presets);

// ---------------------------------------------------------------------------------------------
// the scenario schema for files that embed a scenario (the run file's [scenario] table);
// defined in scenario_loader.cpp

// Reads every scenario key of `table` (keys are named with the reader's path, e.g.
// "scenario.auv.speed_mps"); the caller then calls table.reject_unknown_keys().
Scenario read_scenario_table(TableReader& table);

// The semantic checks of validate_scenario, reporting through `check`.
void check_scenario(const Scenario& scenario, const Checker& check);
// check_scenario, then current.file made absolute (relative to `base_directory`) and its grid
// read and checked (current.file_checksum filled in): what every scenario read from a file goes
// through.
void finish_scenario(Scenario& scenario, const std::filesystem::path& base_directory,
                     const Checker& check);

// Distributions (scenario_distribution.cpp): whether a scenario table has a distribution value
// or a [random] table; the scenario of such a table (its nominal instance, with the
// distribution attached); the table a distribution was read from (as resolved, distributions
// and [random] as written).
bool table_is_distribution(const toml::table& table);
// Whether `node` is one distribution value: a table whose keys are among uniform, normal,
// choice, int and clip, with at least one of the first four.
bool is_distribution_value(const toml::node& node);
Scenario read_distribution(const toml::table& table, std::string_view source_name,
                           const std::filesystem::path& base_directory);
const toml::table& distribution_table(const ScenarioDistribution& distribution);

}  // namespace auvtrack::config_detail
