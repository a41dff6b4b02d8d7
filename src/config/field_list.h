// Internal: one declaration per config key. Each config struct has one field list (Field<S>: TOML
// key, member, unit, allowed range, meaning; the struct's default member initialiser stays the
// one default) and each TOML table one Schema (its fields and its sub-tables). Reading
// (TableReader), validation (finiteness, ranges), writing the resolved TOML and the key reference
// tables (docs/reference/*.md) are all derived from the schema; cross-field checks stay explicit
// functions of the loaders, run after the per-field checks.
//
// Adding a key: the struct member with its default, one Field entry in the struct's list, a test.
#pragma once

#include <fmt/format.h>
#include <toml++/toml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "config/toml_reader.h"
#include "config/train_config.h"
#include "core/vec2.h"

namespace auvtrack::config_detail {

// ---------------------------------------------------------------------------------------------
// allowed ranges

// The interval a number (or each element or component of a list or vector) must lie in.
// Every numeric key has finite limits: where its maths is defined and float32 (the learners'
// tensors) holds the value and the results computed from it.
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // min itself is excluded
  bool max_open = false;  // max itself is excluded

  bool contains(double value) const {
    return (min_open ? value > min : value >= min) && (max_open ? value < max : value <= max);
  }
  bool bounded() const {
    return min > -std::numeric_limits<double>::infinity() &&
           max < std::numeric_limits<double>::infinity();
  }
  // "[1, 4096]", "(0, 1]"; an integer range of two values is "1 or 2".
  std::string text(bool integer) const;
};

// [min, max]
constexpr Bounds closed(double min, double max) { return {min, max, false, false}; }
// (min, max]
constexpr Bounds above_up_to(double min, double max) { return {min, max, true, false}; }
// (min, max)
constexpr Bounds open(double min, double max) { return {min, max, true, true}; }

// ---------------------------------------------------------------------------------------------
// fields

// An enum-valued member, reached through functions generated from its name table.
template <class S>
struct EnumMember {
  std::string_view (*get)(const S&);         // the value's name ("invalid" outside the table)
  bool (*set)(S&, std::string_view);         // false for a name not in the table
  std::vector<std::string_view> (*names)();  // the table's names, in its order
};

template <class S>
using Member =
    std::variant<bool S::*, int S::*, std::int64_t S::*, double S::*, std::string S::*, Vec2 S::*,
                 std::vector<Vec2> S::*, std::vector<int> S::*, EnumMember<S>>;

// One key of a TOML table, read into one member of S.
template <class S>
struct Field {
  std::string_view key;
  Member<S> member;
  std::string_view unit;     // "m", "1/m", "-" (dimensionless), "" (not a quantity)
  Bounds bounds;             // numbers, list elements, vector components
  std::string_view meaning;  // one line for the key reference
  bool required = false;     // the table must have the key
  // For lists: non-empty = the list must not be empty, and this is the message.
  std::string_view if_empty = {};
};

template <class T>
struct MemberClass;
template <class S, class T>
struct MemberClass<T S::*> {
  using type = S;
  using value = T;
};

// Field of an enum member: the names come from `Names`, an array of EnumName<E>.
template <auto M, const auto& Names>
EnumMember<typename MemberClass<decltype(M)>::type> enum_member() {
  using S = typename MemberClass<decltype(M)>::type;
  return {
      [](const S& s) { return name_of(Names, s.*M); },
      [](S& s, std::string_view name) {
        for (const auto& entry : Names) {
          if (entry.name == name) {
            s.*M = entry.value;
            return true;
          }
        }
        return false;
      },
      [] {
        std::vector<std::string_view> names;
        for (const auto& entry : Names) names.push_back(entry.name);
        return names;
      },
  };
}

// ---------------------------------------------------------------------------------------------
// tables

// One key as the reference tables show it.
struct KeyInfo {
  std::string table;  // "" for the root, "current.drag", "current.vortex" (an array: [[...]])
  bool in_array = false;
  std::string key;
  std::string path;          // "current.drag.drag_coefficient", "current.vortex[].centre_m"
  std::string type;          // "float", "integer", "[x, y]", "\"a\" | \"b\"", ...
  std::string default_text;  // as TOML ("required" for required keys)
  std::string unit;
  std::string range;  // "(0, 1]", "" when not numeric
  std::string meaning;
  Bounds bounds;
  bool integer = false;    // integer or list of integers
  bool is_number = false;  // numeric value, list or vector
  bool is_vector = false;  // [x, y] or list of [x, y]
  bool is_list = false;    // list of numbers or of [x, y]
};

template <class S>
struct Schema;

// A sub-table ([key]) or array of tables ([[key]]) of a table of S, held in a member of S (or,
// for a table that only groups keys of S itself, in S). Made by table_of, self_table, array_of.
template <class S>
struct SubTable {
  std::string_view key;
  void (*read)(TableReader& table, std::string_view key, S& s);
  void (*check)(const Checker& check, const std::string& path, std::string_view key, const S& s);
  void (*write)(toml::table& out, std::string_view key, const S& s);
  // Appends the key reference of this table and its sub-tables (defaults from `s`; an array's
  // elements from the element struct's default).
  void (*describe)(std::vector<KeyInfo>& out, const std::string& path, std::string_view key,
                   const S& s);
};

template <class S>
struct Schema {
  std::span<const Field<S>> fields;
  std::span<const SubTable<S>> tables = {};
};

// ---------------------------------------------------------------------------------------------
// the derived operations

template <class S>
void read_schema(TableReader& table, const Schema<S>& schema, S& s);
template <class S>
void check_schema(const Checker& check, const std::string& path, const Schema<S>& schema,
                  const S& s);
template <class S>
toml::table write_schema(const Schema<S>& schema, const S& s);
template <class S>
void describe_schema(std::vector<KeyInfo>& out, const std::string& path, bool in_array,
                     const Schema<S>& schema, const S& s);

// The non-template parts (field_list.cpp).
void check_number(const Checker& check, const std::string& key, double value, Bounds bounds);
void check_integer(const Checker& check, const std::string& key, std::int64_t value, Bounds bounds);
void check_vector(const Checker& check, const std::string& key, Vec2 value, Bounds bounds);
toml::array toml_vector(Vec2 value);
// The values of one default column of the key reference: `keys` describe the same schema (in
// the same order) with the values of one configuration.
struct DefaultColumn {
  std::string_view heading;
  std::span<const KeyInfo> keys;
};

// Markdown tables, one per TOML table (headed "## [table]", "## [[array]]", "## Top level"):
// key, type, one column per entry of `defaults`, unit, allowed range, meaning. `table_prefix`
// is put in front of the table names.
std::string keys_markdown(std::span<const DefaultColumn> defaults, std::string_view table_prefix);

namespace field_ops {

template <class S>
void read(TableReader& table, const Field<S>& field, S& s) {
  if (field.required) table.require(field.key);
  std::visit(
      [&](const auto& member) {
        using M = std::decay_t<decltype(member)>;
        if constexpr (std::is_same_v<M, EnumMember<S>>) {
          std::string name;
          const std::vector<std::string_view> names = member.names();
          table.read_one_of(field.key, name, names);
          if (!name.empty()) member.set(s, name);
        } else {
          table.read(field.key, s.*member);
        }
      },
      field.member);
}

template <class S>
void check(const Checker& check, const std::string& path, const Field<S>& field, const S& s) {
  const std::string key = join_path(path, field.key);
  std::visit(
      [&](const auto& member) {
        using M = std::decay_t<decltype(member)>;
        if constexpr (std::is_same_v<M, EnumMember<S>>) {
          if (member.get(s) == "invalid") check.fail(key, "invalid value (outside the enum)");
        } else {
          using T = typename MemberClass<M>::value;
          const T& value = s.*member;
          if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>) {
            check_integer(check, key, value, field.bounds);
          } else if constexpr (std::is_same_v<T, double>) {
            check_number(check, key, value, field.bounds);
          } else if constexpr (std::is_same_v<T, Vec2>) {
            check_vector(check, key, value, field.bounds);
          } else if constexpr (std::is_same_v<T, std::vector<Vec2>> ||
                               std::is_same_v<T, std::vector<int>>) {
            if (!field.if_empty.empty() && value.empty()) check.fail(key, field.if_empty);
            for (std::size_t i = 0; i < value.size(); ++i) {
              const std::string element = fmt::format("{}[{}]", key, i);
              if constexpr (std::is_same_v<T, std::vector<Vec2>>) {
                check_vector(check, element, value[i], field.bounds);
              } else {
                check_integer(check, element, value[i], field.bounds);
              }
            }
          }
        }
      },
      field.member);
}

template <class S>
void write(toml::table& out, const Field<S>& field, const S& s) {
  std::visit(
      [&](const auto& member) {
        using M = std::decay_t<decltype(member)>;
        if constexpr (std::is_same_v<M, EnumMember<S>>) {
          out.insert_or_assign(field.key, member.get(s));
        } else {
          using T = typename MemberClass<M>::value;
          const T& value = s.*member;
          if constexpr (std::is_same_v<T, Vec2>) {
            out.insert_or_assign(field.key, toml_vector(value));
          } else if constexpr (std::is_same_v<T, std::vector<Vec2>>) {
            toml::array array;
            for (const Vec2 v : value) array.push_back(toml_vector(v));
            out.insert_or_assign(field.key, std::move(array));
          } else if constexpr (std::is_same_v<T, std::vector<int>>) {
            toml::array array;
            for (const int v : value) array.push_back(v);
            out.insert_or_assign(field.key, std::move(array));
          } else {
            out.insert_or_assign(field.key, value);
          }
        }
      },
      field.member);
}

template <class S>
KeyInfo describe(const std::string& path, bool in_array, const Field<S>& field, const S& s) {
  KeyInfo info;
  info.table = path;
  info.in_array = in_array;
  info.key = field.key;
  info.path = in_array ? fmt::format("{}[].{}", path, field.key) : join_path(path, field.key);
  info.unit = field.unit;
  info.meaning = field.meaning;
  info.bounds = field.bounds;
  toml::table value;
  write(value, field, s);
  info.default_text = field.required ? "required" : format_value(*value.get(field.key));
  std::visit(
      [&](const auto& member) {
        using M = std::decay_t<decltype(member)>;
        if constexpr (std::is_same_v<M, EnumMember<S>>) {
          info.type = quoted_list(member.names());
          for (std::size_t at = info.type.find(", "); at != std::string::npos;
               at = info.type.find(", ", at)) {
            info.type.replace(at, 2, " \\| ");
          }
        } else {
          using T = typename MemberClass<M>::value;
          if constexpr (std::is_same_v<T, bool>) info.type = "boolean";
          if constexpr (std::is_same_v<T, std::string>) info.type = "string";
          if constexpr (std::is_same_v<T, int>) info.type = "integer (32-bit)";
          if constexpr (std::is_same_v<T, std::int64_t>) info.type = "integer (64-bit)";
          if constexpr (std::is_same_v<T, double>) info.type = "float";
          if constexpr (std::is_same_v<T, Vec2>) info.type = "[x, y] floats";
          if constexpr (std::is_same_v<T, std::vector<Vec2>>) info.type = "array of [x, y]";
          if constexpr (std::is_same_v<T, std::vector<int>>) info.type = "array of integers";
          info.integer = std::is_same_v<T, int> || std::is_same_v<T, std::int64_t> ||
                         std::is_same_v<T, std::vector<int>>;
          info.is_vector = std::is_same_v<T, Vec2> || std::is_same_v<T, std::vector<Vec2>>;
          info.is_list =
              std::is_same_v<T, std::vector<Vec2>> || std::is_same_v<T, std::vector<int>>;
          info.is_number = info.integer || info.is_vector || std::is_same_v<T, double>;
          if (info.is_number) info.range = field.bounds.text(info.integer);
        }
      },
      field.member);
  return info;
}

}  // namespace field_ops

// [key] whose keys are read into s.*M (a struct with the schema Child).
template <auto M, const auto& Child>
SubTable<typename MemberClass<decltype(M)>::type> table_of(std::string_view key) {
  using S = typename MemberClass<decltype(M)>::type;
  return {
      key,
      [](TableReader& table, std::string_view k, S& s) {
        table.table(k, [&](TableReader& sub) { read_schema(sub, Child, s.*M); });
      },
      [](const Checker& check, const std::string& path, std::string_view k, const S& s) {
        check_schema(check, join_path(path, k), Child, s.*M);
      },
      [](toml::table& out, std::string_view k, const S& s) {
        out.insert_or_assign(k, write_schema(Child, s.*M));
      },
      [](std::vector<KeyInfo>& out, const std::string& path, std::string_view k, const S& s) {
        describe_schema(out, join_path(path, k), false, Child, s.*M);
      },
  };
}

// [key] whose keys are members of S itself (Child is a Schema<S>): a table that only groups.
template <class S, const Schema<S>& Child>
SubTable<S> self_table(std::string_view key) {
  return {
      key,
      [](TableReader& table, std::string_view k, S& s) {
        table.table(k, [&](TableReader& sub) { read_schema(sub, Child, s); });
      },
      [](const Checker& check, const std::string& path, std::string_view k, const S& s) {
        check_schema(check, join_path(path, k), Child, s);
      },
      [](toml::table& out, std::string_view k, const S& s) {
        out.insert_or_assign(k, write_schema(Child, s));
      },
      [](std::vector<KeyInfo>& out, const std::string& path, std::string_view k, const S& s) {
        describe_schema(out, join_path(path, k), false, Child, s);
      },
  };
}

// [[key]]: each table is one element of the std::vector s.*M (elements with the schema Child;
// keys a table leaves out keep the element struct's defaults).
template <auto M, const auto& Child>
SubTable<typename MemberClass<decltype(M)>::type> array_of(std::string_view key) {
  using S = typename MemberClass<decltype(M)>::type;
  using T = typename MemberClass<decltype(M)>::value::value_type;
  return {
      key,
      [](TableReader& table, std::string_view k, S& s) {
        table.table_array(
            k, [&](TableReader& sub) { read_schema(sub, Child, (s.*M).emplace_back()); });
      },
      [](const Checker& check, const std::string& path, std::string_view k, const S& s) {
        const std::vector<T>& elements = s.*M;
        for (std::size_t i = 0; i < elements.size(); ++i) {
          check_schema(check, fmt::format("{}[{}]", join_path(path, k), i), Child, elements[i]);
        }
      },
      [](toml::table& out, std::string_view k, const S& s) {
        toml::array array;
        for (const T& element : s.*M) array.push_back(write_schema(Child, element));
        out.insert_or_assign(k, std::move(array));
      },
      [](std::vector<KeyInfo>& out, const std::string& path, std::string_view k, const S&) {
        describe_schema(out, join_path(path, k), true, Child, T{});
      },
  };
}

template <class S>
void read_schema(TableReader& table, const Schema<S>& schema, S& s) {
  for (const Field<S>& field : schema.fields) field_ops::read(table, field, s);
  for (const SubTable<S>& sub : schema.tables) sub.read(table, sub.key, s);
}

template <class S>
void check_schema(const Checker& check, const std::string& path, const Schema<S>& schema,
                  const S& s) {
  for (const Field<S>& field : schema.fields) field_ops::check(check, path, field, s);
  for (const SubTable<S>& sub : schema.tables) sub.check(check, path, sub.key, s);
}

template <class S>
toml::table write_schema(const Schema<S>& schema, const S& s) {
  toml::table out;
  for (const Field<S>& field : schema.fields) field_ops::write(out, field, s);
  for (const SubTable<S>& sub : schema.tables) sub.write(out, sub.key, s);
  return out;
}

template <class S>
void describe_schema(std::vector<KeyInfo>& out, const std::string& path, bool in_array,
                     const Schema<S>& schema, const S& s) {
  for (const Field<S>& field : schema.fields) {
    out.push_back(field_ops::describe(path, in_array, field, s));
  }
  for (const SubTable<S>& sub : schema.tables) sub.describe(out, path, sub.key, s);
}

// ---------------------------------------------------------------------------------------------
// the schemas' key references (defined in the loaders), with `values` as the default column

std::vector<KeyInfo> train_keys(const TrainConfig& values);  // train_config_loader.cpp
std::vector<KeyInfo> scenario_keys(const Scenario& values);  // scenario_loader.cpp

// The TOML text of the built-in train preset `name` (empty for an unknown name).
std::string_view train_preset_toml(std::string_view name);

}  // namespace auvtrack::config_detail
