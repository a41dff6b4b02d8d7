// Figs. 2 and 3 and the animated replay: the scene (field, vortices, obstacles, arena) and
// the trajectories of one episode.
#include "report/figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "core/csv.h"
#include "report/gnuplot.h"
#include "sim/current_field.h"

namespace auvtrack::report {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kTrajectoryHeader = "step,t,vehicle,x,y,heading";
constexpr int kBackgroundGrid = 61;  // heatmap points per side behind the trajectories
constexpr int kMaxAuvIndex = 9999;

// Light, so that the paths stay readable over it.
constexpr std::string_view kBackgroundPalette = "set palette defined (0 '#ffffff', 1 '#9ecae1')";
constexpr std::string_view kFieldPalette =
    "set palette defined (0 '#ffffe5', 0.25 '#fee391', 0.5 '#fec44f', 0.75 '#fe9929', "
    "1 '#cc4c02')";

// ---------------------------------------------------------------------------------------------
// the scene

// Speed on grid×grid points, edges included, as gnuplot image data (x y speed; a blank line
// after each row). Raises max_speed to the largest speed seen.
std::string speed_grid_block(const CurrentField::Snapshot& snapshot, double half_width, int grid,
                             double& max_speed) {
  std::string out;
  for (int row = 0; row < grid; ++row) {
    const double y = -half_width + 2.0 * half_width * row / (grid - 1);
    for (int col = 0; col < grid; ++col) {
      const double x = -half_width + 2.0 * half_width * col / (grid - 1);
      const double speed = norm(snapshot.velocity({x, y}));
      max_speed = std::max(max_speed, speed);
      fmt::format_to(std::back_inserter(out), "{} {} {}\n", data_number(x), data_number(y),
                     data_number(speed));
    }
    out += '\n';
  }
  return out;
}

// Vortex centres and core radii at time t (docs/model.md §1: drift and viscous growth).
std::string vortex_block(const CurrentConfig& current, double time_s) {
  std::string out;
  for (const Vortex& v : current.vortices) {
    const Vec2 centre = v.centre_m + time_s * v.drift_mps;
    const double core =
        std::sqrt(v.core_radius_m * v.core_radius_m + 4.0 * v.viscosity_m2ps * time_s);
    fmt::format_to(std::back_inserter(out), "{} {} {} {}\n", data_number(centre.x),
                   data_number(centre.y), data_number(core), data_number(v.strength_m2ps));
  }
  return out;
}

// Axes (the arena plus `margin` on each side), arena outline, colour bar (when `palette` is
// given) and title shared by the three scene figures.
std::string scene_setup(const Scenario& scenario, const std::string& title, double margin,
                        std::string_view palette, double max_speed) {
  const double h = scenario.arena_half_width_m;
  std::string out;
  out += "set encoding utf8\n";
  out += "set size ratio -1\n";
  out += fmt::format("set xrange [{0}:{1}]\nset yrange [{0}:{1}]\n", data_number(-h - margin),
                     data_number(h + margin));
  out += "set xlabel 'x [m]'\nset ylabel 'y [m]'\n";
  if (!palette.empty()) {
    out += "set cblabel 'current speed [m/s]'\n";
    out += fmt::format("set cbrange [0:{}]\n", data_number(max_speed > 0.0 ? max_speed : 1.0));
    out += std::string(palette) + "\n";
  }
  out += fmt::format(
      "set object 1 rectangle from {0},{0} to {1},{1} front fillstyle empty border lc rgb "
      "'black' lw 1.5  # the arena\n",
      data_number(-h), data_number(h));
  out += "set key below horizontal\n";
  out += "set title " + gnuplot_quote(title) + "\n";
  return out;
}

// Direction arrows at kFieldArrowsPerSide² cell centres (x y dx dy speed); the length grows
// with √(speed / max speed), so slow regions still show their direction (the heatmap gives
// the magnitude). Empty when there is no current.
std::string arrow_block(const CurrentField::Snapshot& snapshot, double half_width) {
  const double spacing = 2.0 * half_width / kFieldArrowsPerSide;
  std::vector<std::pair<Vec2, Vec2>> arrows;
  double max_speed = 0.0;
  for (int row = 0; row < kFieldArrowsPerSide; ++row) {
    for (int col = 0; col < kFieldArrowsPerSide; ++col) {
      const Vec2 p{-half_width + (col + 0.5) * spacing, -half_width + (row + 0.5) * spacing};
      const Vec2 u = snapshot.velocity(p);
      max_speed = std::max(max_speed, norm(u));
      arrows.emplace_back(p, u);
    }
  }
  std::string out;
  for (const auto& [p, u] : arrows) {
    const double speed = norm(u);
    if (speed <= 1e-12 * max_speed || max_speed == 0.0) continue;
    const double length = 0.8 * spacing * std::sqrt(speed / max_speed);
    fmt::format_to(std::back_inserter(out), "{} {} {} {} {}\n", data_number(p.x), data_number(p.y),
                   data_number(length * u.x / speed), data_number(length * u.y / speed),
                   data_number(speed));
  }
  return out;
}

constexpr std::string_view kArrowsHeader = "# x [m]  y [m]  dx [m]  dy [m]  speed [m/s]\n";

// Room around the arena for the standoff circle of a target that has just left it.
double view_margin(const Scenario& scenario) { return scenario.reward.standoff_radius_m + 0.5; }

// Obstacles as filled circles (data F.obstacles.dat), when there are any: where they are at
// `times` [s], one block per time (a replay's frames: `frame_index` selects the block), or one
// block at their fixed places when none moves.
void add_obstacles(FigureFiles& files, const Scenario& scenario, const std::vector<double>& times,
                   const std::string& frame_index, std::vector<std::string>& clauses) {
  if (scenario.obstacles.empty()) return;
  const bool moving = std::any_of(
      scenario.obstacles.begin(), scenario.obstacles.end(),
      [](const Obstacle& o) { return o.velocity_mps.x != 0.0 || o.velocity_mps.y != 0.0; });
  std::string data = "# x [m]  y [m]  radius [m]\n";
  const auto rows = [&](double time_s) {
    for (const Obstacle& o : scenario.obstacles) {
      const Vec2 centre = o.centre_at(time_s);
      fmt::format_to(std::back_inserter(data), "{} {} {}\n", data_number(centre.x),
                     data_number(centre.y), data_number(o.radius_m));
    }
  };
  std::string index;
  if (!moving) {
    rows(0.0);
  } else {
    for (double t : times) {
      rows(t);
      data += "\n\n";
    }
    if (times.size() > 1) index = frame_index;
  }
  clauses.push_back(gnuplot_quote(files.add_data("obstacles", data)) + index +
                    " using 1:2:3 with circles lc rgb '#636363' fillstyle solid 0.7 border lc "
                    "rgb 'black' title 'obstacle'");
}

// Vortex centres (data F.vortices.dat: `blocks`, one per frame of a replay), when there are any.
void add_vortices(FigureFiles& files, const Scenario& scenario, const std::string& blocks,
                  std::string_view index, std::vector<std::string>& clauses) {
  if (scenario.current.vortices.empty()) return;
  const std::string name =
      files.add_data("vortices", "# x [m]  y [m]  core radius [m]  strength [m²/s]\n" + blocks);
  clauses.push_back(gnuplot_quote(name) + std::string(index) +
                    " using 1:2 with points pt 2 ps 2 lw 2 lc rgb '#08306b' title "
                    "'vortex centre'");
}

// ---------------------------------------------------------------------------------------------
// trajectories

void check_matches(const Scenario& scenario, const Trajectory& trajectory) {
  if (trajectory.target.empty()) throw std::invalid_argument("the trajectory is empty");
  if (static_cast<int>(trajectory.auvs.size()) != scenario.num_auvs()) {
    throw std::invalid_argument(fmt::format("the trajectory has {} AUVs but scenario '{}' has {}",
                                            trajectory.auvs.size(), scenario.name,
                                            scenario.num_auvs()));
  }
  for (std::size_t i = 0; i < trajectory.auvs.size(); ++i) {
    if (trajectory.auvs[i].size() != trajectory.target.size()) {
      throw std::invalid_argument(
          fmt::format("the trajectory has {} points of auv{} but {} of "
                      "the target",
                      trajectory.auvs[i].size(), i, trajectory.target.size()));
    }
  }
}

const char* auv_colour(std::size_t i) {
  static constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#9467bd", "#ff7f0e",
                                             "#8c564b", "#e377c2", "#17becf", "#7f7f7f"};
  return kColours[i % std::size(kColours)];
}

// Line type 1 is the target, 2.. the AUVs: restyle the paths here.
std::string vehicle_linetypes(const Trajectory& trajectory) {
  std::string out = "set linetype 1 lc rgb '#2ca02c' lw 3 pt 7  # target\n";
  for (std::size_t i = 0; i < trajectory.auvs.size(); ++i) {
    out += fmt::format("set linetype {} lc rgb '{}' lw 1.5 pt 7  # AUV {}\n", i + 2, auv_colour(i),
                       i + 1);
  }
  return out;
}

// Blocks (gnuplot `index`) 0 = target, i + 1 = AUV i: t x y heading per decision.
std::string paths_data(const Trajectory& trajectory) {
  std::string out;
  auto block = [&out](std::string_view name, const std::vector<TrajectoryPoint>& points) {
    fmt::format_to(std::back_inserter(out), "# {}: t [s]  x [m]  y [m]  heading [rad]\n", name);
    for (const TrajectoryPoint& p : points) {
      fmt::format_to(std::back_inserter(out), "{} {} {} {}\n", data_number(p.time_s),
                     data_number(p.position_m.x), data_number(p.position_m.y),
                     data_number(p.heading_rad));
    }
    out += "\n\n";
  };
  block("target", trajectory.target);
  for (std::size_t i = 0; i < trajectory.auvs.size(); ++i) {
    block(fmt::format("auv{}", i), trajectory.auvs[i]);
  }
  return out;
}

// A number that gnuplot reads as a real, not an integer (integer arithmetic truncates).
std::string real_literal(double value) {
  std::string out = data_number(value);
  if (out.find_first_of(".eN") == std::string::npos) out += ".0";
  return out;
}

// `text` inside a printf format: '%' doubled.
std::string printf_literal(std::string_view text) {
  std::string out;
  for (char c : text) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

std::string vehicle_name(std::size_t index) {
  return index == 0 ? std::string("target") : fmt::format("AUV {}", index);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// trajectory CSV

Trajectory parse_trajectory_csv(std::istream& in, std::string_view source_name) {
  int line_number = 0;
  auto fail = [&](const std::string& message) {
    return std::runtime_error(fmt::format("{}:{}: {}", source_name, line_number, message));
  };
  std::string line;
  if (!std::getline(in, line)) {
    throw std::runtime_error(
        fmt::format("{}: empty file (expected the header {})", source_name, kTrajectoryHeader));
  }
  ++line_number;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kTrajectoryHeader) {
    throw fail(fmt::format("expected the header '{}' (got '{}')", kTrajectoryHeader, line));
  }
  Trajectory trajectory;
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string_view> fields = split_csv_line(line);
    if (fields.size() == 1 && fields[0].empty()) continue;
    if (fields.size() != 6) {
      throw fail(fmt::format("expected 6 comma-separated fields (got {})", fields.size()));
    }
    double numbers[5];
    constexpr int kColumns[5] = {0, 1, 3, 4, 5};
    constexpr const char* kNames[5] = {"step", "t", "x", "y", "heading"};
    for (int k = 0; k < 5; ++k) {
      const std::optional<double> value = parse_number(fields[kColumns[k]]);
      if (!value || !std::isfinite(*value)) {
        throw fail(
            fmt::format("{}: expected a finite number (got '{}')", kNames[k], fields[kColumns[k]]));
      }
      numbers[k] = *value;
    }
    const std::string_view vehicle = fields[2];
    std::vector<TrajectoryPoint>* points = nullptr;
    if (vehicle == "target") {
      points = &trajectory.target;
    } else {
      const std::optional<double> index =
          vehicle.starts_with("auv") ? parse_number(vehicle.substr(3)) : std::nullopt;
      if (!index || *index < 0 || *index > kMaxAuvIndex || *index != std::floor(*index)) {
        throw fail(fmt::format("vehicle must be target or auv<i> (got '{}')", vehicle));
      }
      const auto i = static_cast<std::size_t>(*index);
      if (trajectory.auvs.size() <= i) trajectory.auvs.resize(i + 1);
      points = &trajectory.auvs[i];
    }
    const auto expected = static_cast<double>(points->size());
    if (numbers[0] != expected) {
      throw fail(fmt::format("{}: expected step {} (every decision from 0, in order; got {})",
                             vehicle, expected, fields[0]));
    }
    points->push_back(
        {static_cast<int>(numbers[0]), numbers[1], {numbers[2], numbers[3]}, numbers[4]});
  }
  if (trajectory.target.empty()) {
    throw std::runtime_error(fmt::format("{}: no target rows", source_name));
  }
  for (std::size_t i = 0; i < trajectory.auvs.size(); ++i) {
    if (trajectory.auvs[i].size() != trajectory.target.size()) {
      throw std::runtime_error(fmt::format("{}: auv{} has {} rows but the target has {}",
                                           source_name, i, trajectory.auvs[i].size(),
                                           trajectory.target.size()));
    }
  }
  return trajectory;
}

Trajectory read_trajectory_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read trajectory '{}'", path.string()));
  return parse_trajectory_csv(in, path.string());
}

// ---------------------------------------------------------------------------------------------
// Fig. 2

void draw_field_figure(const Scenario& scenario, double time_s, int grid, const fs::path& out_png) {
  if (grid < 2) throw std::invalid_argument(fmt::format("grid must be >= 2 (got {})", grid));
  if (!std::isfinite(time_s) || time_s < 0.0) {
    throw std::invalid_argument(fmt::format("time must be finite and >= 0 (got {})", time_s));
  }
  FigureFiles files(out_png, ".png");
  const CurrentField field(scenario);
  const CurrentField::Snapshot snapshot = field.at(time_s);
  const double h = scenario.arena_half_width_m;

  double max_speed = 0.0;
  const std::string grid_data = fmt::format(
                                    "# current speed of scenario '{}' at t = {} s on {}x{} points\n"
                                    "# x [m]  y [m]  speed [m/s]\n",
                                    scenario.name, time_s, grid, grid) +
                                speed_grid_block(snapshot, h, grid, max_speed);
  std::vector<std::string> clauses = {gnuplot_quote(files.add_data("field", grid_data)) +
                                      " using 1:2:3 with image notitle"};

  const std::string arrows = arrow_block(snapshot, h);
  if (!arrows.empty()) {
    clauses.push_back(gnuplot_quote(files.add_data("arrows", std::string(kArrowsHeader) + arrows)) +
                      " using 1:2:3:4 with vectors head filled size screen 0.008,25 lc rgb "
                      "'#252525' notitle");
  }
  add_obstacles(files, scenario, {time_s}, "", clauses);
  add_vortices(files, scenario, vortex_block(scenario.current, time_s), "", clauses);
  const std::string title =
      fmt::format("Ocean current of scenario '{}' at t = {} s (max {:.3g} m/s)", scenario.name,
                  time_s, max_speed);
  const std::string script =
      script_header(files, "Fig. 2: the current field", "auvtrack plot field", "the PNG and SVG") +
      scene_setup(scenario, title, 0.0, kFieldPalette, max_speed) +
      png_and_svg(files, 820, 800, plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
}

// ---------------------------------------------------------------------------------------------
// Fig. 3

void draw_trajectory_figure(const Scenario& scenario, const fs::path& trajectory_csv,
                            const fs::path& out_png) {
  draw_trajectory_figure(scenario, read_trajectory_csv(trajectory_csv), out_png);
}

void draw_trajectory_figure(const Scenario& scenario, const Trajectory& trajectory,
                            const fs::path& out_png) {
  check_matches(scenario, trajectory);
  FigureFiles files(out_png, ".png");
  const double end_time = trajectory.target.back().time_s;
  const CurrentField::Snapshot snapshot = CurrentField(scenario).at(end_time);
  double max_speed = 0.0;
  std::vector<std::string> clauses = {
      gnuplot_quote(files.add_data(
          "field",
          fmt::format("# current speed at t = {} s (the episode's end)\n# x [m]  y [m]  speed "
                      "[m/s]\n",
                      end_time) +
              speed_grid_block(snapshot, scenario.arena_half_width_m, kBackgroundGrid,
                               max_speed))) +
      " using 1:2:3 with image notitle"};
  add_obstacles(files, scenario, {end_time}, "", clauses);
  add_vortices(files, scenario, vortex_block(scenario.current, end_time), "", clauses);

  const std::string paths = gnuplot_quote(files.add_data("paths", paths_data(trajectory)));
  const std::size_t vehicles = trajectory.auvs.size() + 1;
  for (std::size_t v = 0; v < vehicles; ++v) {
    clauses.push_back(fmt::format("{} index {} using 2:3 with lines lt {} title '{}'", paths, v,
                                  v + 1, vehicle_name(v)));
  }
  std::string markers = "# vehicle  x_start [m]  y_start [m]  x_end [m]  y_end [m]\n";
  auto marker_row = [&markers](std::string_view name, const std::vector<TrajectoryPoint>& p) {
    fmt::format_to(std::back_inserter(markers), "{} {} {} {} {}\n", name,
                   data_number(p.front().position_m.x), data_number(p.front().position_m.y),
                   data_number(p.back().position_m.x), data_number(p.back().position_m.y));
  };
  marker_row("target", trajectory.target);
  for (std::size_t i = 0; i < trajectory.auvs.size(); ++i) {
    marker_row(fmt::format("auv{}", i), trajectory.auvs[i]);
  }
  const Vec2 target_end = trajectory.target.back().position_m;
  const double r0 = scenario.reward.standoff_radius_m;
  clauses.push_back(
      gnuplot_quote(files.add_data(
          "standoff",
          fmt::format("# target's final position x [m]  y [m]  r0 [m]\n{} {} {}\n",
                      data_number(target_end.x), data_number(target_end.y), data_number(r0)))) +
      fmt::format(" using 1:2:3 with circles fillstyle empty border lc rgb '#2ca02c' dt 2 lw 2 "
                  "title 'standoff circle r0 = {} m'",
                  r0));
  const std::string marker_file = gnuplot_quote(files.add_data("markers", markers));
  clauses.push_back(marker_file +
                    " using 2:3 with points pt 6 ps 1.4 lw 1.5 lc rgb 'black' title 'start'");
  clauses.push_back(marker_file + " using 4:5 with points pt 7 ps 1.2 lc rgb 'black' title 'end'");

  const std::string title = fmt::format("Scenario '{}': one episode, {} decisions ({} s)",
                                        scenario.name, trajectory.last_step(), end_time);
  const std::string script =
      script_header(files, "Fig. 3: target and AUV trajectories over the current field",
                    "auvtrack plot trajectory", "the PNG and SVG") +
      scene_setup(scenario, title, view_margin(scenario), kBackgroundPalette, max_speed) +
      vehicle_linetypes(trajectory) + png_and_svg(files, 820, 860, plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
}

// ---------------------------------------------------------------------------------------------
// animated replay

int default_frame_every(int last_step) {
  if (last_step <= 0) return 1;
  return (last_step + kMaxGifFrames - 2) / (kMaxGifFrames - 1);
}

void render_episode_gif(const Scenario& scenario, const fs::path& trajectory_csv,
                        const fs::path& out_gif, int frame_every) {
  render_episode_gif(scenario, read_trajectory_csv(trajectory_csv), out_gif, frame_every);
}

void render_episode_gif(const Scenario& scenario, const Trajectory& trajectory,
                        const fs::path& out_gif, int frame_every) {
  check_matches(scenario, trajectory);
  if (frame_every < 0) {
    throw std::invalid_argument(
        fmt::format("frame_every must be >= 0 (0: automatic; got {})", frame_every));
  }
  FigureFiles files(out_gif, ".gif");
  const int last = trajectory.last_step();
  const int every = frame_every == 0 ? default_frame_every(last) : frame_every;
  const int frames = (last + every - 1) / every + 1;  // 0, every, 2·every, ... and the last
  auto frame_step = [&](int k) { return std::min(k * every, last); };

  // The field as light direction arrows (a heatmap makes every frame several times larger):
  // drawn once for a steady field, per frame for drifting or diffusing vortices.
  const CurrentField field(scenario);
  const bool steady = field.is_steady();
  std::string arrow_blocks = std::string(kArrowsHeader);
  std::string vortex_blocks;
  bool any_arrow = false;
  for (int k = 0; k < (steady ? 1 : frames); ++k) {
    const double t = steady ? 0.0 : trajectory.target[frame_step(k)].time_s;
    const std::string arrows = arrow_block(field.at(t), scenario.arena_half_width_m);
    any_arrow = any_arrow || !arrows.empty();
    arrow_blocks += arrows + "\n\n";
    vortex_blocks += vortex_block(scenario.current, t) + "\n\n";
  }
  const std::string frame_index = steady ? " index 0" : " index k";
  std::vector<std::string> clauses;
  if (any_arrow) {
    clauses.push_back(gnuplot_quote(files.add_data("arrows", arrow_blocks)) + frame_index +
                      " using 1:2:3:4 with vectors head filled size screen 0.004,30 lc rgb "
                      "'#b8b8b8' notitle");
  }
  std::vector<double> frame_times(frames);
  for (int k = 0; k < frames; ++k) frame_times[k] = trajectory.target[frame_step(k)].time_s;
  add_obstacles(files, scenario, frame_times, " index k", clauses);
  add_vortices(files, scenario, vortex_blocks, frame_index, clauses);

  const std::string paths = gnuplot_quote(files.add_data("paths", paths_data(trajectory)));
  std::string frame_rows =
      "# frame  step  t [s]  then x [m] y [m] of the target, auv0, auv1, ...\n";
  const std::size_t vehicles = trajectory.auvs.size() + 1;
  for (int k = 0; k < frames; ++k) {
    const int s = frame_step(k);
    fmt::format_to(std::back_inserter(frame_rows), "{} {} {}", k, s,
                   data_number(trajectory.target[s].time_s));
    for (std::size_t v = 0; v < vehicles; ++v) {
      const Vec2 p = (v == 0 ? trajectory.target : trajectory.auvs[v - 1])[s].position_m;
      fmt::format_to(std::back_inserter(frame_rows), " {} {}", data_number(p.x), data_number(p.y));
    }
    frame_rows += "\n";
  }
  const std::string frame_file = gnuplot_quote(files.add_data("frames", frame_rows));
  clauses.push_back(frame_file +
                    " every ::k::k using 4:5:(r0) with circles fillstyle empty border lc rgb "
                    "'#2ca02c' dt 2 lw 2 notitle");
  for (std::size_t v = 0; v < vehicles; ++v) {
    clauses.push_back(fmt::format(
        "{} index {} every ::0::decision using 2:3 with lines lt {} notitle", paths, v, v + 1));
    clauses.push_back(fmt::format("{} every ::k::k using {}:{} with points lt {} ps 1.5 notitle",
                                  frame_file, 4 + 2 * v, 5 + 2 * v, v + 1));
  }

  std::string script =
      script_header(files, "Animated replay of one episode", "auvtrack render", "the GIF");
  script += fmt::format(
      "set terminal gif animate delay 6 loop 0 optimize size 640,680 noenhanced\n"
      "set output {}\n",
      gnuplot_quote(files.name(".gif")));
  script += scene_setup(scenario, "", view_margin(scenario), "", 0.0);
  script += "unset key\n" + vehicle_linetypes(trajectory);
  script += fmt::format(
      "frames = {}  # one every frame_every decisions, and the last\n"
      "frame_every = {}\nlast = {}\nr0 = {}  # standoff radius [m]\n"
      "do for [k=0:frames-1] {{\n"
      "  decision = k*frame_every < last ? k*frame_every : last\n"
      "  set title sprintf({}, decision, decision*{})\n",
      frames, every, last, data_number(scenario.reward.standoff_radius_m),
      gnuplot_quote(fmt::format("{}: decision %d, t = %.0f s", printf_literal(scenario.name))),
      real_literal(scenario.decision_dt_s()));
  std::string plot = plot_command(clauses);
  std::string indented;
  for (char c : plot) {
    indented += c;
    if (c == '\n') indented += "  ";
  }
  script += "  " + indented.substr(0, indented.size() - 2) + "}\nunset output\n";
  files.draw(script, {files.name(".gif")});
}

}  // namespace auvtrack::report
