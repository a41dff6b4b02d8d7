// `auvtrack reproduce` as library calls: the paper's whole experiment, resumable. A plan
// (algorithms × training seeds, a budget, the evaluation episodes) becomes a list of runs;
// every learning run is trained in its own `auvtrack train` child process (LibTorch keeps
// global state; a process per run keeps runs independent and resumable), every run's policy
// is evaluated on the same evaluation episodes, and the report is built from the per-episode
// files alone. Planning, running and reporting are separate steps so that other launchers
// (many scenarios, several machines) can plan their own lists and run them the same way.
//
// DIR/plan.json            what was asked (a rerun must ask the same)
// DIR/scenario.toml        the resolved scenario every run trains and is evaluated on
// DIR/configs/<algo>.toml  the resolved training config of each algorithm
// DIR/runs/<algo>-seed<K>/ the run directories (config.toml, metrics.csv, checkpoints,
//                          policy.pt; evaluations.csv when the config evaluates during
//                          training), plus trained.json once training finished,
//                          eval.csv (per-episode metrics), trajectory.csv (episode 0) and
//                          replays/ (the first, median and worst episodes)
// DIR/runs/lgvf/           eval.csv, trajectory.csv and replays/ of the guidance-law baseline
// DIR/logs/<run>.log       each training process's output
// DIR/figures/             Fig. 2–5 (PNG, SVG, the gnuplot scripts and their data), and the
//                          evaluated success against wall time when runs evaluated during
//                          training
// DIR/report.html          the self-contained HTML report (report/html_report.h)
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
#include "config/train_config.h"
#include "eval/evaluate.h"
#include "eval/job_launcher.h"

namespace auvtrack {

// The classical controllers an experiment can evaluate beside the learners (built-in
// policies, control/policy.h), best known first.
const std::vector<std::string>& classical_baseline_names();
// Training episodes of a run under the paper budget (N of Table I).
inline constexpr int kPaperEpisodes = 500;
// Policies evaluated at a time (each on its own thread; results do not depend on it).
inline constexpr int kEvaluationThreads = 2;

// What --algos lists by default: the learners (kAlgorithmNames), then the classical baselines.
std::vector<std::string> experiment_algorithm_names();

// The guidance-observation ablation: "<learner>-no-guidance" (e.g. "masac-no-guidance") trains
// that learner with the experiment's config but guidance_observation = "off", so that the
// learner's dependence on the classical field's output shows in the same report.
inline constexpr std::string_view kWithoutGuidanceSuffix = "-no-guidance";
// A learning policy of an experiment: the algorithm, and whether it is the ablation variant.
struct ExperimentLearner {
  Algorithm algorithm = Algorithm::kMasac;
  bool without_guidance = false;
};
// The learner a policy name stands for; nullopt for a classical baseline or an unknown name.
std::optional<ExperimentLearner> experiment_learner(std::string_view name);
bool is_learning_algorithm(std::string_view name);
// A comma-separated list of experiment_algorithm_names() and learners' "-no-guidance" variants,
// each at most once; throws std::invalid_argument("--algos: ...") naming an empty, unknown or
// repeated entry.
std::vector<std::string> parse_algorithm_list(const std::string& list);
// --algos's help: the names and the variant.
std::string algorithm_list_help();

// The quick budget: env decisions per training run. MASAC gets what fits the 15-minute goal
// (200k decisions with the agent-centred critic, whose updates cost twice the joint one's;
// docs/reproduce.md has the measured times); MADDPG, which does not converge anyway, 60k;
// MAPPO, whose updates are cheap, 200k.
std::int64_t quick_budget_steps(Algorithm algorithm);

struct ExperimentPlan {
  std::string scenario;  // a preset name, or the absolute path of a scenario file
  std::vector<std::string> algorithms;
  int seeds = 5;                 // training seeds 1..seeds per learning algorithm
  std::string budget = "quick";  // or "paper"
  int eval_episodes = 100;
  std::uint64_t eval_seed = 2026;
  std::string config = "tuned";
  std::int64_t total_steps = 0;  // overrides the budget's length when > 0

  // Env decisions (quick, or an override) or episodes (paper) a run of `algorithm` trains for.
  double run_length(const std::string& algorithm) const;
  bool counts_steps() const { return total_steps > 0 || budget == "quick"; }
  bool any_learning() const;
  nlohmann::json to_json() const;
};

// The preset name as given, a file argument (config_detail::looks_like_path) made absolute,
// so that a rerun from another folder asks the same.
std::string resolved_scenario_argument(const std::string& argument);

// Writes DIR/plan.json (creating DIR, which must be absent or empty), or checks that the one
// there asks the same: throws std::invalid_argument naming the first differing key, or a
// DIR that holds other files, and std::runtime_error for a plan.json that is not JSON.
void check_or_write_plan(const std::filesystem::path& dir, const ExperimentPlan& plan);
// The same for any plan object written as DIR/<file_name>; `what` names the command in
// messages ("reproduce", "suite").
void check_or_write_plan_json(const std::filesystem::path& dir, const std::string& file_name,
                              const nlohmann::json& wanted, const std::string& what);

// The date (UTC, minutes) and the machine (CPU, cores, memory, kernel) reports record.
std::string report_date_now();
std::string machine_description();

// One policy of the experiment: a training run of a learner, or the baseline.
struct ExperimentRun {
  std::string algorithm;
  std::uint64_t seed = 0;     // training seed; 0 for the baseline
  std::string name;           // "masac-seed1", "lgvf"
  std::filesystem::path dir;  // DIR/runs/<name>
  bool learns() const { return is_learning_algorithm(algorithm); }
};

// Every run of the plan in report order: the plan's algorithms in turn, seeds 1..N of each
// learner, the baseline's one run.
std::vector<ExperimentRun> plan_runs(const ExperimentPlan& plan, const std::filesystem::path& dir);
// The learning runs without DIR/runs/<name>/trained.json, in plan order.
std::vector<ExperimentRun> runs_to_train(const std::vector<ExperimentRun>& runs);
// The runs without eval.csv, in plan order.
std::vector<ExperimentRun> runs_to_evaluate(const std::vector<ExperimentRun>& runs);

// The config every run of `algorithm` trains with: `base` with the algorithm, one thread
// (runs share the machine) and the plan's length.
TrainConfig run_train_config(const ExperimentPlan& plan, const TrainConfig& base,
                             Algorithm algorithm);
// The same for a policy name of the plan: the "-no-guidance" variant also turns the guidance
// observation off. Throws std::invalid_argument for a name that does not train.
TrainConfig run_train_config(const ExperimentPlan& plan, const TrainConfig& base,
                             const std::string& policy);
// Writes DIR/scenario.toml and DIR/configs/<algo>.toml for every learner of the plan.
void write_experiment_inputs(const std::filesystem::path& dir, const ExperimentPlan& plan,
                             const Scenario& scenario, const TrainConfig& base);
// The arguments after the executable that train `run`: a resume when it has a checkpoint,
// else a new run from DIR's scenario.toml and configs/<algo>.toml.
std::vector<std::string> training_arguments(const ExperimentRun& run,
                                            const std::filesystem::path& dir);

// Env decisions and episodes a run has logged (the last complete row of metrics.csv).
struct TrainingProgress {
  std::int64_t env_steps = 0;
  int episodes = 0;
};
// No metrics.csv or no row yet: zeros. A row that does not start with two integers:
// std::runtime_error naming the file and line.
TrainingProgress read_training_progress(const std::filesystem::path& run_dir);

struct TrainingOptions {
  int jobs = 2;                          // child processes at a time
  bool plain_progress = false;           // log lines instead of a progress bar
  std::function<bool()> stop_requested;  // SIGINT/SIGTERM arrived: stop and checkpoint
  std::filesystem::path executable;      // the `auvtrack` that trains (current_executable())
  // Where the trainings run: empty means `jobs` child processes of `executable` here.
  std::shared_ptr<JobLauncher> launcher;
};
// The TrainingOptions of an experiment command (reproduce, suite, sweep): `jobs` at a time
// (or the hooks' launcher), the hooks' stop flag, this executable as the trainer when any run
// learns.
struct ExperimentHooks;
TrainingOptions experiment_training_options(int jobs, bool plain_progress,
                                            const ExperimentHooks& hooks, bool any_learning);
// A learning run with the experiment it belongs to: what a launcher hands out. Several
// experiments (the tasks of a suite) pool their runs into one list.
struct TrainingJob {
  ExperimentRun run;
  const ExperimentPlan* plan = nullptr;  // the experiment's plan (run lengths)
  std::filesystem::path experiment_dir;  // DIR: scenario.toml, configs/, logs/
  std::string label;                     // shown in the progress line ("paper/masac-seed1")
};
// The jobs of one experiment that still need training (runs_to_train), in plan order.
std::vector<TrainingJob> training_jobs(const std::vector<ExperimentRun>& runs,
                                       const ExperimentPlan& plan, const std::filesystem::path& dir,
                                       const std::string& label_prefix = "");
// The experiments of a command that runs several (suite: one per task; sweep: one per point
// and task), prepared one by one and their pending trainings pooled into one job list.
struct ExperimentBatch {
  std::vector<std::filesystem::path> dirs;       // each experiment's DIR, in add() order
  std::vector<std::vector<ExperimentRun>> runs;  // each experiment's runs (plan_runs)
  std::vector<TrainingJob> jobs;                 // every run still to train
  int learning_runs = 0;                         // learning runs of all experiments
  // Checks or writes DIR's plan and inputs, plans its runs and queues those still to train,
  // labelled `label_prefix` + run name. `plan` must outlive the batch (jobs point to it).
  void add(const std::filesystem::path& dir, const ExperimentPlan& plan, const Scenario& scenario,
           const TrainConfig& config, const std::string& label_prefix);
};
// Trains `jobs`, `options.jobs` child processes at a time (longest run first, each to the
// next free slot), logging to DIR/logs/<name>.log of its experiment and marking each finished
// run with trained.json. `total_runs` (the learning runs of all experiments, trained or not)
// only sizes the progress line. Returns false when stopped: the running trainings are sent
// SIGTERM, checkpoint, and a rerun resumes them. Throws std::runtime_error naming the run and
// its log when a training fails.
bool train_jobs(const std::vector<TrainingJob>& jobs, int total_runs,
                const TrainingOptions& options);
// train_jobs of one experiment's runs.
bool train_runs(const std::vector<ExperimentRun>& runs, const ExperimentPlan& plan,
                const std::filesystem::path& dir, const TrainingOptions& options);

struct EvaluationOptions {
  bool plain_progress = false;
  LearnedPolicyLoader load_learned_policy;  // needed when a run learns
};
// Evaluates `runs` (runs_to_evaluate) on the plan's evaluation episodes, kEvaluationThreads
// at a time: writes eval.csv (write_episode_csv), trajectory.csv (episode 0) and replays/ (the
// first, median and worst episodes, eval/episode_replays.h) in each run directory. A learned policy acts in its run's scenario (the experiment's, plus the
// observation elements its training config added: same physics, same episodes).
void evaluate_runs(const std::vector<ExperimentRun>& runs, const Scenario& scenario,
                   const ExperimentPlan& plan, const EvaluationOptions& options);

// ---------------------------------------------------------------------------------------------
// Time to success: from the evaluations during training (train.eval_every > 0), when the
// evaluated mean per-AUV success first reached kTimeToSuccessThreshold.

// The success the time-to-success report waits for (the paper reports 0.83 for MASAC).
inline constexpr double kTimeToSuccessThreshold = 0.83;

struct TrainingEvaluationPoint {
  std::int64_t decisions = 0;
  double wall_s = 0.0;  // training wall time, evaluations excluded
  double mean_success = 0.0;
};
// The rows of RUN_DIR/evaluations.csv (columns decisions, wall_s, mean_success by name), or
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

// The fields of a report that describe its making rather than its results.
struct ReportContext {
  std::string command;
  std::string date;
  std::string machine;
};
// report.json from the runs' eval.csv, trained.json, metrics.csv and evaluations.csv: the plan,
// the context, "algorithms" (algorithm_report_json per algorithm of the plan, plus
// "time_to_success" {"threshold", "wall_s": time_spread_json, "decisions": ...} when any of its
// runs has evaluations.csv), "runs" (with "time_to_success" {"wall_s", "decisions"}, null when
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

// What `auvtrack reproduce` was asked, as given on its command line.
struct ReproduceRequest {
  std::string scenario = "paper";
  std::string algorithms = "masac,maddpg,mappo,lgvf";
  int seeds = 5;
  std::string budget = "quick";
  int eval_episodes = 100;
  std::uint64_t eval_seed = 2026;
  std::string config = "tuned";
  int jobs = 2;
  std::string out;
  bool plain_progress = false;
  bool figures = true;
  std::int64_t total_steps = 0;
};
// "auvtrack reproduce --scenario ... --out DIR" as report.json records it.
std::string reproduce_command_line(const ReproduceRequest& request);

struct ExperimentHooks {
  LearnedPolicyLoader load_learned_policy;  // empty: built without LibTorch
  std::function<bool()> stop_requested;     // empty: never
  std::shared_ptr<JobLauncher> launcher;    // empty: --jobs child processes here
};
struct ReproduceOutcome {
  bool finished = false;      // false: interrupted, a rerun resumes
  std::string results_table;  // results_markdown_table of the report
};
// The whole experiment: refuses whatever can be refused (plan, scenario, config, gnuplot,
// no learning code, a DIR another plan or process holds) before any work, then trains,
// evaluates and writes DIR/report.json, DIR/report.md and the figures.
ReproduceOutcome run_reproduce(const ReproduceRequest& request, const ExperimentHooks& hooks);

}  // namespace auvtrack
