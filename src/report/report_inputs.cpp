#include "report/report_inputs.h"

#include <fmt/core.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/csv.h"

namespace auvtrack::report {

std::vector<std::pair<double, double>> parse_csv_columns(std::istream& in,
                                                         std::string_view source_name,
                                                         std::string_view x, std::string_view y) {
  std::string line;
  if (!std::getline(in, line)) {
    throw std::runtime_error(fmt::format("{}: cannot be read or is empty", source_name));
  }
  const std::vector<std::string_view> header = split_csv_line(line);
  const auto column = [&](std::string_view name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw std::runtime_error(fmt::format("{}:1: no '{}' column", source_name, name));
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t cx = column(x), cy = column(y);
  std::vector<std::pair<double, double>> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string_view> fields = split_csv_line(line);
    std::optional<double> vx, vy;
    if (cx < fields.size() && cy < fields.size()) {
      vx = parse_number(fields[cx]);
      vy = parse_number(fields[cy]);
    }
    if (!vx || !vy) {
      throw std::runtime_error(
          fmt::format("{}:{}: '{}' and '{}' must be numbers", source_name, number, x, y));
    }
    rows.emplace_back(*vx, *vy);
  }
  return rows;
}

std::vector<ReplayIndexEntry> parse_replay_index(std::string_view text,
                                                 std::string_view source_name) {
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not JSON ({})", source_name, e.what()));
  }
  if (!index.is_object() || !index.contains("episodes") || !index["episodes"].is_array()) {
    throw std::runtime_error(fmt::format("{}: no array 'episodes'", source_name));
  }
  std::vector<ReplayIndexEntry> entries;
  for (const nlohmann::json& e : index["episodes"]) {
    const auto fail = [&](std::string_view what) {
      return std::runtime_error(
          fmt::format("{}: episode {}: {}", source_name, entries.size(), what));
    };
    if (!e.is_object()) throw fail("not an object");
    if (!e.contains("episode") || !e["episode"].is_number_integer() ||
        e["episode"].get<std::int64_t>() < 0 ||
        e["episode"].get<std::int64_t>() > std::numeric_limits<int>::max()) {
      throw fail("'episode' must be an integer >= 0");
    }
    if (!e.contains("file") || !e["file"].is_string()) throw fail("no string 'file'");
    const std::string file = e["file"].get<std::string>();
    if (file.empty() || file.find('/') != std::string::npos || file == "." || file == ".." ||
        file.size() < 5 || file.substr(file.size() - 4) != ".csv") {
      throw fail(fmt::format("'file' must be a plain .csv file name (got '{}')", file));
    }
    nlohmann::json roles = e.value("roles", nlohmann::json::array());
    if (!roles.is_array() ||
        !std::all_of(roles.begin(), roles.end(), [](const auto& r) { return r.is_string(); })) {
      throw fail("'roles' must be an array of strings");
    }
    ReplayIndexEntry entry;
    entry.episode = e["episode"].get<int>();
    entry.file = file;
    entry.roles = roles;
    entry.metrics = e;
    entry.metrics.erase("file");
    entries.push_back(std::move(entry));
  }
  return entries;
}

}  // namespace auvtrack::report
