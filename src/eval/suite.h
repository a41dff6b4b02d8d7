// `auvtrack suite`: every policy trained and evaluated on every task of a suite, with one
// training config for all tasks, resumable. Each task is a `reproduce` experiment of its own
// (src/eval/reproduce.h) in OUT/tasks/<task>/; their training runs are pooled into one job list
// (longest first) so that the job slots stay busy across tasks, and the report compares the
// tasks side by side.
//
// OUT/suite-plan.json       what was asked (a rerun must ask the same)
// OUT/tasks/<task>/         a reproduce directory: plan.json, scenario.toml, configs/, runs/,
//                           logs/, report.json and report.md of that task
// OUT/suite.json            every task's per-algorithm statistics (algorithm_report_json)
// OUT/suite.md              tasks × policies tables: system and mean per-AUV success with 95%
//                           CIs, collisions, formation error
// OUT/figures/suite_success.{png,svg}  system success per task and policy
// OUT/figures/performance_profile.{png,svg}  the aggregates' performance profiles
// OUT/figures/sample_efficiency.{png,svg}    the learners' mean per-AUV success evaluated
//                                            during training, one panel per task
//
// Every suite evaluates `straight` and `mpc-oracle`, the floor and the reference of the
// normalised scores (src/eval/aggregates.h), even when --algos leaves them out; suite.json
// has "aggregates" (suite_aggregates_json) and suite.md its tables.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/reproduce.h"

namespace auvtrack {

// The suite's tasks (scenario presets: the fixed instances), in report order.
const std::vector<std::string>& suite_task_names();
// The tasks `suite` runs without --tasks: the distribution version of each suite task
// (<task>-random, docs/distributions.md), in the same order. The fixed instances stay
// selectable by name.
const std::vector<std::string>& suite_default_task_names();

// One task: its name in the suite (a preset's name, or a file's stem) and the scenario
// argument it is loaded from (a preset name, or the file's absolute path).
struct SuiteTask {
  std::string name;
  std::string scenario;
};
// A comma-separated list of presets and TOML files, each at most once (empty: every suite
// task). Throws std::invalid_argument("--tasks: ...") naming an empty, repeated or badly named
// entry; the scenarios themselves are loaded (and refused) by run_suite.
std::vector<SuiteTask> parse_task_list(const std::string& list);
// Every task's scenario; throws std::invalid_argument("--tasks: task 'NAME': ...") for one that
// does not load.
std::vector<Scenario> load_task_scenarios(const std::vector<SuiteTask>& tasks);

// Evaluations during each learning run by default (the sample-efficiency curves' points).
inline constexpr int kSuiteTrainEvaluations = 10;

// What `auvtrack suite` was asked, as given on its command line.
struct SuiteRequest {
  std::string tasks;       // empty: suite_default_task_names()
  std::string algorithms;  // empty: every learner and every classical baseline
  int seeds = 3;
  std::string budget = "quick";  // or "full" (the paper's 500 episodes per run)
  int eval_episodes = 100;
  std::uint64_t eval_seed = 2026;
  std::string config = "tuned";  // the one training config of every task
  int jobs = 2;
  std::string out;
  bool plain_progress = false;
  bool figures = true;
  std::int64_t total_steps = 0;
  // ExperimentPlan::train_evaluations; -1: kSuiteTrainEvaluations where the budget counts
  // decisions (the sample-efficiency curves need them), else the config's own.
  int train_evaluations = -1;
  int best_actor_episodes = 0;   // ExperimentPlan::best_actor_episodes
  std::string export_marl_eval;  // non-empty: write marl_eval_json of the suite there  // overrides
                                 // the budget's run length when > 0
};
// "auvtrack suite --tasks ... --out DIR" as suite.json records it.
std::string suite_command_line(const SuiteRequest& request);
// The policies a suite runs: `requested` (parsed --algos), then the normalisation's floor and
// reference where it lacks them.
std::vector<std::string> suite_algorithms(std::vector<std::string> requested);
// The plan of one task's experiment under the request (algorithms already parsed).
ExperimentPlan suite_task_plan(const SuiteRequest& request, const SuiteTask& task,
                               const std::vector<std::string>& algorithms);

// suite.md from suite.json: one table per measure, tasks as rows, policies as columns, the
// best mean of each row in bold.
std::string suite_report_markdown(const nlohmann::json& suite);

struct SuiteOutcome {
  bool finished = false;  // false: interrupted, a rerun resumes
  std::string summary;    // the system-success table of suite.md
};
// The whole suite: refuses whatever can be refused (tasks, algorithms, config, gnuplot, an OUT
// that another plan or process holds) before any work, then trains, evaluates and writes the
// reports and the figure.
SuiteOutcome run_suite(const SuiteRequest& request, const ExperimentHooks& hooks);

}  // namespace auvtrack
