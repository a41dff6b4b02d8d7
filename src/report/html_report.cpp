#include "report/html_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "config/scenario_loader.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/run_file_names.h"
#include "report/figures.h"
#include "report/report_assets.h"
#include "report/report_inputs.h"
#include "sim/current_field.h"
#include "sim/gridded_current.h"

namespace auvtrack::report {

namespace fs = std::filesystem;

namespace {

// The summaries a folder kind writes at its top, with the kind they name.
constexpr std::pair<const char*, const char*> kSummaries[] = {
    {"suite.json", "suite"}, {"sweep.json", "sweep"}, {"robustness.json", "robustness"}};
// Folders below an experiment that hold no experiment of their own.
constexpr const char* kNotExperiments[] = {"runs",    "logs",    "figures",
                                           "configs", "replays", "node_modules"};
constexpr int kMaxDepth = 6;  // sweep: points/<id>/tasks/<task>
constexpr const char* kDataBegin = "<script type=\"application/json\" id=\"auvtrack-data\">";
constexpr const char* kDataEnd = "</script>";

double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(value * scale) / scale;
}
nlohmann::json number(double value, int digits) {
  if (!std::isfinite(value)) return nullptr;
  return rounded(value, digits);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be read", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json read_json(const fs::path& path) {
  try {
    return nlohmann::json::parse(read_text(path));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not JSON ({})", path.string(), e.what()));
  }
}

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

// The PNG figures of `folder` (figures/*.png), as data URIs.
nlohmann::json figures_of(const fs::path& folder) {
  nlohmann::json figures = nlohmann::json::array();
  const fs::path dir = folder / "figures";
  if (!fs::is_directory(dir)) return figures;
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".png") files.push_back(entry);
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    figures.push_back({{"name", file.filename().string()},
                       {"src", "data:image/png;base64," + base64(read_text(file))}});
  }
  return figures;
}

// Columns `x` and `y` of a CSV file with a header; errors name the file and the line.
std::vector<std::pair<double, double>> read_columns(const fs::path& path, std::string_view x,
                                                    std::string_view y) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be read", path.string()));
  return parse_csv_columns(in, path.string(), x, y);
}

// At most `max_points` points: the means of consecutive runs of rows (x: the run's last).
nlohmann::json binned_curve(const std::vector<std::pair<double, double>>& rows, int max_points) {
  nlohmann::json xs = nlohmann::json::array(), ys = nlohmann::json::array();
  const std::size_t per_bin =
      std::max<std::size_t>(1, (rows.size() + static_cast<std::size_t>(max_points) - 1) /
                                   static_cast<std::size_t>(max_points));
  for (std::size_t begin = 0; begin < rows.size(); begin += per_bin) {
    const std::size_t end = std::min(rows.size(), begin + per_bin);
    double sum = 0.0;
    for (std::size_t k = begin; k < end; ++k) sum += rows[k].second;
    xs.push_back(rows[end - 1].first);
    ys.push_back(number(sum / static_cast<double>(end - begin), 4));
  }
  return {{"x", xs}, {"y", ys}, {"episodes_per_point", per_bin}};
}

// The arena, obstacles, band and the current sampled on a grid at a few times.
nlohmann::json scenario_json(const Scenario& scenario, const HtmlReportOptions& options) {
  nlohmann::json obstacles = nlohmann::json::array();
  for (const Obstacle& o : scenario.obstacles) {
    obstacles.push_back({{"x", o.centre_m.x},
                         {"y", o.centre_m.y},
                         {"r", o.radius_m},
                         {"vx", o.velocity_mps.x},
                         {"vy", o.velocity_mps.y}});
  }
  const CurrentField field(scenario);
  const double horizon_s = scenario.decision_dt_s() * scenario.time.max_decisions;
  const int times = field.is_steady() ? 1 : std::max(2, options.field_times);
  const int n = std::max(2, options.field_grid);
  const double half = scenario.arena_half_width_m;
  nlohmann::json snapshots = nlohmann::json::array();
  double max_speed = 0.0;
  for (int k = 0; k < times; ++k) {
    const double t = times == 1 ? 0.0 : horizon_s * k / (times - 1);
    const CurrentField::Snapshot snapshot = field.at(t);
    nlohmann::json u = nlohmann::json::array(), v = nlohmann::json::array();
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Vec2 p{-half + (i + 0.5) * 2.0 * half / n, -half + (j + 0.5) * 2.0 * half / n};
        const Vec2 w = snapshot.velocity(p);
        u.push_back(number(w.x, 4));  // null (not finite): land or outside a gridded current
        v.push_back(number(w.y, 4));
        if (std::isfinite(w.x) && std::isfinite(w.y)) max_speed = std::max(max_speed, norm(w));
      }
    }
    snapshots.push_back({{"t", t}, {"u", u}, {"v", v}});
  }
  // The land of a gridded current: disks at its land nodes (docs/currents.md, land), those that
  // reach into the arena.
  nlohmann::json land_nodes = nlohmann::json::array();
  double land_radius = 0.0;
  if (const GriddedCurrent* grid = field.grid()) {
    land_radius = grid->land_radius_m();
    for (const Vec2& p : grid->land_nodes()) {
      if (std::abs(p.x) <= half + land_radius && std::abs(p.y) <= half + land_radius) {
        land_nodes.push_back({rounded(p.x, 3), rounded(p.y, 3)});
      }
    }
  }
  return {{"name", scenario.name},
          {"description", scenario.description},
          {"land", {{"radius_m", land_radius}, {"nodes", land_nodes}}},
          {"arena_half_width_m", half},
          {"num_auvs", scenario.num_auvs()},
          {"decision_dt_s", scenario.decision_dt_s()},
          {"max_decisions", scenario.time.max_decisions},
          {"standoff_radius_m", scenario.reward.standoff_radius_m},
          {"band_inner_m", scenario.success.band_inner_m},
          {"band_outer_m", scenario.success.band_outer_m},
          {"obstacles", obstacles},
          {"field",
           {{"steady", field.is_steady()},
            {"grid", n},
            {"max_speed_mps", number(max_speed, 4)},
            {"snapshots", snapshots}}}};
}

// Little-endian bytes of integers, base64-encoded: the replays' compact form (the page decodes
// them with atob and typed arrays).
template <typename Int>
void append_little_endian(std::string& bytes, Int value) {
  using Unsigned = std::make_unsigned_t<Int>;
  const auto bits = static_cast<Unsigned>(value);
  for (std::size_t b = 0; b < sizeof(Int); ++b) {
    bytes += static_cast<char>((bits >> (8 * b)) & 0xff);
  }
}

// One replayed episode, decimated to at most `max_frames` frames (the last always kept). Each
// vehicle is base64 of int16 triplets (x, y, heading) per frame: positions in units of
// position_scale_m (the largest |coordinate| of the episode maps to 32767, so the error is at
// most half a unit: 0.3 mm in a 20 m arena), headings wrapped to [−π, π] in units of
// heading_scale_rad (π/32767); steps are base64 int32 and times base64 float32.
nlohmann::json replay_json(const Trajectory& trajectory, int max_frames) {
  const std::size_t frames = trajectory.target.size();
  const std::size_t stride =
      std::max<std::size_t>(1, (frames + static_cast<std::size_t>(max_frames) - 1) /
                                   static_cast<std::size_t>(max_frames));
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < frames; k += stride) kept.push_back(k);
  if (!kept.empty() && kept.back() != frames - 1) kept.push_back(frames - 1);
  double largest = 0.0;
  const auto measure = [&](const std::vector<TrajectoryPoint>& points) {
    for (std::size_t k : kept) {
      largest =
          std::max({largest, std::abs(points[k].position_m.x), std::abs(points[k].position_m.y)});
    }
  };
  measure(trajectory.target);
  for (const auto& points : trajectory.auvs) measure(points);
  if (!std::isfinite(largest)) {
    throw std::runtime_error("a trajectory position is not a finite number");
  }
  const double position_scale = std::max(largest, 1e-3) / 32767.0;
  const double heading_scale = kPi / 32767.0;
  const auto vehicle = [&](const std::vector<TrajectoryPoint>& points) {
    std::string bytes;
    for (std::size_t k : kept) {
      const double heading = std::remainder(points[k].heading_rad, 2.0 * kPi);  // [−π, π]
      append_little_endian(
          bytes, static_cast<std::int16_t>(std::lround(points[k].position_m.x / position_scale)));
      append_little_endian(
          bytes, static_cast<std::int16_t>(std::lround(points[k].position_m.y / position_scale)));
      append_little_endian(bytes, static_cast<std::int16_t>(std::lround(
                                      std::isfinite(heading) ? heading / heading_scale : 0.0)));
    }
    return base64(bytes);
  };
  std::string steps, times;
  for (std::size_t k : kept) {
    append_little_endian(steps, static_cast<std::int32_t>(trajectory.target[k].step));
    const float time = static_cast<float>(trajectory.target[k].time_s);
    std::uint32_t bits = 0;
    std::memcpy(&bits, &time, sizeof bits);
    append_little_endian(times, bits);
  }
  nlohmann::json auvs = nlohmann::json::array();
  for (const auto& points : trajectory.auvs) auvs.push_back(vehicle(points));
  return {{"decimation", stride},
          {"frames", kept.size()},
          {"encoding", "base64 little-endian: step int32, t float32, vehicles int16 x,y,heading"},
          {"position_scale_m", position_scale},
          {"heading_scale_rad", heading_scale},
          {"step", base64(steps)},
          {"t", base64(times)},
          {"target", vehicle(trajectory.target)},
          {"auvs", auvs}};
}

// The replays of one run: replays/replays.json's episodes, or trajectory.csv (episode 0) alone
// for a folder written before the replays were kept.
nlohmann::json run_replays(const fs::path& run_dir, const std::string& label,
                           const HtmlReportOptions& options, std::vector<std::string>& missing) {
  nlohmann::json replays = nlohmann::json::array();
  const fs::path index_path = run_dir / kReplaysDir / kReplaysIndexFile;
  if (fs::exists(index_path)) {
    for (const ReplayIndexEntry& e :
         parse_replay_index(read_text(index_path), index_path.string())) {
      const fs::path csv = run_dir / kReplaysDir / e.file;
      nlohmann::json replay = replay_json(read_trajectory_csv(csv), options.max_replay_frames);
      replay["episode"] = e.episode;
      replay["roles"] = e.roles;
      replay["metrics"] = e.metrics;
      // An instance file beside the trajectory (randomized instances): shown with the replay.
      fs::path instance = csv;
      instance.replace_extension(".toml");
      replay["instance_toml"] =
          fs::exists(instance) ? nlohmann::json(read_text(instance)) : nlohmann::json(nullptr);
      replays.push_back(replay);
    }
  } else if (fs::exists(run_dir / "trajectory.csv")) {
    nlohmann::json replay =
        replay_json(read_trajectory_csv(run_dir / "trajectory.csv"), options.max_replay_frames);
    replay["episode"] = 0;
    replay["roles"] = {"first"};
    replay["metrics"] = nullptr;
    replay["instance_toml"] = nullptr;
    replays.push_back(replay);
    missing.push_back(fmt::format(
        "{}: only episode 0 has a trajectory (no {}/{}: evaluated before the median and worst "
        "episodes were kept)",
        label, kReplaysDir, kReplaysIndexFile));
  } else {
    missing.push_back(fmt::format("{}: no replay trajectories ({}/{} and trajectory.csv absent)",
                                  label, kReplaysDir, kReplaysIndexFile));
  }
  return replays;
}

nlohmann::json experiment_json(const fs::path& root, const fs::path& dir,
                               const HtmlReportOptions& options) {
  const nlohmann::json report = read_json(dir / "report.json");
  if (!report.is_object() || !report.contains("algorithms") || !report["algorithms"].is_array()) {
    throw std::runtime_error(
        fmt::format("{}: not a report (no array 'algorithms')", (dir / "report.json").string()));
  }
  std::vector<std::string> missing;
  const std::string path = fs::relative(dir, root).generic_string();
  nlohmann::json section = {{"path", path == "." ? "" : path},
                            {"scenario_name", report.value("scenario_name", "")},
                            {"algorithms", report["algorithms"]},
                            {"statistics", report.value("statistics", "")},
                            {"figure3_policy", report.value("figure3_policy", "")},
                            {"eval_episodes", report.value("eval_episodes", 0)},
                            {"eval_seed", report.value("eval_seed", 0)},
                            {"budget", report.value("budget", "")},
                            {"total_steps", report.value("total_steps", 0)}};
  const fs::path scenario_file = dir / "scenario.toml";
  if (fs::exists(scenario_file)) {
    section["scenario_toml"] = read_text(scenario_file);
    try {
      section["scenario"] = scenario_json(load_scenario(scenario_file.string()), options);
    } catch (const std::exception& e) {
      section["scenario"] = nullptr;
      missing.push_back(
          fmt::format("the scenario could not be loaded for the replays: {}", e.what()));
    }
  } else {
    section["scenario_toml"] = nullptr;
    section["scenario"] = nullptr;
    missing.push_back("no scenario.toml: the replays show no arena, current or obstacles");
  }
  // Instances are the scenario's own today (only the episode seed varies); a randomized
  // instance would come as replays/episode<K>.toml beside its trajectory (run_replays).
  section["instances_randomized"] = false;

  nlohmann::json runs = nlohmann::json::array();
  int with_curves = 0;
  for (const nlohmann::json& entry : report.value("runs", nlohmann::json::array())) {
    if (!entry.is_object() || !entry.contains("dir") || !entry["dir"].is_string()) continue;
    const fs::path run_dir = dir / entry["dir"].get<std::string>();
    const std::string algorithm = entry.value("algorithm", "");
    const std::uint64_t seed = entry.value("seed", std::uint64_t{0});
    const std::string label = seed == 0 ? algorithm : fmt::format("{} seed {}", algorithm, seed);
    nlohmann::json run = {{"algorithm", algorithm},
                          {"seed", seed},
                          {"label", label},
                          {"dir", entry["dir"]},
                          {"training", entry.value("training", nlohmann::json(nullptr))}};
    if (fs::exists(run_dir / "metrics.csv")) {
      run["returns"] = binned_curve(read_columns(run_dir / "metrics.csv", "env_steps", "return"),
                                    options.max_curve_points);
      ++with_curves;
    } else {
      run["returns"] = nullptr;
    }
    if (fs::exists(run_dir / "evaluations.csv")) {
      run["evaluations"] =
          binned_curve(read_columns(run_dir / "evaluations.csv", "decisions", "mean_success"),
                       options.max_curve_points);
    } else {
      run["evaluations"] = nullptr;
    }
    run["replays"] = run_replays(run_dir, label, options, missing);
    runs.push_back(run);
  }
  section["runs"] = runs;
  if (with_curves == 0) {
    missing.push_back("no training curves (no run has metrics.csv: classical policies only)");
  }
  section["figures"] = figures_of(dir);
  section["missing"] = missing;
  return section;
}

void find_experiments(const fs::path& dir, int depth, std::vector<fs::path>& found) {
  if (fs::exists(dir / "report.json")) found.push_back(dir);
  if (depth >= kMaxDepth) return;
  std::vector<fs::path> children;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (!entry.is_directory() || entry.is_symlink()) continue;
    const std::string name = entry.path().filename().string();
    if (std::find(std::begin(kNotExperiments), std::end(kNotExperiments), name) !=
        std::end(kNotExperiments)) {
      continue;
    }
    children.push_back(entry.path());
  }
  std::sort(children.begin(), children.end());
  for (const fs::path& child : children) find_experiments(child, depth + 1, found);
}

// "</" inside the data would close its <script>; "<\/" reads as the same JSON string.
std::string script_safe(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && (text[i + 1] == '/' || text[i + 1] == '!')) {
      out += "<\\u002";
      out += text[i + 1] == '/' ? 'f' : '1';
      ++i;
      continue;
    }
    out += text[i];
  }
  return out;
}

std::string html_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

nlohmann::json html_report_data(const fs::path& dir, const HtmlReportOptions& options) {
  if (!fs::is_directory(dir)) {
    throw std::invalid_argument(fmt::format("{}: not a folder", dir.string()));
  }
  nlohmann::json data = {{"generator", "auvtrack"}, {"folder", dir.filename().string()}};
  nlohmann::json summary = nullptr;
  std::string kind;
  for (const auto& [file, name] : kSummaries) {
    if (fs::exists(dir / file)) {
      summary = read_json(dir / file);
      if (!summary.is_object()) {
        throw std::runtime_error(fmt::format("{}: not a JSON object", (dir / file).string()));
      }
      kind = name;
      break;
    }
  }
  std::vector<fs::path> experiment_dirs;
  find_experiments(dir, 0, experiment_dirs);
  if (kind.empty()) kind = fs::exists(dir / "report.json") ? "reproduce" : "folder";
  if (summary.is_null() && experiment_dirs.empty()) {
    throw std::invalid_argument(fmt::format(
        "{}: not a results folder (no suite.json, sweep.json, robustness.json or report.json "
        "in it or below it)",
        dir.string()));
  }
  data["kind"] = kind;
  const nlohmann::json& meta =
      summary.is_null() ? read_json(experiment_dirs.front() / "report.json") : summary;
  for (const char* key : {"command", "date", "machine", "statistics"}) {
    data[key] = meta.is_object() && meta.contains(key) ? meta[key] : nlohmann::json(nullptr);
  }
  // The summary's own table: a suite's tasks repeat the experiments' statistics; a sweep's
  // points and their ranks are its own.
  data["summary"] = kind == "sweep" ? summary : nlohmann::json(nullptr);
  nlohmann::json experiments = nlohmann::json::array();
  for (const fs::path& e : experiment_dirs) experiments.push_back(experiment_json(dir, e, options));
  data["experiments"] = experiments;
  data["figures"] = kind == "reproduce" ? nlohmann::json::array() : figures_of(dir);
  nlohmann::json missing = nlohmann::json::array();
  bool any_figure = !data["figures"].empty();
  for (const nlohmann::json& e : experiments) any_figure = any_figure || !e["figures"].empty();
  if (!any_figure) {
    missing.push_back("no figures (no figures/*.png: made without gnuplot, or with --no-figures)");
  }
  data["missing"] = missing;
  const ReportAssets& assets = report_assets();
  data["charts"] = assets.charts;
  data["chart_library"] = assets.charts ? std::string(assets.chart_name) : std::string();
  data["options"] = {{"max_replay_frames", options.max_replay_frames},
                     {"max_curve_points", options.max_curve_points}};
  return data;
}

std::string html_report_page(const nlohmann::json& data) {
  const ReportAssets& assets = report_assets();
  std::string title = "auvtrack report";
  if (data.contains("folder") && data["folder"].is_string()) {
    title += ": " + data["folder"].get<std::string>();
  }
  std::string page;
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<title>" + html_escape(title) + "</title>\n";
  page += "<style>\n" + std::string(assets.page_css) + "\n</style>\n";
  if (assets.charts) {
    page += "<style>\n" + std::string(assets.chart_css) + "\n</style>\n";
    page += "<!-- " + std::string(assets.chart_name) + ", inlined; its licence:\n" +
            script_safe(std::string(assets.chart_license)) + "\n-->\n";
    page += "<script>\n" + std::string(assets.chart_js) + "\n</script>\n";
  }
  page +=
      "</head>\n<body>\n<div id=\"app\"><noscript>This report needs JavaScript.</noscript>"
      "</div>\n";
  page += kDataBegin;
  page += script_safe(data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  page += kDataEnd;
  page += "\n<script>\n" + std::string(assets.page_js) + "\n</script>\n</body>\n</html>\n";
  return page;
}

fs::path write_html_report(const fs::path& dir, const HtmlReportOptions& options) {
  const std::string page = html_report_page(html_report_data(dir, options));
  const fs::path out = dir / kHtmlReportFile;
  write_file_atomically(out, page);
  return out;
}

nlohmann::json read_html_report_data(const std::string& html) {
  const std::size_t begin = html.find(kDataBegin);
  if (begin == std::string::npos) throw std::invalid_argument("the page holds no report data");
  const std::size_t from = begin + std::string_view(kDataBegin).size();
  const std::size_t end = html.find(kDataEnd, from);
  if (end == std::string::npos) throw std::invalid_argument("the report data is not closed");
  return nlohmann::json::parse(html.substr(from, end - from));
}

}  // namespace auvtrack::report
