// Every task of the suite under every policy the suite runs: each learner (and its
// "-no-guidance" ablation) trains a few decisions on the task with the suite's config path
// (run_train_config of the `tuned` recipe) and its saved policy plays an episode; each classical
// controller plays one too. The tasks are shortened to 30 decisions; everything else is the
// preset's.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "control/policy.h"
#include "eval/reproduce.h"
#include "eval/suite.h"
#include "rl/trainer.h"
#include "run_fixtures.h"

namespace auvtrack::rl::test {
namespace {

constexpr int kDecisions = 30;

Scenario short_task(const std::string& name) {
  Scenario scenario = load_scenario(name);
  scenario.time.max_decisions = kDecisions;
  return scenario;
}

void expect_valid_episode(const EvaluationResult& result, int num_auvs, const std::string& what) {
  ASSERT_EQ(result.episodes.size(), 1u) << what;
  const EpisodeMetrics& m = result.episodes[0];
  EXPECT_GE(m.num_decisions, 1) << what;
  EXPECT_LE(m.num_decisions, kDecisions) << what;
  ASSERT_EQ(static_cast<int>(m.per_auv_success.size()), num_auvs) << what;
  for (double s : m.per_auv_success) {
    EXPECT_GE(s, 0.0) << what;
    EXPECT_LE(s, 1.0) << what;
  }
  EXPECT_GE(m.system_success, 0.0) << what;
  EXPECT_LE(m.system_success, 1.0) << what;
  EXPECT_TRUE(std::isfinite(result.returns[0])) << what;
}

class SuiteTaskTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SuiteTaskTest, EveryLearnerTrainsAndPlaysAnEpisode) {
  const Scenario scenario = short_task(GetParam());
  ExperimentPlan plan;
  plan.scenario = GetParam();
  plan.total_steps = kDecisions;
  const TrainConfig base = load_train_config("tuned");
  std::vector<std::string> learners = learner_algorithm_names();
  for (const std::string& name : learner_algorithm_names()) {
    learners.push_back(name + std::string(kWithoutGuidanceSuffix));
  }
  for (const std::string& name : learners) {
    RunConfig run;
    run.scenario = scenario;
    run.train = run_train_config(plan, base, name);
    run.train.hidden_sizes = {8, 8};
    run.train.batch_size = 8;
    run.train.buffer_size = 1000;
    run.train.warmup_steps = 10;
    run.train.rollout_steps = 10;
    run.train.minibatches = 2;
    run.train.ppo_epochs = 1;
    run.seed = 3;
    const fs::path dir = fresh_dir(name);
    const TrainSummary summary = train_new_run(run, dir, quiet());
    EXPECT_EQ(summary.env_steps, kDecisions) << name;
    const auto policy = LearnedPolicy::load(dir);
    const bool guided = policy->run().scenario.observation.guidance != GuidanceObservation::kOff;
    EXPECT_EQ(guided, !experiment_learner(name)->without_guidance) << name;
    expect_valid_episode(evaluate_policy(policy->run().scenario, *policy, 1, 9),
                         static_cast<int>(scenario.auv.starts_m.size()), GetParam() + "/" + name);
    fs::remove_all(dir);
  }
}

TEST_P(SuiteTaskTest, EveryClassicalControllerPlaysAnEpisode) {
  const Scenario scenario = short_task(GetParam());
  for (const std::string& name : classical_baseline_names()) {
    const auto policy = make_builtin_policy(name, scenario);
    expect_valid_episode(evaluate_policy(scenario, *policy, 1, 9),
                         static_cast<int>(scenario.auv.starts_m.size()), GetParam() + "/" + name);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryTask, SuiteTaskTest, ::testing::ValuesIn(suite_task_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string id = info.param;
                           for (char& c : id) {
                             if (c == '-') c = '_';
                           }
                           return id;
                         });

}  // namespace
}  // namespace auvtrack::rl::test
