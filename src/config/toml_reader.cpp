#include "config/toml_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <sstream>
#include <system_error>

namespace auvtrack::config_detail {

// ---------------------------------------------------------------------------------------------
// names and suggestions

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string_view describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string join_path(const std::string& path, std::string_view key) {
  // Concatenated by hand: every key read and checked builds its path (fmt costs twice as much).
  std::string joined;
  joined.reserve(path.size() + 1 + key.size());
  if (!path.empty()) joined.append(path).push_back('.');
  joined.append(key);
  return joined;
}

// ---------------------------------------------------------------------------------------------
// SourceMap

void SourceMap::add(std::string key, const toml::source_region& region) {
  if (region.begin) positions_.insert_or_assign(std::move(key), region.begin);
}

std::string SourceMap::prefix(std::string_view key) const {
  std::string path(key);
  while (true) {
    if (const auto it = positions_.find(path); it != positions_.end()) return at(it->second);
    const std::size_t cut = path.find_last_of(".[");
    if (cut == std::string::npos) return at({});
    path.resize(cut);
  }
}

std::string SourceMap::at(const toml::source_position& position) const {
  if (!position) return fmt::format("{}: ", source_name_);
  return fmt::format("{}:{}:{}: ", source_name_, position.line, position.column);
}

// ---------------------------------------------------------------------------------------------
// TableReader

namespace {

const toml::table& empty_table() {
  static const toml::table table;
  return table;
}

}  // namespace

void TableReader::read(std::string_view key, std::string& out) {
  if (const Found found = find(key))
    out = value_of<std::string>(*found.node, found.path, "a string");
}

void TableReader::read(std::string_view key, bool& out) {
  if (const Found found = find(key)) out = value_of<bool>(*found.node, found.path, "a boolean");
}

void TableReader::read(std::string_view key, int& out) {
  if (const Found found = find(key)) out = int_value(*found.node, found.path);
}

void TableReader::read(std::string_view key, std::int64_t& out) {
  if (const Found found = find(key))
    out = value_of<std::int64_t>(*found.node, found.path, "an integer");
}

void TableReader::read(std::string_view key, double& out) {
  if (const Found found = find(key)) out = number(*found.node, found.path);
}

void TableReader::read(std::string_view key, Vec2& out) {
  if (const Found found = find(key)) out = vec2(*found.node, found.path);
}

void TableReader::read(std::string_view key, std::vector<Vec2>& out) {
  const Found found = find(key);
  if (!found) return;
  const toml::node* node = found.node;
  const std::string& path = found.path;
  const toml::array* array = node->as_array();
  if (!array) {
    fail(*node, path, fmt::format("expected an array of [x, y] arrays, got {}", describe(*node)));
  }
  out.clear();
  for (std::size_t i = 0; i < array->size(); ++i) {
    const std::string element = fmt::format("{}[{}]", path, i);
    sources_.add(element, (*array)[i].source());
    out.push_back(vec2((*array)[i], element));
  }
}

void TableReader::read(std::string_view key, std::vector<int>& out) {
  const Found found = find(key);
  if (!found) return;
  const toml::node* node = found.node;
  const std::string& path = found.path;
  const toml::array* array = node->as_array();
  if (!array) {
    fail(*node, path, fmt::format("expected an array of integers, got {}", describe(*node)));
  }
  out.clear();
  for (std::size_t i = 0; i < array->size(); ++i) {
    const std::string element = fmt::format("{}[{}]", path, i);
    sources_.add(element, (*array)[i].source());
    out.push_back(int_value((*array)[i], element));
  }
}

void TableReader::read_one_of(std::string_view key, std::string& out,
                              std::span<const std::string_view> allowed) {
  const Found found = find(key);
  if (!found) return;
  const std::string& text = value_of<std::string>(*found.node, found.path, "a string");
  if (std::find(allowed.begin(), allowed.end(), text) == allowed.end()) {
    fail_unknown_value(*found.node, found.path, text, allowed);
  }
  out = text;
}

void TableReader::require(std::string_view key, std::string_view what) const {
  if (!table_.contains(key)) {
    throw ConfigError(
        fmt::format("{}{}: required {} is missing", sources_.at(position_), path_of(key), what));
  }
}

namespace {

// Where `key` of `table` is written (the key itself, else its value), or `fallback`.
toml::source_position key_position(const toml::table& table, std::string_view key,
                                   toml::source_position fallback) {
  const auto it = table.find(key);
  if (it == table.end()) return fallback;
  return it->first.source().begin ? it->first.source().begin : it->second.source().begin;
}

}  // namespace

void TableReader::fail_at_key(std::string_view key, std::string_view message) const {
  throw ConfigError(fmt::format("{}{}: {}", sources_.at(key_position(table_, key, position_)),
                                path_of(key), message));
}

void TableReader::fail_unknown_key(std::string_view key, std::string_view suggestion) const {
  std::string message = fmt::format("unknown key '{}'", path_of(key));
  if (!suggestion.empty()) message += fmt::format(" (did you mean '{}'?)", suggestion);
  throw ConfigError(sources_.at(key_position(table_, key, position_)) + message);
}

void TableReader::reject_unknown_keys() const {
  for (auto&& [key, node] : table_) {
    if (std::find(known_.begin(), known_.end(), key.str()) != known_.end()) continue;
    const std::string_view match = closest_match(key.str(), known_);
    fail_unknown_key(key.str(), match.empty() ? std::string() : path_of(match));
  }
}

std::string TableReader::path_of(std::string_view key) const { return join_path(path_, key); }

TableReader::Found TableReader::find(std::string_view key) {
  known_.push_back(key);
  const toml::node* node = table_.get(key);
  if (!node) return {};
  Found found{node, path_of(key)};
  sources_.add(found.path, node->source());
  return found;
}

TableReader TableReader::sub_table(std::string_view key) {
  Found found = find(key);
  const toml::node* node = found.node;
  const std::string path = found ? std::move(found.path) : path_of(key);
  const toml::table* sub = node ? node->as_table() : &empty_table();
  if (!sub) fail(*node, path, fmt::format("expected a table, got {}", describe(*node)));
  return TableReader(*sub, path, node ? node->source().begin : toml::source_position{}, sources_);
}

const toml::array* TableReader::find_table_array(std::string_view key) {
  const Found found = find(key);
  if (!found) return nullptr;
  const toml::array* array = found.node->as_array();
  if (!array) {
    fail(*found.node, found.path,
         fmt::format("expected an array of tables ([[{}]]), got {}", found.path,
                     describe(*found.node)));
  }
  return array;
}

TableReader TableReader::element_table(const toml::array& array, std::string_view key,
                                       std::size_t index) {
  const toml::node& element = array[index];
  const std::string element_path = fmt::format("{}[{}]", path_of(key), index);
  const toml::table* sub = element.as_table();
  if (!sub) {
    fail(element, element_path, fmt::format("expected a table, got {}", describe(element)));
  }
  sources_.add(element_path, element.source());
  return TableReader(*sub, element_path, element.source().begin, sources_);
}

void TableReader::fail(const toml::node& node, const std::string& path,
                       std::string_view message) const {
  throw ConfigError(fmt::format("{}{}: {}", sources_.at(node.source().begin), path, message));
}

void TableReader::fail_unknown_value(const toml::node& node, const std::string& path,
                                     std::string_view text,
                                     std::span<const std::string_view> allowed) const {
  fail(node, path, fmt::format("unknown value \"{}\" (allowed: {})", text, quoted_list(allowed)));
}

int TableReader::int_value(const toml::node& node, const std::string& path) const {
  const std::int64_t value = value_of<std::int64_t>(node, path, "an integer");
  if (value < INT_MIN || value > INT_MAX) {
    fail(node, path, fmt::format("out of range for a 32-bit integer (got {})", value));
  }
  return static_cast<int>(value);
}

double TableReader::number(const toml::node& node, const std::string& path) const {
  if (const toml::value<std::int64_t>* integer = node.as_integer()) {
    return static_cast<double>(integer->get());
  }
  const toml::value<double>* value = node.as_floating_point();
  if (!value) fail(node, path, fmt::format("expected a number, got {}", describe(node)));
  return value->get();
}

Vec2 TableReader::vec2(const toml::node& node, const std::string& path) const {
  const toml::array* array = node.as_array();
  if (!array || array->size() != 2) {
    const std::string got = array ? fmt::format("an array of {} element{}", array->size(),
                                                array->size() == 1 ? "" : "s")
                                  : std::string(describe(node));
    fail(node, path, fmt::format("expected [x, y] (an array of 2 numbers), got {}", got));
  }
  return {number((*array)[0], path + "[0]"), number((*array)[1], path + "[1]")};
}

// ---------------------------------------------------------------------------------------------
// Checker

void Checker::fail(std::string_view key, std::string_view message) const {
  const std::string full_key = key_prefix_ + std::string(key);
  throw ConfigError(fmt::format("{}{}: {}", sources_ ? sources_->prefix(full_key) : std::string(),
                                full_key, message));
}

void Checker::fail_at(std::initializer_list<std::string_view> position_keys, std::string_view key,
                      std::string_view message) const {
  const std::string full_key = key_prefix_ + std::string(key);
  std::string position;
  if (sources_) {
    position = sources_->prefix(full_key);
    for (const std::string_view candidate : position_keys) {
      const std::string full_candidate = key_prefix_ + std::string(candidate);
      if (sources_->has(full_candidate)) {
        position = sources_->prefix(full_candidate);
        break;
      }
    }
  }
  throw ConfigError(fmt::format("{}{}: {}", position, full_key, message));
}

void Checker::finite(std::string_view key, double value) const {
  if (!std::isfinite(value)) fail(key, fmt::format("must be finite (got {})", value));
}

void Checker::finite(std::string_view key, Vec2 value) const {
  if (!std::isfinite(value.x) || !std::isfinite(value.y)) {
    fail(key, fmt::format("must be finite (got [{}, {}])", value.x, value.y));
  }
}

void Checker::at_least(std::string_view key, std::int64_t value, std::int64_t minimum) const {
  if (value < minimum) fail(key, fmt::format("must be >= {} (got {})", minimum, value));
}

// ---------------------------------------------------------------------------------------------
// writing

std::string format_double(double value) {
  std::string text = fmt::format("{}", value);  // "inf", "-inf" and "nan" are TOML too
  if (std::isfinite(value) && text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

namespace {

// A distribution ({ uniform = [0, 1] }) is the one table written inline, where it stands.
// [[key]] tables: an array of tables that are not inline.
bool is_table_array(const toml::node& node) {
  const toml::array* array = node.as_array();
  return array && !array->empty() && std::all_of(array->begin(), array->end(), [](const auto& e) {
           return e.is_table() && !is_distribution_value(e);
         });
}

void append_value(std::string& out, const toml::node& node) {
  if (const toml::value<double>* value = node.as_floating_point()) {
    out += format_double(value->get());
  } else if (const toml::table* table = node.as_table()) {
    out += "{ ";
    bool first = true;
    for (auto&& [key, element] : *table) {
      if (!first) out += ", ";
      first = false;
      out += key.str();
      out += " = ";
      append_value(out, element);
    }
    out += first ? "}" : " }";
  } else if (const toml::array* array = node.as_array()) {
    out += '[';
    for (std::size_t i = 0; i < array->size(); ++i) {
      if (i > 0) out += ", ";
      append_value(out, (*array)[i]);
    }
    out += ']';
  } else {
    // Strings (as "..." with escapes, like the schemas), integers, booleans.
    constexpr toml::format_flags kFlags = toml::toml_formatter::default_flags &
                                          ~toml::format_flags::allow_literal_strings &
                                          ~toml::format_flags::allow_multi_line_strings;
    std::ostringstream text;
    text << toml::toml_formatter{node, kFlags};
    out += text.str();
  }
}

void append_table(std::string& out, const toml::table& table, const std::string& path) {
  for (auto&& [key, node] : table) {
    if ((node.is_table() && !is_distribution_value(node)) || is_table_array(node)) continue;
    out += key.str();
    out += " = ";
    append_value(out, node);
    out += '\n';
  }
  for (auto&& [key, node] : table) {
    const std::string child =
        path.empty() ? std::string(key.str()) : fmt::format("{}.{}", path, key.str());
    if (const toml::table* sub = node.as_table(); sub && !is_distribution_value(node)) {
      out += fmt::format("\n[{}]\n", child);
      append_table(out, *sub, child);
    } else if (is_table_array(node)) {
      for (const toml::node& element : *node.as_array()) {
        out += fmt::format("\n[[{}]]\n", child);
        append_table(out, *element.as_table(), child);
      }
    }
  }
}

}  // namespace

std::string format_value(const toml::node& node) {
  std::string out;
  append_value(out, node);
  return out;
}

std::string format_toml(const toml::table& table) {
  std::string out;
  append_table(out, table, "");
  return out;
}

// ---------------------------------------------------------------------------------------------
// files and presets

toml::table parse_toml(std::string_view text, std::string_view source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    const toml::source_position& position = error.source().begin;
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", source_name, position.line,
                                  position.column, error.description()));
  }
}

void merge_into(toml::table& base, const toml::table& overlay) {
  for (auto&& [key, node] : overlay) {
    toml::table* base_table = base[key.str()].as_table();
    if (base_table && node.is_table()) {
      merge_into(*base_table, *node.as_table());
    } else {
      base.insert_or_assign(key, node);
    }
  }
}

namespace {

// "a FIFO", "a directory", ... for "is not a regular file" messages.
std::string_view file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::string read_text_file(const std::string& path, std::string_view what) {
  const auto failure = [&](std::string_view reason) {
    return ConfigError(fmt::format("cannot read {} file '{}': {}", what, path, reason));
  };
  const auto system_failure = [&](int code) {
    return failure(std::error_code(code, std::generic_category()).message());
  };
  const auto check = [&](const struct stat& status) {
    if (!S_ISREG(status.st_mode)) {
      throw failure(fmt::format("is {}, not a regular file", file_kind(status.st_mode)));
    }
    if (static_cast<std::uintmax_t>(status.st_size) > kMaxConfigFileBytes) {
      throw failure(fmt::format("is {} bytes, more than the {} MiB limit of config files",
                                status.st_size, kMaxConfigFileBytes >> 20));
    }
  };
  // Checked before opening, so that a FIFO or a device is never opened; and again on the open
  // file (non-blocking, in case it was replaced in between).
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0) throw system_failure(errno);
  check(status);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw system_failure(errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::fstat(fd, &status) != 0) throw system_failure(errno);
  check(status);
  // At most one byte more than the limit, however the file changes while it is read.
  std::string text;
  std::array<char, 1 << 16> buffer;
  while (text.size() <= kMaxConfigFileBytes) {
    const std::size_t want = std::min(buffer.size(), kMaxConfigFileBytes + 1 - text.size());
    const ssize_t count = ::read(fd, buffer.data(), want);
    if (count < 0) {
      if (errno == EINTR) continue;
      throw system_failure(errno);
    }
    if (count == 0) break;
    text.append(buffer.data(), static_cast<std::size_t>(count));
  }
  if (text.size() > kMaxConfigFileBytes) {
    throw failure(
        fmt::format("is more than the {} MiB limit of config files", kMaxConfigFileBytes >> 20));
  }
  return text;
}

bool looks_like_path(const std::string& name) {
  std::error_code ignored;
  return name.find_first_of("/\\") != std::string::npos || name.ends_with(".toml") ||
         std::filesystem::exists(name, ignored);
}

ConfigError unknown_preset_error(std::string_view what, std::string_view name,
                                 std::span<const std::string_view> presets) {
  std::string message = fmt::format("unknown {} '{}': neither a preset ({}) nor an existing file",
                                    what, name, quoted_list(presets));
  if (const std::string_view match = closest_match(name, presets); !match.empty()) {
    message += fmt::format(" (did you mean '{}'?)", match);
  }
  return ConfigError(message);
}

}  // namespace auvtrack::config_detail
