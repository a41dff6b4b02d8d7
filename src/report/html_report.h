// report.html: one self-contained page (its data, script, style and figures inline; it opens
// from file:// with no server and no network) built from a results folder's own files alone
// (docs/report.md). Generic over the folder kinds: every experiment folder (one with
// report.json: a `reproduce` folder, a suite's tasks/<task>/, a sweep's
// points/<id>/tasks/<task>/) below the folder becomes a section, and the folder's own summary
// (suite.json, sweep.json) the aggregate table. What a folder lacks (figures, training logs,
// replay trajectories, the charting library of this build) is said on the page.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace auvtrack::report {

inline constexpr const char* kHtmlReportFile = "report.html";

struct HtmlReportOptions {
  int max_replay_frames = 200;  // frames kept of one replayed episode (evenly spaced, last kept)
  int max_curve_points = 300;   // points of one training curve (means of consecutive episodes)
  int field_grid = 15;          // current-field arrows per arena side
  int field_times = 9;          // field snapshots over an episode of a time-varying current
};

// The data the page shows (the JSON embedded in report.html). Throws std::invalid_argument
// when `dir` is not a folder, or holds neither a summary nor any report.json; std::runtime_error
// naming the file when one of its JSON or CSV files cannot be read.
nlohmann::json html_report_data(const std::filesystem::path& dir,
                                const HtmlReportOptions& options = {});

// The page of html_report_data's result.
std::string html_report_page(const nlohmann::json& data);

// Writes DIR/report.html atomically and returns its path.
std::filesystem::path write_html_report(const std::filesystem::path& dir,
                                        const HtmlReportOptions& options = {});

// The data embedded in a page html_report_page wrote; throws std::invalid_argument when the
// text holds none.
nlohmann::json read_html_report_data(const std::string& html);

}  // namespace auvtrack::report
