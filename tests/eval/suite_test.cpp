#include "eval/suite.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"

namespace auvtrack {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& list) {
  try {
    parse_task_list(list);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SuiteTest, EveryTaskIsAPresetThatLoads) {
  ASSERT_FALSE(suite_task_names().empty());
  EXPECT_EQ(suite_task_names().front(), "paper");
  for (const std::string& name : suite_task_names()) {
    EXPECT_NO_THROW(load_scenario(name)) << name;
  }
}

TEST(SuiteTest, TaskListDefaultsToTheDistributionTasks) {
  const std::vector<SuiteTask> tasks = parse_task_list("");
  ASSERT_EQ(tasks.size(), suite_task_names().size());
  ASSERT_EQ(suite_default_task_names().size(), suite_task_names().size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    EXPECT_EQ(tasks[k].name, suite_task_names()[k] + "-random");
    EXPECT_EQ(tasks[k].scenario, suite_default_task_names()[k]);
    EXPECT_TRUE(is_distribution(load_scenario(tasks[k].scenario))) << tasks[k].name;
  }
  // The fixed instances stay selectable by name.
  const std::vector<SuiteTask> fixed = parse_task_list("paper,strong-currents");
  ASSERT_EQ(fixed.size(), 2u);
  EXPECT_FALSE(is_distribution(load_scenario(fixed[1].scenario)));
}

TEST(SuiteTest, FilesAreNamedByTheirStemAndMadeAbsolute) {
  const std::vector<SuiteTask> tasks = parse_task_list("paper,dir/my-task.toml");
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].name, "paper");
  EXPECT_EQ(tasks[1].name, "my-task");
  EXPECT_TRUE(fs::path(tasks[1].scenario).is_absolute());
  EXPECT_EQ(fs::path(tasks[1].scenario).filename(), "my-task.toml");
}

TEST(SuiteTest, TaskListErrorsNameTheEntry) {
  EXPECT_NE(error_of("paper,,strong-currents").find("empty entry"), std::string::npos);
  EXPECT_NE(error_of("paper,").find("empty entry"), std::string::npos);
  EXPECT_NE(error_of(",paper").find("empty entry"), std::string::npos);
  EXPECT_NE(error_of("paper,paper").find("'paper' is listed twice"), std::string::npos);
  // Two files with one stem would share a task directory.
  EXPECT_NE(error_of("a/x.toml,b/x.toml").find("'x' is listed twice"), std::string::npos);
  EXPECT_NE(error_of("pa per").find("does not name a task"), std::string::npos);
}

TEST(SuiteTest, TaskPlanMapsTheBudget) {
  SuiteRequest request;
  request.seeds = 4;
  request.eval_episodes = 7;
  const SuiteTask task{"paper", "paper"};
  ExperimentPlan plan = suite_task_plan(request, task, {"mappo", "lgvf"});
  EXPECT_EQ(plan.scenario, "paper");
  EXPECT_EQ(plan.budget, "quick");
  EXPECT_EQ(plan.seeds, 4);
  EXPECT_EQ(plan.eval_episodes, 7);
  EXPECT_EQ(plan.algorithms, (std::vector<std::string>{"mappo", "lgvf"}));
  request.budget = "full";
  plan = suite_task_plan(request, task, {"mappo"});
  EXPECT_EQ(plan.budget, "paper");
  EXPECT_DOUBLE_EQ(plan.run_length("mappo"), kPaperEpisodes);
  request.budget = "paper";
  EXPECT_THROW(suite_task_plan(request, task, {"mappo"}), std::invalid_argument);
}

nlohmann::json summary(double mean, double lo, double hi) {
  return {{"mean", mean}, {"ci95", {lo, hi}}};
}

nlohmann::json algorithm(const std::string& name, double system, double per_auv) {
  return {{"name", name},
          {"system_success", summary(system, system - 0.1, system + 0.1)},
          {"mean_per_auv_success", summary(per_auv, per_auv - 0.1, per_auv + 0.1)},
          {"collisions_per_episode", summary(1.0 - system, 0.0, 1.0)},
          {"formation_error_m", {{"mean", nullptr}, {"ci95", {nullptr, nullptr}}}}};
}

TEST(SuiteTest, MarkdownTablesPutTasksInRowsAndTheBestInBold) {
  nlohmann::json suite = {{"command", "auvtrack suite --out x"},
                          {"date", "2026-01-01 00:00 UTC"},
                          {"machine", "test"},
                          {"budget", "quick"},
                          {"total_steps", 0},
                          {"config", "tuned"},
                          {"seeds", 3},
                          {"eval_episodes", 100},
                          {"eval_seed", 2026},
                          {"algorithms", {"masac", "lgvf"}}};
  suite["tasks"] = {
      {{"name", "paper"},
       {"scenario", "paper"},
       {"description", "the paper's"},
       {"algorithms", {algorithm("masac", 0.9, 0.85), algorithm("lgvf", 0.95, 0.97)}}},
      // masac only: lgvf's cell is a dash.
      {{"name", "hard"},
       {"scenario", "/x/hard.toml"},
       {"description", "hard"},
       {"algorithms", {algorithm("masac", 0.5, 0.4)}}}};
  const std::string md = suite_report_markdown(suite);
  EXPECT_NE(md.find("## System success\n\n| task | masac | lgvf |\n|---|---|---|\n"
                    "| paper | 0.900 [0.800, 1.000] | **0.950 [0.850, 1.050]** |\n"
                    "| hard | **0.500 [0.400, 0.600]** | – |\n"),
            std::string::npos)
      << md;
  // Fewer collisions are better.
  EXPECT_NE(md.find("| paper | 0.10 [0.00, 1.00] | **0.05 [0.00, 1.00]** |"), std::string::npos)
      << md;
  // An undefined measure has dashes and no bold.
  EXPECT_NE(md.find("| paper | – [–, –] | – [–, –] |"), std::string::npos) << md;
  EXPECT_NE(md.find("| hard | /x/hard.toml | hard |"), std::string::npos) << md;
  // No task is a distribution: no generalization table; no aggregates without them in the JSON.
  EXPECT_EQ(md.find("Generalization gap"), std::string::npos) << md;
  EXPECT_EQ(md.find("Aggregates over tasks"), std::string::npos) << md;

  // A distribution task's entries carry the gap (train − test): one row, a dash elsewhere.
  const nlohmann::json gap = {{"test", summary(0.8, 0.7, 0.9)},
                              {"train", summary(0.9, 0.8, 1.0)},
                              {"gap", summary(0.1, 0.02, 0.18)}};
  suite["tasks"][0]["algorithms"][0]["generalization"] = {{"system_success", gap},
                                                          {"mean_per_auv_success", gap}};
  const std::string with_gap = suite_report_markdown(suite);
  EXPECT_NE(with_gap.find("## Generalization gap, system success\n"), std::string::npos)
      << with_gap;
  EXPECT_NE(with_gap.find("| paper | 0.100 [0.020, 0.180] | – |\n\n"), std::string::npos)
      << with_gap;
  EXPECT_EQ(with_gap.find("| hard | – |"), std::string::npos) << with_gap;
}

}  // namespace
}  // namespace auvtrack
