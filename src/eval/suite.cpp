#include "eval/suite.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "config/tasks.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "core/atomic_file.h"
#include "core/directory_lock.h"
#include "core/name_list.h"
#include "core/subprocess.h"
#include "eval/aggregates.h"
#include "eval/experiment.h"
#include "eval/markdown_format.h"
#include "eval/marl_eval_export.h"
#include "report/figures.h"
#include "report/gnuplot.h"
#include "report/html_report.h"

namespace auvtrack {

namespace fs = std::filesystem;

const std::vector<std::string>& suite_task_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const TaskSpec& task : kSuiteTasks) out.emplace_back(task.name);
    return out;
  }();
  return names;
}

const std::vector<std::string>& suite_default_task_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const TaskSpec& task : kSuiteTasks) {
      out.push_back(std::string(task.name) + std::string(kDistributionTaskSuffix));
    }
    return out;
  }();
  return names;
}

namespace {

bool is_task_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                  c == '-' || c == '_' || c == '.';
         });
}

}  // namespace

std::vector<SuiteTask> parse_task_list(const std::string& list) {
  const std::vector<std::string> items =
      list.empty() ? suite_default_task_names() : parse_name_list("--tasks", list);
  std::vector<SuiteTask> tasks;
  std::set<std::string> names;
  for (const std::string& item : items) {
    SuiteTask task;
    if (config_detail::looks_like_path(item)) {
      task.name = fs::path(item).stem().string();
      task.scenario = resolved_scenario_argument(item);
    } else {
      task.name = item;
      task.scenario = item;
    }
    if (!is_task_name(task.name)) {
      throw std::invalid_argument(
          fmt::format("--tasks: '{}' does not name a task (letters, digits, '-', '_', '.')", item));
    }
    if (!names.insert(task.name).second) {
      throw std::invalid_argument(fmt::format("--tasks: task '{}' is listed twice", task.name));
    }
    tasks.push_back(task);
  }
  return tasks;
}

std::vector<Scenario> load_task_scenarios(const std::vector<SuiteTask>& tasks) {
  std::vector<Scenario> scenarios;
  for (const SuiteTask& task : tasks) {
    try {
      scenarios.push_back(load_scenario(task.scenario));
    } catch (const std::exception& e) {
      throw std::invalid_argument(fmt::format("--tasks: task '{}': {}", task.name, e.what()));
    }
  }
  return scenarios;
}

std::string suite_command_line(const SuiteRequest& r) {
  std::string command = "auvtrack suite";
  if (!r.tasks.empty()) command += " --tasks " + r.tasks;
  if (!r.algorithms.empty()) command += " --algos " + r.algorithms;
  command += fmt::format(" --seeds {} --budget {} --eval-episodes {} --eval-seed {} --config {}",
                         r.seeds, r.budget, r.eval_episodes, r.eval_seed, r.config);
  if (r.total_steps > 0) command += fmt::format(" --total-steps {}", r.total_steps);
  command += fmt::format(" --jobs {} --out {}", r.jobs, r.out);
  command += experiment_evidence_arguments(r.train_evaluations, r.best_actor_episodes);
  return command;
}

std::vector<std::string> suite_algorithms(std::vector<std::string> requested) {
  for (const char* required : {kNormalisationFloor, kNormalisationReference}) {
    if (std::find(requested.begin(), requested.end(), required) == requested.end()) {
      requested.emplace_back(required);
    }
  }
  return requested;
}

ExperimentPlan suite_task_plan(const SuiteRequest& request, const SuiteTask& task,
                               const std::vector<std::string>& algorithms) {
  if (request.budget != "quick" && request.budget != "full") {
    throw std::invalid_argument(fmt::format("--budget: '{}' is not quick or full", request.budget));
  }
  ExperimentPlan plan;
  plan.scenario = task.scenario;
  plan.algorithms = algorithms;
  plan.seeds = request.seeds;
  plan.budget = request.budget == "full" ? "paper" : "quick";
  plan.eval_episodes = request.eval_episodes;
  plan.eval_seed = request.eval_seed;
  plan.config = request.config;
  plan.total_steps = request.total_steps;
  plan.train_evaluations = request.train_evaluations >= 0 ? request.train_evaluations
                           : plan.counts_steps()          ? kSuiteTrainEvaluations
                                                          : 0;
  plan.best_actor_episodes = request.best_actor_episodes;
  check_evidence_options(plan);
  return plan;
}

namespace {

const nlohmann::json* find_algorithm(const nlohmann::json& task, const std::string& name) {
  for (const nlohmann::json& a : task.at("algorithms")) {
    if (a.at("name") == name) return &a;
  }
  return nullptr;
}

double mean_of(const nlohmann::json& summary) {
  const nlohmann::json& mean = summary.at("mean");
  return mean.is_number() ? mean.get<double>() : std::nan("");
}

// The header of a tasks × policies table after its "| task |": the policies and the rule.
std::string policy_columns(const std::vector<std::string>& algorithms) {
  std::string md;
  for (const std::string& a : algorithms) md += fmt::format(" {} |", a);
  md += "\n|---|";
  for (std::size_t k = 0; k < algorithms.size(); ++k) md += "---|";
  return md + "\n";
}

// One table: tasks × policies of the summary `key`; the best mean of a row in bold (highest
// when `higher_is_better`, else lowest).
std::string measure_table(const nlohmann::json& suite, const std::string& title,
                          const std::string& key, int digits, bool higher_is_better) {
  const std::vector<std::string> algorithms =
      suite.at("algorithms").get<std::vector<std::string>>();
  std::string md = fmt::format("## {}\n\n| task |", title);
  md += policy_columns(algorithms);
  for (const nlohmann::json& task : suite.at("tasks")) {
    double best = higher_is_better ? -INFINITY : INFINITY;
    for (const std::string& a : algorithms) {
      const nlohmann::json* entry = find_algorithm(task, a);
      if (!entry) continue;
      const double m = mean_of(entry->at(key));
      if (std::isfinite(m)) best = higher_is_better ? std::max(best, m) : std::min(best, m);
    }
    md += fmt::format("| {} |", task.at("name").get<std::string>());
    for (const std::string& a : algorithms) {
      const nlohmann::json* entry = find_algorithm(task, a);
      if (!entry) {
        md += " – |";
        continue;
      }
      const std::string cell = with_ci(entry->at(key), digits);
      const double m = mean_of(entry->at(key));
      // Compared as printed, so that ties at the shown precision are all bold.
      const bool is_best = std::isfinite(m) && fmt::format("{:.{}f}", m, digits) ==
                                                   fmt::format("{:.{}f}", best, digits);
      md += is_best ? fmt::format(" **{}** |", cell) : fmt::format(" {} |", cell);
    }
    md += "\n";
  }
  return md + "\n";
}

// The floor and the reference of the normalised success (eval/aggregates.h).
constexpr const char* kFloorPolicy = kNormalisationFloor;
constexpr const char* kReferencePolicy = kNormalisationReference;

// tasks × policies of (x − floor)/(reference − floor) for the summary `key`, when both are
// evaluated; "–" where the reference is not above the floor.
std::string normalised_table(const nlohmann::json& suite, const std::string& title,
                             const std::string& key) {
  const std::vector<std::string> algorithms =
      suite.at("algorithms").get<std::vector<std::string>>();
  const auto has = [&](const char* name) {
    return std::find(algorithms.begin(), algorithms.end(), name) != algorithms.end();
  };
  if (!has(kFloorPolicy) || !has(kReferencePolicy)) return "";
  std::string md = fmt::format(
      "## {}\n\n(x − {})/({} − {}) of the means: 0 is what keeping the initial heading gives, "
      "1 what the planner that knows the true ocean achieves (docs/control.md); above 1 a "
      "policy beats that estimate.\n\n| task |",
      title, kFloorPolicy, kReferencePolicy, kFloorPolicy);
  md += policy_columns(algorithms);
  for (const nlohmann::json& task : suite.at("tasks")) {
    md += fmt::format("| {} |", task.at("name").get<std::string>());
    const nlohmann::json* floor = find_algorithm(task, kFloorPolicy);
    const nlohmann::json* reference = find_algorithm(task, kReferencePolicy);
    const double low = floor ? mean_of(floor->at(key)) : std::nan("");
    const double high = reference ? mean_of(reference->at(key)) : std::nan("");
    for (const std::string& a : algorithms) {
      const nlohmann::json* entry = find_algorithm(task, a);
      const double m = entry ? mean_of(entry->at(key)) : std::nan("");
      const bool defined =
          std::isfinite(m) && std::isfinite(low) && std::isfinite(high) && high - low > 1e-9;
      md += defined ? fmt::format(" {:.2f} |", (m - low) / (high - low)) : " – |";
    }
    md += "\n";
  }
  return md + "\n";
}

// tasks × policies of the generalization gap (train − test instances) of the summary `key`,
// for the tasks that are distributions; "" when none is.
std::string generalization_table(const nlohmann::json& suite, const std::string& title,
                                 const std::string& key) {
  const std::vector<std::string> algorithms =
      suite.at("algorithms").get<std::vector<std::string>>();
  std::string rows;
  for (const nlohmann::json& task : suite.at("tasks")) {
    std::string row = fmt::format("| {} |", task.at("name").get<std::string>());
    bool any = false;
    for (const std::string& a : algorithms) {
      const nlohmann::json* entry = find_algorithm(task, a);
      if (entry == nullptr || !entry->contains("generalization")) {
        row += " – |";
        continue;
      }
      any = true;
      row += fmt::format(" {} |", with_ci(entry->at("generalization").at(key).at("gap"), 3));
    }
    if (any) rows += row + "\n";
  }
  if (rows.empty()) return "";
  return fmt::format(
             "## {}\n\nOn the distribution tasks: success on training instances (eval-train.csv) "
             "minus success on held-out test instances (eval.csv), the same evaluation episodes "
             "[95% bootstrap CI]; each task's report.md has both sides.\n\n| task |",
             title) +
         policy_columns(algorithms) + rows + "\n";
}

}  // namespace

std::string suite_report_markdown(const nlohmann::json& suite) {
  const std::string budget = suite.at("budget").get<std::string>();
  std::string md = fmt::format(
      "# auvtrack suite\n\n{}- budget: {}{}, "
      "training config `{}` on every task, seeds 1..{}, {} evaluation episodes per policy "
      "(evaluation seed {}, disjoint from training)\n\n"
      "Each cell: mean over seeds × episodes [95% bootstrap CI over both levels]; bold: the "
      "best mean of the row. Success rates as docs/model.md#success-metrics defines them; "
      "every task's own report is in tasks/<task>/report.md.\n\n",
      report_context_markdown(suite), budget,
      suite.at("total_steps").get<std::int64_t>() > 0
          ? fmt::format(" ({} env decisions per run)", suite.at("total_steps").get<std::int64_t>())
          : "",
      suite.at("config").get<std::string>(), suite.at("seeds").get<int>(),
      suite.at("eval_episodes").get<int>(), suite.at("eval_seed").get<std::uint64_t>());
  md += measure_table(suite, "System success", "system_success", 3, true);
  md += measure_table(suite, "Mean per-AUV success", "mean_per_auv_success", 3, true);
  md +=
      measure_table(suite, "Collisions per episode (all AUVs)", "collisions_per_episode", 2, false);
  md += measure_table(suite, "Formation error [m]", "formation_error_m", 3, false);
  md += normalised_table(suite, "System success, normalised (straight 0, mpc-oracle 1)",
                         "system_success");
  md += normalised_table(suite, "Mean per-AUV success, normalised (straight 0, mpc-oracle 1)",
                         "mean_per_auv_success");
  md += generalization_table(suite, "Generalization gap, system success", "system_success");
  md += generalization_table(suite, "Generalization gap, mean per-AUV success",
                             "mean_per_auv_success");
  if (suite.contains("aggregates")) md += suite_aggregates_markdown(suite.at("aggregates"));
  if (suite.value("best_actor_episodes", 0) > 0) {
    md += fmt::format(
        "`<learner>@best`: the run's best evaluated actor (best_policy.pt, the evaluation during "
        "training with the highest mean per-AUV success) re-evaluated on {} episodes of the same "
        "evaluation seed (marl-eval's absolute metric); the other learner columns, and the "
        "headline, are the last actor (policy.pt).\n\n",
        suite.at("best_actor_episodes").get<int>());
  }
  md += "## Tasks\n\n| task | scenario | description |\n|---|---|---|\n";
  for (const nlohmann::json& task : suite.at("tasks")) {
    md += fmt::format("| {} | {} | {} |\n", task.at("name").get<std::string>(),
                      task.at("scenario").get<std::string>(),
                      task.at("description").get<std::string>());
  }
  return md;
}

SuiteOutcome run_suite(const SuiteRequest& request, const ExperimentHooks& hooks) {
  const std::vector<SuiteTask> tasks = parse_task_list(request.tasks);
  const std::vector<std::string> algorithms =
      suite_algorithms(request.algorithms.empty() ? experiment_algorithm_names()
                                                  : parse_algorithm_list(request.algorithms));
  // Everything that can be refused is refused before hours of training.
  const std::vector<Scenario> scenarios = load_task_scenarios(tasks);
  std::vector<ExperimentPlan> plans;
  for (const SuiteTask& task : tasks) plans.push_back(suite_task_plan(request, task, algorithms));
  if (plans.front().any_learning() && !hooks.load_learned_policy) {
    throw std::runtime_error(
        fmt::format("this auvtrack was built without LibTorch: only --algos {} can run; install "
                    "libtorch-dev (scripts/install-deps.sh) and rebuild",
                    fmt::join(classical_baseline_names(), ",")));
  }
  const TrainConfig base_config = load_train_config(request.config);
  if (request.figures) report::find_gnuplot();

  nlohmann::json wanted = {{"tasks", nlohmann::json::array()},
                           {"algorithms", algorithms},
                           {"seeds", request.seeds},
                           {"budget", request.budget},
                           {"eval_episodes", request.eval_episodes},
                           {"eval_seed", request.eval_seed},
                           {"config", request.config},
                           {"total_steps", request.total_steps}};
  // Only when there are evaluations during training, so that earlier plans still match.
  if (plans.front().train_evaluations > 0) {
    wanted["train_evaluations"] = plans.front().train_evaluations;
  }
  for (const SuiteTask& task : tasks) wanted["tasks"].push_back(task.scenario);
  const fs::path out = request.out;
  check_or_write_plan_json(out, "suite-plan.json", wanted, "suite");
  const DirectoryLock lock(out, "`auvtrack suite`");

  ExperimentBatch batch;
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    batch.add(out / "tasks" / tasks[t].name, plans[t], scenarios[t], base_config,
              tasks[t].name + "/");
  }
  const std::vector<fs::path>& task_dirs = batch.dirs;
  const std::vector<std::vector<ExperimentRun>>& task_runs = batch.runs;

  const TrainingOptions training = experiment_training_options(request.jobs, request.plain_progress,
                                                               hooks, plans.front().any_learning());
  if (!train_jobs(batch.jobs, batch.learning_runs, training)) return {};

  const std::string command = suite_command_line(request);
  const ReportContext context = report_context_now(command);
  nlohmann::json suite = wanted;
  suite["algorithms"] = reported_policies(plans.front());
  suite["best_actor_episodes"] = request.best_actor_episodes;
  put_report_context(suite, context);
  suite["statistics"] =
      "per task and policy: mean over seeds x episodes with a 95% two-level bootstrap CI (2000 "
      "resamples, each redrawing the training seeds, then the episodes within each drawn seed)";
  suite["tasks"] = nlohmann::json::array();
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    evaluate_runs(task_runs[t], scenarios[t], plans[t],
                  {request.plain_progress, hooks.load_learned_policy, hooks.load_best_policy});
    const nlohmann::json report =
        experiment_report_json(plans[t], task_dirs[t], task_runs[t], scenarios[t], context);
    write_file_atomically(task_dirs[t] / "report.json", report.dump(2) + "\n");
    write_file_atomically(task_dirs[t] / "report.md", experiment_report_markdown(report, plans[t]));
    suite["tasks"].push_back({{"name", tasks[t].name},
                              {"scenario", tasks[t].scenario},
                              {"scenario_name", scenarios[t].name},
                              {"description", scenarios[t].description},
                              {"algorithms", report.at("algorithms")}});
  }
  suite["aggregates"] = suite_aggregates_json(suite);
  write_file_atomically(out / "suite.json", suite.dump(2) + "\n");
  std::string md = suite_report_markdown(suite);
  if (request.figures) {
    fs::create_directories(out / "figures");
    report::draw_suite_success(out / "suite.json", out / "figures" / "suite_success.png");
    md += "\n## Figures\n\n![System success per task and policy](figures/suite_success.png)\n";
    const nlohmann::json& aggregates = suite.at("aggregates");
    if (std::any_of(
            aggregates.at("measures").begin(), aggregates.at("measures").end(),
            [](const nlohmann::json& m) { return m.at("performance_profile").is_object(); })) {
      report::draw_performance_profile(aggregates, out / "figures" / "performance_profile.png");
      md += "\n![Performance profiles of the normalised scores](figures/performance_profile.png)\n";
    }
    if (report::draw_sample_efficiency(suite, "mean_per_auv_success",
                                       out / "figures" / "sample_efficiency.png")) {
      md += "\n![Mean per-AUV success evaluated during training](figures/sample_efficiency.png)\n";
    }
  }
  write_file_atomically(out / "suite.md", md);
  if (!request.export_marl_eval.empty()) {
    std::vector<MarlEvalTask> export_tasks;
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      export_tasks.push_back({tasks[t].name, task_runs[t], &plans[t], scenarios[t].num_auvs()});
    }
    write_file_atomically(request.export_marl_eval, marl_eval_json(export_tasks).dump(1) + "\n");
  }
  report::write_html_report(out);
  return {true, measure_table(suite, "System success", "system_success", 3, true)};
}

}  // namespace auvtrack
