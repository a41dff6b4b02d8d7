// The figures of the report (docs/figures.md), drawn by gnuplot: each writes F.png and F.svg
// (or F.gif) together with the script F.gp and its data files F.<part>.dat, so that
// `gnuplot F.gp` in that folder redraws them. Outputs appear only when gnuplot succeeded.
// Every function throws std::runtime_error (std::invalid_argument for bad arguments) with a
// message naming the file at fault; a missing gnuplot names the package to install.
#pragma once

#include <filesystem>
#include <istream>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config/scenario.h"
#include "core/vec2.h"

namespace auvtrack::report {

// ---------------------------------------------------------------------------------------------
// trajectories (the CSV of write_trajectory_rows, src/eval/evaluate.h)

struct TrajectoryPoint {
  int step = 0;  // decision index, 0 = after reset
  double time_s = 0.0;
  Vec2 position_m{};
  double heading_rad = 0.0;
};

// One episode: every vehicle has one point per decision 0..last, in order.
struct Trajectory {
  std::vector<TrajectoryPoint> target;
  std::vector<std::vector<TrajectoryPoint>> auvs;  // auvs[i] is vehicle "auv<i>"
  int last_step() const { return target.empty() ? 0 : target.back().step; }
};

// Reads `step,t,vehicle,x,y,heading` rows; errors name `source_name` and the line.
Trajectory parse_trajectory_csv(std::istream& in, std::string_view source_name);
Trajectory read_trajectory_csv(const std::filesystem::path& path);

// ---------------------------------------------------------------------------------------------
// Fig. 2: the current field

inline constexpr int kDefaultFieldGrid = 81;    // heatmap points per side
inline constexpr int kFieldArrowsPerSide = 20;  // direction arrows at cell centres

// Speed heatmap on a grid×grid lattice (edges included) at time t, direction arrows (length
// ∝ √(speed / max speed)), vortex centres at t, obstacles and the arena.
void draw_field_figure(const Scenario& scenario, double time_s, int grid,
                       const std::filesystem::path& out_png);

// ---------------------------------------------------------------------------------------------
// Fig. 3: trajectories

// Target (thick green) and AUV paths with start (open) and end (filled) markers over the speed
// field at the episode's last time, and the standoff circle r0 around the target's final
// position; the view extends r0 + 0.5 m beyond the arena (a target ends an episode by leaving
// it). The trajectory must have the scenario's number of AUVs.
void draw_trajectory_figure(const Scenario& scenario, const std::filesystem::path& trajectory_csv,
                            const std::filesystem::path& out_png);
void draw_trajectory_figure(const Scenario& scenario, const Trajectory& trajectory,
                            const std::filesystem::path& out_png);

// ---------------------------------------------------------------------------------------------
// Fig. 4: training curves

inline constexpr int kDefaultSmoothingWindow = 20;  // episodes
inline constexpr int kMaxCurvePoints = 1000;        // per algorithm, after smoothing

// Trailing moving average: out[k] = mean of the finite values among values[k-window+1 .. k]
// (fewer at the start), NaN when there is none.
std::vector<double> trailing_moving_average(std::span<const double> values, int window);

// One algorithm's curve: at each episode the mean over seeds of the smoothed metric and its
// 95% percentile-bootstrap CI over seeds (bootstrap_mean_ci, src/core/statistics.h).
struct CurveBand {
  std::string algorithm;
  std::vector<int> seeds;  // sorted
  std::vector<double> episode, mean, lo, hi;
  std::vector<int> count;  // seeds that reached the episode
};

// Reads DIR/runs/<algo>-seed<K>/metrics.csv, looks `metric` up by column name (runs whose csv
// lacks it are left out; none having it is an error listing the columns), smooths each seed
// and groups by algorithm (sorted by name). At most kMaxCurvePoints points per algorithm.
std::vector<CurveBand> training_curve_bands(const std::filesystem::path& reproduce_dir,
                                            const std::string& metric,
                                            int window = kDefaultSmoothingWindow);
void draw_training_curves(const std::filesystem::path& reproduce_dir, const std::string& metric,
                          const std::filesystem::path& out_png,
                          int window = kDefaultSmoothingWindow);

// ---------------------------------------------------------------------------------------------
// Fig. 5: success bars

struct SuccessEstimate {
  double mean = 0.0;  // NaN when the report has null
  double lo = 0.0;
  double hi = 0.0;
};

struct AlgorithmSuccess {
  std::string name;
  std::vector<SuccessEstimate> per_auv;
  SuccessEstimate system;
};

// report.json: {"algorithms": [{"name", "per_auv_success": [{"mean", "ci95": [lo, hi]}, ..],
// "system_success": {"mean", "ci95"}}, ..]}; per_auv_success may also have eval's form
// {"mean": [..], "ci95": [[lo, hi], ..]}. Errors name the file and the JSON key.
std::vector<AlgorithmSuccess> read_success_report(const std::filesystem::path& report_json);
// Grouped bars (groups: algorithms; bars: AUV 1..L and system) with 95% CI whiskers.
void draw_success_bars(const std::filesystem::path& report_json,
                       const std::filesystem::path& out_png);

// ---------------------------------------------------------------------------------------------
// suite: system success per task and policy

// suite.json (src/eval/suite.h): {"algorithms": [names], "tasks": [{"name", "algorithms":
// [{"name", "system_success": {"mean", "ci95"}}, ..]}, ..]}. Grouped bars (groups: tasks; bars:
// policies) with 95% CI whiskers. Errors name the file and the JSON key.
void draw_suite_success(const std::filesystem::path& suite_json,
                        const std::filesystem::path& out_png);

// The performance profiles of suite_aggregates_json (src/eval/aggregates.h): one panel per
// measure, the fraction of runs above each normalised score with its 95% band, a line per
// policy. Throws std::invalid_argument when no measure has a profile.
void draw_performance_profile(const nlohmann::json& aggregates,
                              const std::filesystem::path& out_png);
// The learners' sample-efficiency curves of a suite.json ("sample_efficiency" of each entry,
// eval/experiment_report.h) for `measure` ("mean_per_auv_success" or "system_success"): one
// panel per task that has any, a line per learner with its band over seeds. Returns false (and
// writes nothing) when no task has a curve.
bool draw_sample_efficiency(const nlohmann::json& suite, const std::string& measure,
                            const std::filesystem::path& out_png);

// The points a sweep figure shows: the best ones.
inline constexpr std::size_t kSweepFigurePoints = 20;
// sweep.json (src/eval/sweep.h): {"tasks": [names], "ranking": [point ids, best first],
// "points": [{"id", "tasks": [{"system_success": {"mean", "ci95"}}, ..]}, ..]}. Grouped bars
// (groups: the best kSweepFigurePoints points, best first; bars: tasks) with 95% CI whiskers.
// Errors name the file and the JSON key.
void draw_sweep_success(const std::filesystem::path& sweep_json,
                        const std::filesystem::path& out_png);

// ---------------------------------------------------------------------------------------------
// robustness: the matrix of src/eval/robustness.h

// Policies (rows) × shifts (columns) coloured by `drop_key` ("system_drop" or "per_auv_drop"),
// each cell labelled with the drop and its 95% CI; n/a where the policy cannot act.
void draw_robustness_heatmap(const nlohmann::json& matrix, const std::string& drop_key,
                             const std::string& title, const std::filesystem::path& out_png);

// The manoeuvre of src/eval/manoeuvre.h from its CSV (manoeuvre_csv): the yaw-rate step response
// (vehicle against the kinematic command) and the two paths.
void draw_manoeuvre_figures(const std::string& manoeuvre_csv, const std::string& title,
                            const std::filesystem::path& response_png,
                            const std::filesystem::path& path_png);

// ---------------------------------------------------------------------------------------------
// animated replay

inline constexpr int kMaxGifFrames = 200;

// Decisions per frame so that an episode of `last_step` decisions has at most kMaxGifFrames.
int default_frame_every(int last_step);

// An animated GIF (gnuplot's libgd `gif animate` terminal): the current as light direction
// arrows (per frame when vortices drift or diffuse), vortex centres, obstacles, the vehicles'
// trails and positions and the standoff circle around the target, one frame every
// `frame_every` decisions (0: default_frame_every) plus the last decision.
void render_episode_gif(const Scenario& scenario, const std::filesystem::path& trajectory_csv,
                        const std::filesystem::path& out_gif, int frame_every = 0);
void render_episode_gif(const Scenario& scenario, const Trajectory& trajectory,
                        const std::filesystem::path& out_gif, int frame_every = 0);

}  // namespace auvtrack::report
