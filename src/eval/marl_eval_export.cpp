#include "eval/marl_eval_export.h"

#include <fmt/format.h>

#include "core/run_file_names.h"
#include "eval/experiment.h"
#include "eval/experiment_report.h"

namespace auvtrack {

namespace fs = std::filesystem;

namespace {

// Per-episode mean per-AUV and system success of an evaluation.
nlohmann::json episode_metrics(const EvaluationResult& result) {
  nlohmann::json per_auv = nlohmann::json::array(), system = nlohmann::json::array();
  for (const EpisodeMetrics& e : result.episodes) {
    double mean = 0.0;
    for (double s : e.per_auv_success) mean += s / static_cast<double>(e.per_auv_success.size());
    per_auv.push_back(mean);
    system.push_back(e.system_success);
  }
  return {{"mean_per_auv_success", per_auv}, {"system_success", system}};
}

}  // namespace

nlohmann::json marl_eval_json(const std::vector<MarlEvalTask>& tasks) {
  nlohmann::json environment = nlohmann::json::object();
  for (const MarlEvalTask& task : tasks) {
    nlohmann::json& task_json = environment[task.name];
    task_json = nlohmann::json::object();
    for (const ExperimentRun& run : task.runs) {
      const EvaluationResult final_evaluation =
          read_episode_csv(run.dir / "eval.csv", task.plan->eval_episodes, task.num_auvs);
      nlohmann::json run_json = nlohmann::json::object();
      const auto points = read_training_evaluations(run.dir);
      if (points && !points->empty()) {
        for (std::size_t k = 0; k < points->size(); ++k) {
          const TrainingEvaluationPoint& p = (*points)[k];
          run_json[fmt::format("step_{}", k)] = {{"step_count", p.decisions},
                                                 {"mean_per_auv_success", {p.mean_success}},
                                                 {"system_success", {p.system_success}}};
        }
      } else {
        nlohmann::json step = episode_metrics(final_evaluation);
        step["step_count"] = 0;
        run_json["step_0"] = step;
      }
      const fs::path best = run.dir / kBestActorEvaluationFile;
      run_json["absolute_metrics"] = task.plan->best_actor_episodes > 0 && fs::exists(best)
                                         ? episode_metrics(read_episode_csv(
                                               best, task.plan->best_actor_episodes, task.num_auvs))
                                         : episode_metrics(final_evaluation);
      task_json[run.algorithm][fmt::format("run_{}", run.seed)] = run_json;
    }
  }
  return {{kMarlEvalEnvironment, environment}};
}

}  // namespace auvtrack
