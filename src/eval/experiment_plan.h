// The plan of an experiment (reproduce, suite, sweep): what was asked (algorithms × training
// seeds, a budget, the evaluation episodes), the list of runs it becomes, and the inputs every
// run trains from. Jobs (eval/experiment_jobs.h), evaluation (eval/experiment_evaluation.h) and
// the report (eval/experiment_report.h) work from it.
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

namespace auvtrack {

// Training episodes of a run under the paper budget (N of Table I).
inline constexpr int kPaperEpisodes = 500;
// Policies evaluated at a time (each on its own thread; results do not depend on it).
inline constexpr int kEvaluationThreads = 2;

// What --algos lists by default: the learners (kLearners), then the classical baselines.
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

// The quick budget: env decisions per training run (LearnerSpec::quick_budget_steps).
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
  // Evaluations during each learning run (train.eval_every = run length / N, so that every
  // seed is evaluated at the same decisions): the sample-efficiency curves and best_policy.pt.
  // 0 keeps the config's own eval_every. Only where the budget counts decisions.
  int train_evaluations = 0;
  // The best evaluated actor (best_policy.pt) re-evaluated on this many episodes (marl-eval's
  // "absolute metric" uses ten times eval_episodes) and reported as "<policy>@best" beside the
  // last actor; 0: not evaluated. An output choice, not part of the plan's runs (to_json leaves
  // it out, so a finished experiment can add it).
  int best_actor_episodes = 0;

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

// The JSON file at `path`; errors name it and say what it should have been (`what`).
nlohmann::json read_json_file(const std::filesystem::path& path, std::string_view what);

// One policy of the experiment: a training run of a learner, or the baseline.
struct ExperimentRun {
  std::string algorithm;
  std::uint64_t seed = 0;     // training seed; 0 for the baseline
  std::string name;           // "masac-seed1", "lgvf"
  std::filesystem::path dir;  // DIR/runs/<name>
  bool learns() const { return is_learning_algorithm(algorithm); }
};

// Refuses train_evaluations where the budget counts episodes (std::invalid_argument naming
// --train-evaluations), and best_actor_episodes without evaluations during training unless the
// config has its own (checked per run when it is evaluated).
void check_evidence_options(const ExperimentPlan& plan);
// " --train-evaluations N --best-actor-episodes M" for the recorded command (each when > 0).
std::string experiment_evidence_arguments(int train_evaluations, int best_actor_episodes);

// The policies a report of the plan has, in order: the plan's algorithms, each learner
// followed by "<learner>@best" when best_actor_episodes > 0.
std::vector<std::string> reported_policies(const ExperimentPlan& plan);
// The suffix of a best-evaluated-actor entry.
inline constexpr std::string_view kBestActorSuffix = "@best";

// Every run of the plan in report order: the plan's algorithms in turn, seeds 1..N of each
// learner, the baseline's one run.
std::vector<ExperimentRun> plan_runs(const ExperimentPlan& plan, const std::filesystem::path& dir);
// The learning runs without DIR/runs/<name>/trained.json, in plan order.
std::vector<ExperimentRun> runs_to_train(const std::vector<ExperimentRun>& runs);
// The runs without eval.csv, in plan order.
std::vector<ExperimentRun> runs_to_evaluate(const std::vector<ExperimentRun>& runs);

// The config every run of `algorithm` trains with: `base` with the algorithm, one thread
// (runs share the machine), the plan's length and, when the plan asks for them, its evaluations
// during training.
TrainConfig run_train_config(const ExperimentPlan& plan, const TrainConfig& base,
                             Algorithm algorithm);
// The same for a policy name of the plan: the "-no-guidance" variant also turns the guidance
// observation off. Throws std::invalid_argument for a name that does not train.
TrainConfig run_train_config(const ExperimentPlan& plan, const TrainConfig& base,
                             const std::string& policy);
// Writes DIR/scenario.toml and DIR/configs/<algo>.toml for every learner of the plan.
void write_experiment_inputs(const std::filesystem::path& dir, const ExperimentPlan& plan,
                             const Scenario& scenario, const TrainConfig& base);

}  // namespace auvtrack
