#include "config/field_list.h"

#include <cmath>

namespace auvtrack::config_detail {

std::string Bounds::text(bool integer) const {
  const auto number = [&](double value) {
    return integer ? fmt::format("{}", static_cast<std::int64_t>(value)) : fmt::format("{}", value);
  };
  if (integer && !min_open && !max_open && max == min + 1.0) {
    return fmt::format("{} or {}", number(min), number(max));
  }
  return fmt::format("{}{}, {}{}", min_open ? '(' : '[', number(min), number(max),
                     max_open ? ')' : ']');
}

namespace {

std::string must_be(const Bounds& bounds, bool integer) {
  const std::string range = bounds.text(integer);
  return range.find(" or ") != std::string::npos ? "must be " + range : "must be in " + range;
}

}  // namespace

void check_number(const Checker& check, const std::string& key, double value, Bounds bounds) {
  check.finite(key, value);
  if (!bounds.contains(value)) {
    check.fail(key, fmt::format("{} (got {})", must_be(bounds, false), value));
  }
}

void check_integer(const Checker& check, const std::string& key, std::int64_t value,
                   Bounds bounds) {
  if (!bounds.contains(static_cast<double>(value))) {
    check.fail(key, fmt::format("{} (got {})", must_be(bounds, true), value));
  }
}

void check_vector(const Checker& check, const std::string& key, Vec2 value, Bounds bounds) {
  check.finite(key, value);
  if (!bounds.contains(value.x) || !bounds.contains(value.y)) {
    check.fail(
        key, fmt::format("{} in x and y (got [{}, {}])", must_be(bounds, false), value.x, value.y));
  }
}

toml::array toml_vector(Vec2 value) { return toml::array{value.x, value.y}; }

namespace {

// `text` as one Markdown table cell.
std::string cell(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string code(std::string_view text) {
  return text.empty() ? std::string() : fmt::format("`{}`", text);
}

}  // namespace

std::string keys_markdown(std::span<const DefaultColumn> defaults, std::string_view table_prefix) {
  std::string out;
  const std::span<const KeyInfo> keys = defaults.front().keys;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const KeyInfo& key = keys[i];
    if (i == 0 || key.table != keys[i - 1].table) {
      const std::string name = fmt::format("{}{}", table_prefix, key.table);
      if (name.empty()) {
        out += "\n## Top level\n\n";
      } else if (key.in_array) {
        out += fmt::format("\n## [[{}]]\n\n", name);
      } else {
        out += fmt::format("\n## [{}]\n\n", name);
      }
      out += "| key | type |";
      for (const DefaultColumn& column : defaults) out += fmt::format(" {} |", column.heading);
      out += " unit | allowed | meaning |\n|---|---|";
      for (std::size_t c = 0; c < defaults.size(); ++c) out += "---|";
      out += "---|---|---|\n";
    }
    // The type has `\|` between enum names already.
    out += fmt::format("| `{}` | {} |", key.key, key.type);
    for (const DefaultColumn& column : defaults) {
      const std::string& value = column.keys[i].default_text;
      out += fmt::format(" {} |", value == "required" ? value : code(cell(value)));
    }
    out += fmt::format(" {} | {} | {} |\n", cell(key.unit), code(key.range), cell(key.meaning));
  }
  return out;
}

}  // namespace auvtrack::config_detail
