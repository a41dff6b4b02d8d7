// The suite's aggregate figures (docs/evidence.md): the performance profile of the normalised
// scores and the learners' sample-efficiency curves, one panel per measure or task.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "report/figures.h"
#include "report/gnuplot.h"

namespace auvtrack::report {

namespace fs = std::filesystem;

namespace {

const char* measure_title(const std::string& measure) {
  return measure == "system_success" ? "system success" : "mean per-AUV success";
}

// The colour index of every policy name, in order of first appearance, so that a policy has one
// colour in every panel.
std::size_t colour_of(std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  names.push_back(name);
  return names.size() - 1;
}

// A round tick step (1, 2 or 5 × 10^k) that puts at most about four ticks on [0, span].
double tick_step(double span) {
  if (!(span > 0.0)) return 1.0;
  const double rough = span / 4.0;
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * power >= rough) return m * power;
  }
  return 10.0 * power;
}

std::string colour_styles(const std::vector<std::string>& names) {
  std::string styles;
  for (std::size_t k = 0; k < names.size(); ++k) {
    styles +=
        fmt::format("set linetype {} lc rgb '{}' lw 2  # {}\n", k + 1, series_colour(k), names[k]);
  }
  return styles;
}

}  // namespace

void draw_performance_profile(const nlohmann::json& aggregates, const fs::path& out_png) {
  FigureFiles files(out_png, ".png");
  std::vector<std::string> names;
  std::string panels;
  int drawn = 0;
  for (const std::string measure : {"system_success", "mean_per_auv_success"}) {
    if (!aggregates.at("measures").contains(measure)) continue;
    const nlohmann::json& m = aggregates.at("measures").at(measure);
    const nlohmann::json& profile = m.at("performance_profile");
    if (!profile.is_object()) continue;
    const std::vector<double> thresholds = profile.at("thresholds").get<std::vector<double>>();
    std::string data;
    std::vector<std::string> clauses;
    const std::string file = files.name("." + measure + ".dat");
    std::size_t index = 0;
    for (const nlohmann::json& p : profile.at("policies")) {
      const std::string name = p.at("name").get<std::string>();
      fmt::format_to(std::back_inserter(data), "# {}: threshold  fraction  ci95_lo  ci95_hi\n",
                     name);
      for (std::size_t k = 0; k < thresholds.size(); ++k) {
        fmt::format_to(std::back_inserter(data), "{} {} {} {}\n", data_number(thresholds[k]),
                       data_number(p.at("fraction")[k].get<double>()),
                       data_number(p.at("lo")[k].get<double>()),
                       data_number(p.at("hi")[k].get<double>()));
      }
      data += "\n\n";
      const std::size_t lt = colour_of(names, name) + 1;
      clauses.push_back(fmt::format("{} index {} using 1:3:4 with filledcurves lt {} notitle",
                                    gnuplot_quote(file), index, lt));
      clauses.push_back(fmt::format("{} index {} using 1:2 with lines lt {} title {}",
                                    gnuplot_quote(file), index, lt, gnuplot_quote(name)));
      ++index;
    }
    files.add_data(measure, data);
    panels += fmt::format(
        "set title {}\nset xlabel {}\nset ylabel 'fraction of runs above'\nset yrange [0:1]\n",
        gnuplot_quote(fmt::format("{} ({} tasks)", measure_title(measure), m.at("tasks").size())),
        gnuplot_quote("normalised score τ (straight 0, mpc-oracle 1)"));
    panels += plot_command(clauses);
    ++drawn;
  }
  if (drawn == 0) {
    throw std::invalid_argument("draw_performance_profile: no measure has a normalised score");
  }
  std::string script =
      script_header(files, "the suite's performance profiles", "auvtrack suite", "the PNG and SVG");
  script += "set encoding utf8\nset grid\nset key below horizontal\n";
  script += "set style fill transparent solid 0.2 noborder\n" + colour_styles(names);
  script += png_and_svg_multiplot(
      files, 600 * drawn, 560, 1, drawn,
      "runs (tasks × seeds) scoring above τ; band: 95% stratified-bootstrap CI", panels);
  files.draw(script, {files.name(".png"), files.name(".svg")});
}

bool draw_sample_efficiency(const nlohmann::json& suite, const std::string& measure,
                            const fs::path& out_png) {
  FigureFiles files(out_png, ".png");
  std::vector<std::string> names;
  std::string panels;
  int drawn = 0;
  for (const nlohmann::json& task : suite.at("tasks")) {
    const std::string task_name = task.at("name").get<std::string>();
    std::string data;
    std::vector<std::string> clauses;
    const std::string file = files.name("." + task_name + ".dat");
    std::size_t index = 0;
    double last_decision = 0.0;
    for (const nlohmann::json& a : task.at("algorithms")) {
      if (!a.contains("sample_efficiency")) continue;
      const nlohmann::json& curve = a.at("sample_efficiency");
      if (curve.at("decisions").empty()) continue;
      const std::string name = a.at("name").get<std::string>();
      const nlohmann::json& values = curve.at(measure);
      last_decision =
          std::max(last_decision, curve.at("decisions").back().get<std::int64_t>() * 1.0);
      fmt::format_to(std::back_inserter(data),
                     "# {}: decisions  mean  ci95_lo  ci95_hi  seeds (over seeds)\n", name);
      for (std::size_t k = 0; k < curve.at("decisions").size(); ++k) {
        fmt::format_to(std::back_inserter(data), "{} {} {} {} {}\n",
                       curve.at("decisions")[k].get<std::int64_t>(),
                       data_number(values.at("mean")[k].get<double>()),
                       data_number(values.at("lo")[k].get<double>()),
                       data_number(values.at("hi")[k].get<double>()),
                       curve.at("seeds")[k].get<int>());
      }
      data += "\n\n";
      const std::size_t lt = colour_of(names, name) + 1;
      clauses.push_back(fmt::format("{} index {} using 1:3:4 with filledcurves lt {} notitle",
                                    gnuplot_quote(file), index, lt));
      clauses.push_back(
          fmt::format("{} index {} using 1:2 with linespoints lt {} pt 7 ps 0.5 title {}",
                      gnuplot_quote(file), index, lt, gnuplot_quote(name)));
      ++index;
    }
    if (clauses.empty()) continue;
    files.add_data(task_name, data);
    panels += fmt::format(
        "set title {}\nset xlabel 'training decisions'\nset ylabel {}\n"
        "set yrange [0:1]\nset xtics 0, {}\n",
        gnuplot_quote(task_name), gnuplot_quote(measure_title(measure)),
        data_number(tick_step(last_decision)));
    panels += plot_command(clauses);
    ++drawn;
  }
  if (drawn == 0) return false;
  const int columns = std::min(drawn, 4);
  const int rows = (drawn + columns - 1) / columns;
  std::string script = script_header(files, "the suite's sample-efficiency curves",
                                     "auvtrack suite", "the PNG and SVG");
  script += "set encoding utf8\nset grid\nset key below horizontal\nset format x '%.0s%c'\n";
  script += "set style fill transparent solid 0.2 noborder\n" + colour_styles(names);
  script += png_and_svg_multiplot(
      files, 420 * columns, 380 * rows, rows, columns,
      fmt::format("{} evaluated during training: mean over seeds, band 95% bootstrap CI over seeds",
                  measure_title(measure)),
      panels);
  files.draw(script, {files.name(".png"), files.name(".svg")});
  return true;
}

}  // namespace auvtrack::report
