// The readers of report.html's inputs that html_report.cpp adds to the project's own (the
// trajectory CSV is figures.h's): two numeric columns of a CSV with a header (metrics.csv,
// evaluations.csv) and a run's replays/replays.json. Errors are std::runtime_error naming the
// source (and the line); fuzz/report_inputs_fuzz.cpp fuzzes both.
#pragma once

#include <istream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace auvtrack::report {

// Columns `x` and `y` (by header name) of every non-empty row after the header, as numbers.
std::vector<std::pair<double, double>> parse_csv_columns(std::istream& in,
                                                         std::string_view source_name,
                                                         std::string_view x, std::string_view y);

// One episode entry of replays.json.
struct ReplayIndexEntry {
  int episode = 0;
  std::string file;        // a plain file name in the replays folder
  nlohmann::json roles;    // array of strings
  nlohmann::json metrics;  // the entry without "file"
};

// replays.json's "episodes": each an object with an integer "episode" ≥ 0, a "file" that is a
// plain file name ending in .csv (no folder part, so that it cannot point out of the folder) and
// an optional "roles" array of strings.
std::vector<ReplayIndexEntry> parse_replay_index(std::string_view text,
                                                 std::string_view source_name);

}  // namespace auvtrack::report
