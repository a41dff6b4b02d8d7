// The report of an experiment from its runs' files alone: report.json, report.md, time to
// success, the figures, and the context (command, date, machine) every report records.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/scenario.h"
#include "eval/experiment_plan.h"

namespace auvtrack {

// The date (UTC, minutes) and the machine in words (CPU model, cores, memory) reports record.
std::string report_date_now();
std::string machine_description();

// ---------------------------------------------------------------------------------------------
// Time to success: from the evaluations during training (train.eval_every > 0), when the
// evaluated mean per-AUV success first reached kTimeToSuccessThreshold.

// The success the time-to-success report waits for (the paper reports 0.83 for MASAC).
inline constexpr double kTimeToSuccessThreshold = 0.83;

struct TrainingEvaluationPoint {
  std::int64_t decisions = 0;
  double wall_s = 0.0;  // training wall time, evaluations excluded
  double mean_success = 0.0;
  double system_success = 0.0;
};
// The rows of RUN_DIR/evaluations.csv (columns decisions, wall_s, mean_success, system_success
// by name), or
// nothing when the run has no such file. Errors name the file and line.
std::optional<std::vector<TrainingEvaluationPoint>> read_training_evaluations(
    const std::filesystem::path& run_dir);
// The first point whose mean_success reaches `threshold`, or nothing.
std::optional<TrainingEvaluationPoint> first_success(
    const std::vector<TrainingEvaluationPoint>& points, double threshold);

// Median and range over runs of a time that some runs never reached (nothing = not reached).
// A run that did not reach it counts as later than any that did, so the median is "not
// reached" when half of the runs or more (the upper middle one) did not; the maximum is "not
// reached" when any run did not; the minimum when none did.
struct TimeSpread {
  int runs = 0;
  int reached = 0;
  std::optional<double> median, min, max;
};
TimeSpread time_spread(const std::vector<std::optional<double>>& times);
// {"runs", "reached", "median", "min", "max"}, null for "not reached".
nlohmann::json time_spread_json(const TimeSpread& spread);

// A learner's sample-efficiency curve from its seeds' evaluations during training: at every
// decision count that some seed was evaluated at, the mean over those seeds of mean per-AUV
// and system success with the 95% percentile-bootstrap CI over seeds:
// {"decisions": [..], "seeds": [seeds at each point], "mean_per_auv_success": {"mean": [..],
// "lo": [..], "hi": [..]}, "system_success": {..}}. Empty points arrays when no seed has any.
nlohmann::json sample_efficiency_json(
    const std::vector<std::vector<TrainingEvaluationPoint>>& seeds);

// The fields of a report that describe its making rather than its results.
struct ReportContext {
  std::string command;
  std::string date;
  std::string machine;
  std::string commit;  // build_commit() of the build that made the report
};
// The context of a report made now by this build, for `command`.
ReportContext report_context_now(std::string command);
// Puts "command", "date", "machine" and "commit" into a report's JSON.
void put_report_context(nlohmann::json& report, const ReportContext& context);
// The lines "- command: `...`", "- date:", "- machine:" and, where the report has it, "- commit:"
// that open every report.md, suite.md and sweep.md.
std::string report_context_markdown(const nlohmann::json& report);
// report.json from the runs' eval.csv, trained.json, metrics.csv and evaluations.csv: the plan,
// the context, "algorithms" (algorithm_report_json per algorithm of the plan, plus
// "time_to_success" {"threshold", "wall_s": time_spread_json, "decisions": ...} and
// "sample_efficiency" (sample_efficiency_json) when any of its runs has evaluations.csv; with
// best_actor_episodes, a "<learner>@best" entry after each learner from its runs' eval-best.csv),
// "policies" (reported_policies), "runs" (with "time_to_success" {"wall_s", "decisions"}, null when
// not reached, for a run with evaluations.csv), "scenario_name", "statistics" and
// "figure3_policy". Errors name the file at fault.
nlohmann::json experiment_report_json(const ExperimentPlan& plan, const std::filesystem::path& dir,
                                      const std::vector<ExperimentRun>& runs,
                                      const Scenario& scenario, const ReportContext& context);

// Fig. 3 shows the first learning algorithm of the plan (the first algorithm when none learns)
// from its seed with the best mean per-AUV success (the first such seed on a tie).
struct Figure3Choice {
  std::filesystem::path trajectory_csv;
  std::string label;  // "masac seed 2", "lgvf"
};
Figure3Choice choose_figure3_run(const nlohmann::json& report,
                                 const std::vector<ExperimentRun>& runs);

// report.md without its figures section.
std::string experiment_report_markdown(const nlohmann::json& report, const ExperimentPlan& plan);
// Draws Fig. 2–5 into DIR/figures (gnuplot), and fig6_success_time when a run has
// evaluations.csv, and returns report.md's section showing them.
std::string draw_experiment_figures(const std::filesystem::path& dir, const Scenario& scenario,
                                    const Figure3Choice& figure3, bool any_learning);
// The evaluated mean per-AUV success against training wall time of every run in DIR/runs with
// evaluations.csv (one line per run, a colour per algorithm) and the threshold line, as
// out_png and its SVG. Returns false, drawing nothing, when no run has evaluations.csv.
bool draw_success_time_figure(const std::filesystem::path& dir,
                              const std::filesystem::path& out_png);

}  // namespace auvtrack
