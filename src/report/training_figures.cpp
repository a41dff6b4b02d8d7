// Figs. 4 and 5: training curves over seeds, and success bars from a reproduce report.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "core/csv.h"
#include "core/run_file_names.h"
#include "core/statistics.h"
#include "report/figures.h"
#include "report/gnuplot.h"

namespace auvtrack::report {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// metrics.csv

struct RunCurve {
  std::string algorithm;
  int seed = 0;
  std::vector<double> episode;
  std::vector<double> value;
};

// "<algo>-seed<K>" → (algo, K).
std::optional<std::pair<std::string, int>> parse_run_name(const std::string& name) {
  const std::size_t at = name.rfind("-seed");
  if (at == std::string::npos || at == 0) return std::nullopt;
  const std::string digits = name.substr(at + 5);
  if (digits.empty() || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::make_pair(name.substr(0, at), std::stoi(digits));
}

// Reads the episode column and `metric` of one metrics.csv; nullopt when the csv has no
// such column (its columns are added to `columns_seen`).
std::optional<RunCurve> read_run_curve(const fs::path& csv, const std::string& metric,
                                       std::vector<std::string>& columns_seen) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error(fmt::format("cannot read '{}'", csv.string()));
  std::string line;
  if (!std::getline(in, line))
    throw std::runtime_error(fmt::format("{}: empty file", csv.string()));
  std::vector<std::string> columns;
  for (std::string_view c : split_csv_line(line)) columns.emplace_back(c);
  for (const std::string& c : columns) {
    if (std::find(columns_seen.begin(), columns_seen.end(), c) == columns_seen.end()) {
      columns_seen.push_back(c);
    }
  }
  auto column = [&columns](std::string_view name) -> std::optional<std::size_t> {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end()) return std::nullopt;
    return static_cast<std::size_t>(it - columns.begin());
  };
  const std::optional<std::size_t> episode_column = column("episode");
  if (!episode_column) {
    throw std::runtime_error(fmt::format("{}:1: no 'episode' column", csv.string()));
  }
  const std::optional<std::size_t> metric_column = column(metric);
  if (!metric_column) return std::nullopt;
  RunCurve curve;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string_view> fields = split_csv_line(line);
    if (fields.size() == 1 && fields[0].empty()) continue;
    if (fields.size() != columns.size()) {
      throw std::runtime_error(fmt::format("{}:{}: {} fields, the header has {}", csv.string(),
                                           line_number, fields.size(), columns.size()));
    }
    const std::optional<double> episode = parse_number(fields[*episode_column]);
    const std::string_view cell = fields[*metric_column];
    const std::optional<double> value = cell.empty() ? std::nan("") : parse_number(cell);
    if (!episode || !std::isfinite(*episode) || !value) {
      throw std::runtime_error(fmt::format("{}:{}: {}: not a number ('{}')", csv.string(),
                                           line_number, !value ? metric : "episode",
                                           !value ? cell : fields[*episode_column]));
    }
    curve.episode.push_back(*episode);
    curve.value.push_back(*value);
  }
  return curve;
}

// ---------------------------------------------------------------------------------------------
// report.json

using nlohmann::json;

[[noreturn]] void report_error(const fs::path& file, const std::string& key,
                               const std::string& message) {
  throw std::runtime_error(fmt::format("{}: {}: {}", file.string(), key, message));
}

double json_number(const json& j, const fs::path& file, const std::string& key) {
  if (j.is_null()) return std::nan("");
  if (!j.is_number()) report_error(file, key, "expected a number or null");
  return j.get<double>();
}

const json& json_member(const json& j, const fs::path& file, const std::string& key,
                        std::string_view member) {
  if (!j.is_object()) report_error(file, key, "expected an object");
  const auto it = j.find(member);
  if (it == j.end()) report_error(file, fmt::format("{}.{}", key, member), "missing");
  return *it;
}

SuccessEstimate json_interval(double mean, const json& ci, const fs::path& file,
                              const std::string& key) {
  if (!ci.is_array() || ci.size() != 2) report_error(file, key, "expected [lo, hi]");
  return {mean, json_number(ci[0], file, key + "[0]"), json_number(ci[1], file, key + "[1]")};
}

// {"mean": m, "ci95": [lo, hi]}
SuccessEstimate json_estimate(const json& j, const fs::path& file, const std::string& key) {
  const double mean = json_number(json_member(j, file, key, "mean"), file, key + ".mean");
  return json_interval(mean, json_member(j, file, key, "ci95"), file, key + ".ci95");
}

std::vector<SuccessEstimate> json_per_auv(const json& j, const fs::path& file,
                                          const std::string& key) {
  std::vector<SuccessEstimate> out;
  if (j.is_array()) {  // [{"mean", "ci95"}, ...]
    for (std::size_t i = 0; i < j.size(); ++i) {
      out.push_back(json_estimate(j[i], file, fmt::format("{}[{}]", key, i)));
    }
  } else if (j.is_object()) {  // eval's {"mean": [..], "ci95": [[lo, hi], ..]}
    const json& means = json_member(j, file, key, "mean");
    const json& cis = json_member(j, file, key, "ci95");
    if (!means.is_array() || !cis.is_array() || means.size() != cis.size()) {
      report_error(file, key, "expected \"mean\" and \"ci95\" arrays of equal length");
    }
    for (std::size_t i = 0; i < means.size(); ++i) {
      out.push_back(json_interval(json_number(means[i], file, fmt::format("{}.mean[{}]", key, i)),
                                  cis[i], file, fmt::format("{}.ci95[{}]", key, i)));
    }
  } else {
    report_error(file, key, "expected an array of {\"mean\", \"ci95\"} objects");
  }
  if (out.empty()) report_error(file, key, "no AUVs");
  return out;
}

// A name as a gnuplot data-file string.
std::string data_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += c == '"' || c == '\n' ? '\'' : c;
  return out + "\"";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Fig. 4

std::vector<double> trailing_moving_average(std::span<const double> values, int window) {
  if (window < 1) {
    throw std::invalid_argument(fmt::format("smoothing window must be >= 1 (got {})", window));
  }
  std::vector<double> out(values.size());
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (std::isfinite(values[k])) {
      sum += values[k];
      ++count;
    }
    if (k >= static_cast<std::size_t>(window) && std::isfinite(values[k - window])) {
      sum -= values[k - window];
      --count;
    }
    out[k] = count > 0 ? sum / count : std::nan("");
  }
  return out;
}

std::vector<CurveBand> training_curve_bands(const fs::path& reproduce_dir,
                                            const std::string& metric, int window) {
  if (window < 1) {
    throw std::invalid_argument(fmt::format("smoothing window must be >= 1 (got {})", window));
  }
  const fs::path runs_dir = reproduce_dir / "runs";
  const std::string expected =
      fmt::format("(expected {}/<algo>-seed<K>/metrics.csv)", runs_dir.string());
  if (!fs::is_directory(runs_dir)) {
    throw std::runtime_error(
        fmt::format("no training runs: '{}' is not a directory {}", runs_dir.string(), expected));
  }
  std::vector<std::pair<std::string, fs::path>> run_files;
  for (const fs::directory_entry& entry : fs::directory_iterator(runs_dir)) {
    if (entry.is_directory() && parse_run_name(entry.path().filename().string()) &&
        fs::is_regular_file(entry.path() / rl::kMetricsFile)) {
      run_files.emplace_back(entry.path().filename().string(), entry.path() / rl::kMetricsFile);
    }
  }
  if (run_files.empty()) {
    throw std::runtime_error(
        fmt::format("no training runs in '{}' {}", runs_dir.string(), expected));
  }
  std::sort(run_files.begin(), run_files.end());
  std::map<std::string, std::vector<RunCurve>> by_algorithm;
  std::vector<std::string> columns;
  for (const auto& [name, file] : run_files) {
    std::optional<RunCurve> curve = read_run_curve(file, metric, columns);
    if (!curve) continue;
    const auto [algorithm, seed] = *parse_run_name(name);
    curve->algorithm = algorithm;
    curve->seed = seed;
    curve->value = trailing_moving_average(curve->value, window);
    by_algorithm[algorithm].push_back(std::move(*curve));
  }
  if (by_algorithm.empty()) {
    std::string list;
    for (const std::string& c : columns) list += (list.empty() ? "" : ", ") + c;
    throw std::runtime_error(
        fmt::format("metric '{}' is not a column of any metrics.csv in '{}' "
                    "(columns: {})",
                    metric, runs_dir.string(), list));
  }

  std::vector<CurveBand> bands;
  for (auto& [algorithm, runs] : by_algorithm) {
    std::sort(runs.begin(), runs.end(),
              [](const RunCurve& a, const RunCurve& b) { return a.seed < b.seed; });
    CurveBand band;
    band.algorithm = algorithm;
    std::map<double, std::vector<double>> at_episode;  // smoothed values of every seed
    for (const RunCurve& run : runs) {
      band.seeds.push_back(run.seed);
      for (std::size_t k = 0; k < run.episode.size(); ++k) {
        at_episode[run.episode[k]].push_back(run.value[k]);
      }
    }
    const std::size_t n = at_episode.size();
    const std::size_t stride = (n + kMaxCurvePoints - 1) / kMaxCurvePoints;
    std::size_t j = 0;
    for (const auto& [episode, values] : at_episode) {
      const bool keep = j % stride == 0 || j + 1 == n;
      ++j;
      if (!keep) continue;
      std::vector<double> finite;
      for (double v : values) {
        if (std::isfinite(v)) finite.push_back(v);
      }
      if (finite.empty()) continue;
      const MeanWithCi m = bootstrap_mean_ci(finite);
      band.episode.push_back(episode);
      band.mean.push_back(m.mean);
      band.lo.push_back(m.ci95.lo);
      band.hi.push_back(m.ci95.hi);
      band.count.push_back(m.count);
    }
    bands.push_back(std::move(band));
  }
  return bands;
}

void draw_training_curves(const fs::path& reproduce_dir, const std::string& metric,
                          const fs::path& out_png, int window) {
  FigureFiles files(out_png, ".png");
  const std::vector<CurveBand> bands = training_curve_bands(reproduce_dir, metric, window);
  std::string data;
  std::string styles;
  std::vector<std::string> clauses;
  std::string data_file;
  for (std::size_t a = 0; a < bands.size(); ++a) {
    const CurveBand& band = bands[a];
    std::string seeds;
    for (int s : band.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
    fmt::format_to(std::back_inserter(data),
                   "# {} (seeds {}): episode  mean  ci95_lo  ci95_hi  seeds_at_episode\n",
                   band.algorithm, seeds);
    for (std::size_t k = 0; k < band.episode.size(); ++k) {
      fmt::format_to(std::back_inserter(data), "{} {} {} {} {}\n", data_number(band.episode[k]),
                     data_number(band.mean[k]), data_number(band.lo[k]), data_number(band.hi[k]),
                     band.count[k]);
    }
    data += "\n\n";
    styles += fmt::format("set linetype {} lc rgb '{}' lw 2  # {}\n", a + 1, series_colour(a),
                          band.algorithm);
  }
  data_file = gnuplot_quote(files.add_data("curves", data));
  for (std::size_t a = 0; a < bands.size(); ++a) {
    const std::size_t seeds = bands[a].seeds.size();
    clauses.push_back(fmt::format("{} index {} using 1:3:4 with filledcurves lt {} notitle",
                                  data_file, a, a + 1));
    clauses.push_back(fmt::format("{} index {} using 1:2 with lines lt {} title {}", data_file, a,
                                  a + 1,
                                  gnuplot_quote(fmt::format("{} ({} seed{})", bands[a].algorithm,
                                                            seeds, seeds == 1 ? "" : "s"))));
  }
  std::string script =
      script_header(files, "Fig. 4: training curves", "auvtrack plot curves", "the PNG and SVG");
  script += "set encoding utf8\nset grid\nset key below horizontal\n";
  script += "set xlabel 'episode'\n";
  script += "set ylabel " +
            gnuplot_quote(fmt::format("{} (moving average of {} episodes)", metric, window)) + "\n";
  if (metric.find("success") != std::string::npos) script += "set yrange [0:1]\n";
  script +=
      "set title " +
      gnuplot_quote("mean over seeds; band: 95% bootstrap CI over seeds (src/core/statistics.h)") +
      "\n";
  script += "set style fill transparent solid 0.25 noborder\n" + styles;
  script += png_and_svg(files, 900, 600, plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
}

// ---------------------------------------------------------------------------------------------
// Fig. 5

std::vector<AlgorithmSuccess> read_success_report(const fs::path& report_json) {
  std::ifstream in(report_json);
  if (!in) throw std::runtime_error(fmt::format("cannot read report '{}'", report_json.string()));
  json report;
  try {
    report = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: invalid JSON: {}", report_json.string(), e.what()));
  }
  const json& algorithms = json_member(report, report_json, "(top level)", "algorithms");
  if (!algorithms.is_array() || algorithms.empty()) {
    report_error(report_json, "algorithms", "expected a non-empty array");
  }
  std::vector<AlgorithmSuccess> out;
  for (std::size_t a = 0; a < algorithms.size(); ++a) {
    const std::string key = fmt::format("algorithms[{}]", a);
    const json& name = json_member(algorithms[a], report_json, key, "name");
    if (!name.is_string()) report_error(report_json, key + ".name", "expected a string");
    AlgorithmSuccess entry;
    entry.name = name.get<std::string>();
    entry.per_auv = json_per_auv(json_member(algorithms[a], report_json, key, "per_auv_success"),
                                 report_json, key + ".per_auv_success");
    entry.system = json_estimate(json_member(algorithms[a], report_json, key, "system_success"),
                                 report_json, key + ".system_success");
    out.push_back(std::move(entry));
  }
  return out;
}

void draw_success_bars(const fs::path& report_json, const fs::path& out_png) {
  FigureFiles files(out_png, ".png");
  const std::vector<AlgorithmSuccess> algorithms = read_success_report(report_json);
  std::size_t auvs = 0;
  for (const AlgorithmSuccess& a : algorithms) auvs = std::max(auvs, a.per_auv.size());
  std::string data = "# algorithm";
  for (std::size_t i = 0; i < auvs; ++i) data += fmt::format("  auv{0}_mean lo hi", i + 1);
  data += "  system_mean lo hi  (NaN: not in the report)\n";
  const SuccessEstimate missing{std::nan(""), std::nan(""), std::nan("")};
  for (const AlgorithmSuccess& a : algorithms) {
    data += data_string(a.name);
    for (std::size_t i = 0; i <= auvs; ++i) {
      const SuccessEstimate& e = i == auvs              ? a.system
                                 : i < a.per_auv.size() ? a.per_auv[i]
                                                        : missing;
      fmt::format_to(std::back_inserter(data), "  {} {} {}", data_number(e.mean), data_number(e.lo),
                     data_number(e.hi));
    }
    data += "\n";
  }
  const std::string data_file = gnuplot_quote(files.add_data("success", data));
  std::string styles;
  std::vector<std::string> clauses;
  for (std::size_t i = 0; i <= auvs; ++i) {
    const bool system = i == auvs;
    styles += fmt::format("set linetype {} lc rgb '{}'  # {}\n", i + 1,
                          system ? "#404040" : series_colour(i),
                          system ? std::string("system") : fmt::format("AUV {}", i + 1));
    const std::size_t c = 2 + 3 * i;
    clauses.push_back(fmt::format("{} using {}:{}:{}{} lt {} title '{}'",
                                  i == 0 ? data_file : std::string("''"), c, c + 1, c + 2,
                                  i == 0 ? ":xtic(1)" : "", i + 1,
                                  system ? std::string("system") : fmt::format("AUV {}", i + 1)));
  }
  std::string script = script_header(files, "Fig. 5: per-AUV and system success",
                                     "auvtrack plot success", "the PNG and SVG");
  script += "set encoding utf8\nset grid ytics\nset key below horizontal\n";
  script += "set ylabel 'success rate'\nset yrange [0:1.05]\n";
  script += "set title " +
            gnuplot_quote(fmt::format("Success per algorithm ({}): mean, whiskers 95% CI",
                                      report_json.filename().string())) +
            "\n";
  script += "set style data histogram\nset style histogram errorbars gap 2 lw 1.5\n";
  script += "set style fill solid 0.85 border -1\nset boxwidth 0.9\n" + styles;
  script += png_and_svg(files, 900, 560, plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
}

// ---------------------------------------------------------------------------------------------
// suite

namespace {

// System success as grouped bars with 95% CI whiskers: one group per x position, one bar per
// series in each group (NaN: not run).
struct GroupedSuccess {
  std::vector<std::string> series;
  std::vector<std::string> groups;
  std::vector<std::vector<SuccessEstimate>> estimates;  // [group][series]
};

struct GroupedSuccessText {
  std::string data_name;     // the data file's name part
  std::string group_column;  // the data file's first column ("task")
  std::string missing;       // what NaN means in the data file
  std::string what;          // the script header's description
  std::string command;       // the command whose report it draws
  std::string title;
};

void draw_grouped_success(const fs::path& out_png, const GroupedSuccess& bars,
                          const GroupedSuccessText& text) {
  FigureFiles files(out_png, ".png");
  std::string data = "# " + text.group_column;
  for (const std::string& a : bars.series) data += fmt::format("  {}_mean lo hi", a);
  data += fmt::format("  (NaN: {})\n", text.missing);
  for (std::size_t g = 0; g < bars.groups.size(); ++g) {
    data += data_string(bars.groups[g]);
    for (const SuccessEstimate& e : bars.estimates[g]) {
      fmt::format_to(std::back_inserter(data), "  {} {} {}", data_number(e.mean), data_number(e.lo),
                     data_number(e.hi));
    }
    data += "\n";
  }
  const std::string data_file = gnuplot_quote(files.add_data(text.data_name, data));
  std::string styles;
  std::vector<std::string> clauses;
  for (std::size_t a = 0; a < bars.series.size(); ++a) {
    styles +=
        fmt::format("set linetype {} lc rgb '{}'  # {}\n", a + 1, series_colour(a), bars.series[a]);
    const std::size_t c = 2 + 3 * a;
    clauses.push_back(fmt::format("{} using {}:{}:{}{} lt {} title {}",
                                  a == 0 ? data_file : std::string("''"), c, c + 1, c + 2,
                                  a == 0 ? ":xtic(1)" : "", a + 1, gnuplot_quote(bars.series[a])));
  }
  std::string script = script_header(files, text.what, text.command, "the PNG and SVG");
  script += "set encoding utf8\nset grid ytics\nset key below horizontal\n";
  script += "set ylabel 'system success'\nset yrange [0:1.05]\nset xtics rotate by -20\n";
  script += fmt::format("set title {}\n", gnuplot_quote(text.title));
  script += "set style data histogram\nset style histogram errorbars gap 2 lw 1.5\n";
  script += "set style fill solid 0.85 border -1\nset boxwidth 0.9\n" + styles;
  script += png_and_svg(files, 1100, 560, plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
}

json read_report_file(const fs::path& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read {} '{}'", what, path.string()));
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: invalid JSON: {}", path.string(), e.what()));
  }
}

}  // namespace

void draw_suite_success(const fs::path& suite_json, const fs::path& out_png) {
  const json suite = read_report_file(suite_json, "suite report");
  const json& names = json_member(suite, suite_json, "(top level)", "algorithms");
  if (!names.is_array() || names.empty()) {
    report_error(suite_json, "algorithms", "expected a non-empty array of names");
  }
  GroupedSuccess bars;
  for (std::size_t a = 0; a < names.size(); ++a) {
    if (!names[a].is_string()) {
      report_error(suite_json, fmt::format("algorithms[{}]", a), "expected a string");
    }
    bars.series.push_back(names[a].get<std::string>());
  }
  const json& tasks = json_member(suite, suite_json, "(top level)", "tasks");
  if (!tasks.is_array() || tasks.empty()) {
    report_error(suite_json, "tasks", "expected a non-empty array");
  }
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const std::string key = fmt::format("tasks[{}]", t);
    const json& name = json_member(tasks[t], suite_json, key, "name");
    if (!name.is_string()) report_error(suite_json, key + ".name", "expected a string");
    const json& entries = json_member(tasks[t], suite_json, key, "algorithms");
    if (!entries.is_array()) report_error(suite_json, key + ".algorithms", "expected an array");
    bars.groups.push_back(name.get<std::string>());
    std::vector<SuccessEstimate>& row = bars.estimates.emplace_back();
    for (const std::string& a : bars.series) {
      SuccessEstimate e{std::nan(""), std::nan(""), std::nan("")};
      for (std::size_t k = 0; k < entries.size(); ++k) {
        const std::string entry_key = fmt::format("{}.algorithms[{}]", key, k);
        if (json_member(entries[k], suite_json, entry_key, "name") != a) continue;
        e = json_estimate(json_member(entries[k], suite_json, entry_key, "system_success"),
                          suite_json, entry_key + ".system_success");
      }
      row.push_back(e);
    }
  }
  draw_grouped_success(
      out_png, bars,
      {"suite", "task", "policy not run on the task", "system success per task and policy",
       "auvtrack suite", "System success per task: mean, whiskers 95% CI over seeds and episodes"});
}

void draw_sweep_success(const fs::path& sweep_json, const fs::path& out_png) {
  const json sweep = read_report_file(sweep_json, "sweep report");
  const json& tasks = json_member(sweep, sweep_json, "(top level)", "tasks");
  if (!tasks.is_array() || tasks.empty()) {
    report_error(sweep_json, "tasks", "expected a non-empty array of names");
  }
  GroupedSuccess bars;
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    if (!tasks[t].is_string()) {
      report_error(sweep_json, fmt::format("tasks[{}]", t), "expected a string");
    }
    bars.series.push_back(tasks[t].get<std::string>());
  }
  const json& ranking = json_member(sweep, sweep_json, "(top level)", "ranking");
  const json& points = json_member(sweep, sweep_json, "(top level)", "points");
  if (!ranking.is_array() || ranking.empty() || !points.is_array()) {
    report_error(sweep_json, "ranking", "expected a non-empty array of point ids");
  }
  for (std::size_t r = 0; r < std::min(ranking.size(), kSweepFigurePoints); ++r) {
    const auto point = std::find_if(points.begin(), points.end(), [&](const json& p) {
      return p.is_object() && p.contains("id") && p["id"] == ranking[r];
    });
    if (point == points.end()) {
      report_error(sweep_json, fmt::format("ranking[{}]", r), "names no point of \"points\"");
    }
    const std::string key = fmt::format("points[{}]", point - points.begin());
    const json& entries = json_member(*point, sweep_json, key, "tasks");
    if (!entries.is_array() || entries.size() != bars.series.size()) {
      report_error(sweep_json, key + ".tasks", "expected one entry per task");
    }
    bars.groups.push_back(ranking[r].get<std::string>());
    std::vector<SuccessEstimate>& row = bars.estimates.emplace_back();
    for (std::size_t t = 0; t < entries.size(); ++t) {
      const std::string entry_key = fmt::format("{}.tasks[{}]", key, t);
      row.push_back(json_estimate(json_member(entries[t], sweep_json, entry_key, "system_success"),
                                  sweep_json, entry_key + ".system_success"));
    }
  }
  draw_grouped_success(out_png, bars,
                       {"sweep", "point", "undefined", "system success of the best points per task",
                        "auvtrack sweep",
                        "System success of the points, best first: mean, whiskers 95% CI over "
                        "seeds and episodes"});
}

}  // namespace auvtrack::report
