// Evaluation during training: evaluations.csv, best_policy.pt, stop_at_success, resume, and
// that evaluating leaves the training itself unchanged.
#include "rl/training_evaluation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "eval/evaluate.h"
#include "rl/agent.h"
#include "rl/learned_policy.h"
#include "rl/run_files.h"
#include "rl/trainer.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace auvtrack::rl::test;

// tiny_run() evaluated every 30 decisions on 2 episodes: rows at 30, 60, 90 of its 100.
RunConfig evaluated_run(Algorithm algorithm = Algorithm::kMasac) {
  RunConfig run = tiny_run(algorithm);
  run.train.eval_every = 30;
  run.train.eval_episodes = 2;
  run.train.eval_seed = 77;
  return run;
}

// A scenario where every AUV succeeds whatever it does: the band covers the arena and the AUVs
// start far apart, away from the obstacle (25 decisions at 0.1 m/s move an AUV 2.5 m).
RunConfig easy_success_run() {
  RunConfig run = evaluated_run();
  run.scenario.success.band_inner_m = 0.0;
  run.scenario.success.band_outer_m = 1000.0;
  run.scenario.auv.starts_m = {{6.0, 6.0}, {-6.0, -6.0}};
  return run;
}

// evaluations.csv's rows as cells, header first.
std::vector<std::vector<std::string>> evaluation_rows(const fs::path& dir) {
  return csv_rows(dir / kEvaluationsFile);
}

std::vector<std::int64_t> evaluated_decisions(const fs::path& dir) {
  std::vector<std::int64_t> out;
  const auto rows = evaluation_rows(dir);
  for (std::size_t k = 1; k < rows.size(); ++k) out.push_back(std::stoll(rows[k][0]));
  return out;
}

// evaluations.csv without its timing columns (wall_s, the second, and evaluation_s, the last).
std::string evaluations_without_timing(const fs::path& dir) {
  std::string out;
  for (std::vector<std::string> row : evaluation_rows(dir)) {
    row.erase(row.begin() + 1);
    row.pop_back();
    for (const std::string& cell : row) out += cell + ",";
    out += "\n";
  }
  return out;
}

// The actor tensors of a policy file, by name.
std::vector<torch::Tensor> policy_tensors(const fs::path& dir, const char* file) {
  const RunConfig run = read_run_config(dir);
  const TrackingEnv probe(run.scenario);
  MultiAgentActor actor = make_actor(run.train, probe.num_agents(), probe.observation_size(),
                                     actor_head_of(run.train.algorithm));
  torch::serialize::InputArchive archive;
  load_archive(archive, dir / file);
  load_module(archive, "actor", *actor);
  std::vector<torch::Tensor> out;
  for (const auto& p : actor->parameters()) out.push_back(p.detach().clone());
  return out;
}

void expect_equal_tensors(const std::vector<torch::Tensor>& a,
                          const std::vector<torch::Tensor>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(torch::equal(a[k], b[k])) << k;
}

// The mean per-AUV success of `policy` on the run's evaluation episodes, computed as
// evaluations.csv's mean_success is.
double evaluated_mean_success(const RunConfig& run, Policy& policy) {
  const EvaluationResult result = evaluate_policy(run.scenario, policy, run.train.eval_episodes,
                                                  static_cast<std::uint64_t>(run.train.eval_seed));
  const int agents = static_cast<int>(result.episodes[0].per_auv_success.size());
  const double episodes = static_cast<double>(result.episodes.size());
  std::vector<double> per_auv(agents, 0.0);
  for (const EpisodeMetrics& m : result.episodes) {
    for (int i = 0; i < agents; ++i) per_auv[i] += m.per_auv_success[i] / episodes;
  }
  double mean = 0.0;
  for (double s : per_auv) mean += s / agents;
  return mean;
}

TEST(TrainingEvaluationTest, WritesARowEveryEvalEveryDecisions) {
  const fs::path dir = fresh_dir("rows");
  const TrainSummary s = train_new_run(evaluated_run(), dir, quiet());
  EXPECT_EQ(s.env_steps, 100);
  EXPECT_EQ(s.stop_reason, StopReason::kEpisodes);
  const auto rows = evaluation_rows(dir);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"decisions", "wall_s", "success_auv0",
                                               "success_auv1", "mean_success", "system_success",
                                               "collisions_per_auv_episode", "formation_error",
                                               "evaluation_s"}));
  EXPECT_EQ(evaluated_decisions(dir), (std::vector<std::int64_t>{30, 60, 90}));
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), rows[0].size());
    const double a0 = std::stod(rows[k][2]), a1 = std::stod(rows[k][3]);
    EXPECT_DOUBLE_EQ(std::stod(rows[k][4]), (a0 + a1) / 2);
    EXPECT_GE(std::stod(rows[k][1]), 0.0);
  }
  EXPECT_TRUE(fs::exists(dir / kBestPolicyFile));
  EXPECT_EQ(s.evaluated_success, std::stod(rows.back()[4]));
  // Off (the default): no file.
  const fs::path off = fresh_dir("off");
  train_new_run(tiny_run(), off, quiet());
  EXPECT_FALSE(fs::exists(off / kEvaluationsFile));
  EXPECT_FALSE(fs::exists(off / kBestPolicyFile));
}

TEST(TrainingEvaluationTest, EvaluatingLeavesTheTrainingUnchanged) {
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMappo}) {
    SCOPED_TRACE(algorithm_name(algorithm));
    const fs::path with = fresh_dir("with"), without = fresh_dir("without");
    train_new_run(evaluated_run(algorithm), with, quiet());
    train_new_run(tiny_run(algorithm), without, quiet());
    EXPECT_EQ(metrics_without_timing(with), metrics_without_timing(without));
    expect_equal_tensors(policy_tensors(with, kPolicyFile), policy_tensors(without, kPolicyFile));
  }
}

TEST(TrainingEvaluationTest, SameSeedSameEvaluations) {
  const fs::path a = fresh_dir("a"), b = fresh_dir("b");
  train_new_run(evaluated_run(), a, quiet());
  train_new_run(evaluated_run(), b, quiet());
  EXPECT_EQ(evaluations_without_timing(a), evaluations_without_timing(b));
  RunConfig other = evaluated_run();
  other.train.eval_seed = 78;
  const fs::path c = fresh_dir("c");
  train_new_run(other, c, quiet());
  EXPECT_EQ(evaluated_decisions(c), evaluated_decisions(a));
}

TEST(TrainingEvaluationTest, BestPolicyIsThePolicyOfTheFirstBestRow) {
  const fs::path dir = fresh_dir("best");
  const RunConfig run = evaluated_run();
  train_new_run(run, dir, quiet());
  double best = -1.0;
  for (const auto& row : evaluation_rows(dir)) {
    if (row[0] != "decisions") best = std::max(best, std::stod(row[4]));
  }
  const auto policy = LearnedPolicy::load(dir, kBestPolicyFile);
  // Near, not equal: the live actor's parameters are views of one packed buffer, the loaded
  // ones are not, and a BLAS kernel may round differently for another memory layout.
  EXPECT_NEAR(evaluated_mean_success(policy->run(), *policy), best, 1e-9);
}

TEST(TrainingEvaluationTest, StopsOnceAnEvaluationReachesTheThreshold) {
  const fs::path dir = fresh_dir("stop");
  RunConfig run = easy_success_run();
  run.train.stop_at_success = 0.5;
  const TrainSummary s = train_new_run(run, dir, quiet());
  EXPECT_EQ(s.stop_reason, StopReason::kSuccess);
  EXPECT_FALSE(s.interrupted);
  EXPECT_EQ(s.env_steps, 30);  // the first evaluation
  ASSERT_TRUE(s.evaluated_success);
  EXPECT_GE(*s.evaluated_success, 0.5);
  EXPECT_EQ(evaluated_decisions(dir), (std::vector<std::int64_t>{30}));
  // A normal end: checkpoint and policy written.
  EXPECT_EQ(read_run_progress(dir).env_steps, 30);
  expect_reproducible_policy(dir);
  // Resuming with the threshold reached is refused; a higher threshold (or 0) trains on.
  try {
    resume_run(dir, quiet());
    ADD_FAILURE() << "resumed a run that reached its threshold";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("already reached stop_at_success 0.5"));
  }
  TrainOptions on = quiet();
  on.overrides["stop_at_success"] = "0.0";
  const TrainSummary more = resume_run(dir, on);
  EXPECT_EQ(more.stop_reason, StopReason::kEpisodes);
  EXPECT_EQ(evaluated_decisions(dir), (std::vector<std::int64_t>{30, 60, 90}));
}

TEST(TrainingEvaluationTest, ResumeContinuesTheRowsAndDropsThoseAfterTheCheckpoint) {
  const fs::path dir = fresh_dir("resume");
  train_new_run(evaluated_run(), dir, TrainOptions{60, std::nullopt, true});
  EXPECT_EQ(evaluated_decisions(dir), (std::vector<std::int64_t>{30, 60}));
  const std::vector<torch::Tensor> best = policy_tensors(dir, kBestPolicyFile);
  // What a run killed after its checkpoint leaves behind: a row and a best policy the
  // checkpoint does not cover.
  { std::ofstream(dir / kEvaluationsFile, std::ios::app) << "75,1.00,1,1,1,1,0,0.1,0.01\n"; }
  write_bytes(dir / kBestPolicyFile, read_bytes(dir / kPolicyFile));
  const TrainSummary s = resume_run(dir, TrainOptions{100, std::nullopt, true});
  EXPECT_EQ(s.env_steps, 100);
  EXPECT_EQ(evaluated_decisions(dir), (std::vector<std::int64_t>{30, 60, 90}));
  // The best of rows 30 and 60 is kept unless row 90 beats it.
  const auto rows = evaluation_rows(dir);
  if (std::stod(rows[3][4]) <= std::max(std::stod(rows[1][4]), std::stod(rows[2][4]))) {
    expect_equal_tensors(policy_tensors(dir, kBestPolicyFile), best);
  }
  // A file with fewer rows than the checkpoint covers is refused.
  std::string header;
  for (const std::string& cell : rows[0]) header += (header.empty() ? "" : ",") + cell;
  write_bytes(dir / kEvaluationsFile, header + "\n");
  try {
    resume_run(dir, TrainOptions{150, std::nullopt, true});
    ADD_FAILURE() << "resumed without the evaluation rows";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds 0 evaluation rows but the checkpoint covers 3"));
  }
}

// What a checkpoint holds of the evaluations comes back as it was: the last and best success
// (doubles stored beside integer counters), so that a resumed run's first better evaluation
// replaces best_policy.pt and its progress line shows the last evaluation.
TEST(TrainingEvaluationTest, CheckpointRoundTripKeepsTheLastAndBestSuccess) {
  const fs::path dir = fresh_dir("roundtrip");
  fs::create_directories(dir);
  const RunConfig run = easy_success_run();
  const TrackingEnv probe(run.scenario);
  torch::manual_seed(5);
  MultiAgentActor actor = make_actor(run.train, probe.num_agents(), probe.observation_size(),
                                     actor_head_of(run.train.algorithm));
  TrainingEvaluation before(run, dir);
  before.start_file();
  before.evaluate(actor, 30, 1.5);
  ASSERT_TRUE(before.last_success());
  EXPECT_GT(*before.last_success(), 0.0);  // a value whose bit pattern is not itself
  const fs::path file = dir / "evaluation.pt";
  {
    torch::serialize::OutputArchive archive;
    archive.write("trainer/env_steps", torch::tensor(std::int64_t{30}));
    before.save(archive);
    archive.save_to(file.string());
  }
  torch::serialize::InputArchive archive;
  archive.load_from(file.string());
  TrainingEvaluation after(run, dir);
  after.load(archive, actor);
  EXPECT_EQ(after.last_decisions(), 30);
  EXPECT_EQ(after.last_success(), before.last_success());
  EXPECT_EQ(after.best_success(), before.best_success());
  EXPECT_EQ(after.status(), before.status());
}

// Across a resume, best_policy.pt stays the actor of the first best row of all the rows.
TEST(TrainingEvaluationTest, ResumedRunKeepsChoosingTheBestRow) {
  const fs::path dir = fresh_dir("resume_best");
  RunConfig run = evaluated_run();
  // A band that an AUV leaves or keeps depending on how it steers: the rows differ.
  run.scenario.success.band_inner_m = 0.0;
  run.scenario.success.band_outer_m = 9.0;
  run.scenario.auv.starts_m = {{6.0, 6.0}, {-6.0, -6.0}};
  run.train.episodes = 12;
  train_new_run(run, dir, TrainOptions{60, std::nullopt, true});
  resume_run(dir, quiet());
  double best = -1.0;
  for (const auto& row : evaluation_rows(dir)) {
    if (row[0] != "decisions") best = std::max(best, std::stod(row[4]));
  }
  const auto policy = LearnedPolicy::load(dir, kBestPolicyFile);
  EXPECT_NEAR(evaluated_mean_success(policy->run(), *policy), best, 1e-9);
}

TEST(TrainingEvaluationTest, BadSettingsAreRefusedNamingTheKey) {
  const auto refusal = [](const TrainOptions& options, RunConfig run = tiny_run()) {
    try {
      train_new_run(run, fresh_dir("bad"), options);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  TrainOptions o = quiet();
  o.overrides["eval_every"] = "-1";
  EXPECT_THAT(refusal(o), HasSubstr("train.eval_every: must be in [0,"));
  o = quiet();
  o.overrides["eval_every"] = "10";
  o.overrides["eval_episodes"] = "0";
  EXPECT_THAT(refusal(o), HasSubstr("train.eval_episodes: must be in [1,"));
  o = quiet();
  o.overrides["eval_every"] = "10";
  o.overrides["stop_at_success"] = "1.5";
  EXPECT_THAT(refusal(o), HasSubstr("train.stop_at_success: must be in [0, 1] (got 1.5)"));
  o.overrides["stop_at_success"] = "-0.1";
  EXPECT_THAT(refusal(o), HasSubstr("train.stop_at_success: must be in [0, 1]"));
  o = quiet();
  o.overrides["stop_at_success"] = "0.8";
  EXPECT_THAT(refusal(o), HasSubstr("train.stop_at_success: needs evaluations"));
}

}  // namespace
}  // namespace auvtrack::rl
