#include "eval/reproduce.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "config/train_config_loader.h"
#include "episode_fixtures.h"
#include "eval/experiment.h"
#include "eval/job_runner.h"
#include "report/gnuplot.h"

namespace auvtrack {
namespace {

namespace fs = std::filesystem;
using fixtures::error_of;
using fixtures::fresh_temp_dir;
using fixtures::two_episodes;

ExperimentPlan small_plan() {
  ExperimentPlan plan;
  plan.scenario = "paper";
  plan.algorithms = {"masac", "lgvf", "mappo"};
  plan.seeds = 2;
  plan.eval_episodes = 2;
  return plan;
}

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

TEST(ExperimentAlgorithms, AreTheLearnersThenTheBaseline) {
  std::vector<std::string> expected = learner_algorithm_names();
  for (const char* baseline : {"straight", "lgvf", "lgvf-current", "mpc", "mpc-oracle"}) {
    expected.emplace_back(baseline);
  }
  EXPECT_EQ(experiment_algorithm_names(), expected);
  EXPECT_TRUE(is_learning_algorithm("maddpg"));
  EXPECT_FALSE(is_learning_algorithm("lgvf"));
  EXPECT_FALSE(is_learning_algorithm("lgvf-current"));
  EXPECT_EQ(parse_algorithm_list("mappo,lgvf"), (std::vector<std::string>{"mappo", "lgvf"}));
  EXPECT_NE(
      error_of([] { parse_algorithm_list("masac,foo"); })
          .find("unknown algorithm 'foo' (known: masac, maddpg, matd3, mappo, straight, lgvf, "
                "lgvf-current, mpc, mpc-oracle, "
                "and a learner's name + '-no-guidance')"),
      std::string::npos);
  EXPECT_NE(error_of([] { parse_algorithm_list("lgvf,lgvf"); }).find("'lgvf' is listed twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_algorithm_list("masac,,lgvf"); }).find("empty entry"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_algorithm_list(""); }).find("the list is empty"),
            std::string::npos);
}

TEST(ExperimentAlgorithms, WithoutGuidanceVariantOfEveryLearner) {
  for (const std::string& learner : learner_algorithm_names()) {
    const std::string variant = learner + "-no-guidance";
    const std::optional<ExperimentLearner> parsed = experiment_learner(variant);
    ASSERT_TRUE(parsed.has_value()) << variant;
    EXPECT_EQ(algorithm_name(parsed->algorithm), learner);
    EXPECT_TRUE(parsed->without_guidance);
    EXPECT_TRUE(is_learning_algorithm(variant));
    EXPECT_FALSE(experiment_learner(learner)->without_guidance);
  }
  EXPECT_FALSE(experiment_learner("lgvf-no-guidance").has_value());
  EXPECT_FALSE(experiment_learner("-no-guidance").has_value());
  EXPECT_FALSE(experiment_learner("masac-no-guidance-no-guidance").has_value());
  EXPECT_EQ(parse_algorithm_list("masac,masac-no-guidance,lgvf"),
            (std::vector<std::string>{"masac", "masac-no-guidance", "lgvf"}));
  EXPECT_NE(error_of([] {
              parse_algorithm_list("lgvf-no-guidance");
            }).find("unknown algorithm 'lgvf-no-guidance'"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              parse_algorithm_list("mappo-no-guidance,mappo-no-guidance");
            }).find("'mappo-no-guidance' is listed twice"),
            std::string::npos);
  EXPECT_NE(algorithm_list_help().find("masac-no-guidance"), std::string::npos);
}

TEST(ExperimentPlanTest, WithoutGuidanceVariantTurnsOnlyTheGuidanceObservationOff) {
  ExperimentPlan plan = small_plan();
  plan.algorithms = {"mappo", "mappo-no-guidance", "lgvf"};
  const TrainConfig base = load_train_config("tuned");
  ASSERT_NE(base.guidance_observation, GuidanceObservationChoice::kOff);
  const TrainConfig with = run_train_config(plan, base, std::string("mappo"));
  TrainConfig without = run_train_config(plan, base, std::string("mappo-no-guidance"));
  EXPECT_EQ(plan.run_length("mappo-no-guidance"), plan.run_length("mappo"));
  EXPECT_EQ(without.algorithm, Algorithm::kMappo);
  EXPECT_EQ(without.guidance_observation, GuidanceObservationChoice::kOff);
  EXPECT_EQ(with.guidance_observation, base.guidance_observation);
  without.guidance_observation = with.guidance_observation;
  EXPECT_EQ(train_config_to_toml(without), train_config_to_toml(with));
  EXPECT_NE(error_of([&] {
              run_train_config(plan, base, std::string("lgvf"));
            }).find("'lgvf' does not train"),
            std::string::npos);

  const fs::path dir = fresh_temp_dir("auvtrack_reproduce_variant");
  write_experiment_inputs(dir, plan, load_scenario("paper"), base);
  EXPECT_TRUE(fs::exists(dir / "configs" / "mappo.toml"));
  EXPECT_FALSE(fs::exists(dir / "configs" / "lgvf.toml"));
  const TrainConfig written =
      load_train_config((dir / "configs" / "mappo-no-guidance.toml").string());
  EXPECT_EQ(written.guidance_observation, GuidanceObservationChoice::kOff);
  EXPECT_EQ(written.algorithm, Algorithm::kMappo);
  const std::vector<ExperimentRun> runs = plan_runs(plan, dir);
  EXPECT_EQ(runs[2].name, "mappo-no-guidance-seed1");
  EXPECT_TRUE(runs[2].learns());
  const std::vector<std::string> args = training_arguments(runs[2], dir);
  EXPECT_NE(
      std::find(args.begin(), args.end(), (dir / "configs" / "mappo-no-guidance.toml").string()),
      args.end());
}

TEST(ExperimentPlanTest, RunsFollowThePlanOrder) {
  const fs::path dir = "/experiment";
  const std::vector<ExperimentRun> runs = plan_runs(small_plan(), dir);
  std::vector<std::string> names;
  for (const ExperimentRun& run : runs) names.push_back(run.name);
  EXPECT_EQ(names, (std::vector<std::string>{"masac-seed1", "masac-seed2", "lgvf", "mappo-seed1",
                                             "mappo-seed2"}));
  EXPECT_EQ(runs[1].seed, 2u);
  EXPECT_EQ(runs[1].dir, dir / "runs" / "masac-seed2");
  EXPECT_EQ(runs[2].seed, 0u);
  EXPECT_EQ(runs[2].dir, dir / "runs" / "lgvf");
  EXPECT_FALSE(runs[2].learns());
  EXPECT_TRUE(runs[3].learns());
}

TEST(ExperimentPlanTest, BudgetLengths) {
  ExperimentPlan plan = small_plan();
  EXPECT_TRUE(plan.counts_steps());
  EXPECT_EQ(plan.run_length("masac"), 200000.0);
  EXPECT_EQ(plan.run_length("maddpg"), 60000.0);
  EXPECT_EQ(plan.run_length("mappo"), 200000.0);
  const TrainConfig base = load_train_config("tuned");
  const TrainConfig quick = run_train_config(plan, base, Algorithm::kMaddpg);
  EXPECT_EQ(quick.algorithm, Algorithm::kMaddpg);
  EXPECT_EQ(quick.threads, 1);
  EXPECT_EQ(quick.total_steps, 60000);
  EXPECT_EQ(quick.episodes, 1000000);

  plan.total_steps = 3000;  // an override applies to every learner
  EXPECT_EQ(plan.run_length("maddpg"), 3000.0);
  EXPECT_EQ(run_train_config(plan, base, Algorithm::kMasac).total_steps, 3000);

  plan.total_steps = 0;
  plan.budget = "paper";
  EXPECT_FALSE(plan.counts_steps());
  EXPECT_EQ(plan.run_length("mappo"), 500.0);
  const TrainConfig paper = run_train_config(plan, base, Algorithm::kMappo);
  EXPECT_EQ(paper.total_steps, 0);
  EXPECT_EQ(paper.episodes, kPaperEpisodes);
}

TEST(ExperimentPlanTest, PlanFileRoundTripAndMismatch) {
  const fs::path dir = fresh_temp_dir("auvtrack_reproduce_plan") / "x";
  const ExperimentPlan plan = small_plan();
  check_or_write_plan(dir, plan);
  ASSERT_TRUE(fs::exists(dir / "plan.json"));
  std::ifstream in(dir / "plan.json");
  EXPECT_EQ(nlohmann::json::parse(in), plan.to_json());
  EXPECT_NO_THROW(check_or_write_plan(dir, plan));  // the same plan resumes

  ExperimentPlan other = plan;
  other.seeds = 3;
  EXPECT_NE(error_of([&] { check_or_write_plan(dir, other); }).find("seeds = 2, not 3"),
            std::string::npos);
  other = plan;
  other.algorithms = {"masac"};
  EXPECT_NE(error_of([&] { check_or_write_plan(dir, other); }).find("algorithms = "),
            std::string::npos);

  write_text(dir / "plan.json", "{\"seeds\": ");
  const std::string corrupt = error_of([&] { check_or_write_plan(dir, plan); });
  EXPECT_NE(corrupt.find((dir / "plan.json").string() + ": not a reproduce plan"),
            std::string::npos)
      << corrupt;

  const fs::path foreign = fresh_temp_dir("auvtrack_reproduce_foreign");
  write_text(foreign / "file", "x");
  EXPECT_NE(error_of([&] { check_or_write_plan(foreign, plan); }).find("not a reproduce directory"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(foreign / "plan.json"));
}

TEST(ExperimentPlanTest, PendingWorkAndTrainingArguments) {
  const fs::path dir = fresh_temp_dir("auvtrack_reproduce_pending");
  const std::vector<ExperimentRun> runs = plan_runs(small_plan(), dir);
  write_text(runs[0].dir / "trained.json", "{}");
  write_text(runs[0].dir / "eval.csv", "");
  write_text(runs[2].dir / "eval.csv", "");
  std::vector<std::string> train, evaluate;
  for (const ExperimentRun& run : runs_to_train(runs)) train.push_back(run.name);
  for (const ExperimentRun& run : runs_to_evaluate(runs)) evaluate.push_back(run.name);
  EXPECT_EQ(train, (std::vector<std::string>{"masac-seed2", "mappo-seed1", "mappo-seed2"}));
  EXPECT_EQ(evaluate, (std::vector<std::string>{"masac-seed2", "mappo-seed1", "mappo-seed2"}));

  EXPECT_EQ(training_arguments(runs[3], dir),
            (std::vector<std::string>{"train", "--plain-progress", "--scenario",
                                      (dir / "scenario.toml").string(), "--config",
                                      (dir / "configs" / "mappo.toml").string(), "--seed", "1",
                                      "--out", runs[3].dir.string()}));
  write_text(runs[3].dir / "checkpoint.pt", "");
  EXPECT_EQ(
      training_arguments(runs[3], dir),
      (std::vector<std::string>{"train", "--plain-progress", "--resume", runs[3].dir.string()}));
}

TEST(ExperimentPlanTest, InputsHoldEachLearnersConfig) {
  const fs::path dir = fresh_temp_dir("auvtrack_reproduce_inputs");
  ExperimentPlan plan = small_plan();
  plan.total_steps = 120;
  write_experiment_inputs(dir, plan, load_scenario("paper"), load_train_config("tuned"));
  EXPECT_TRUE(fs::exists(dir / "scenario.toml"));
  EXPECT_FALSE(fs::exists(dir / "configs" / "lgvf.toml"));
  const TrainConfig masac = load_train_config((dir / "configs" / "masac.toml").string());
  EXPECT_EQ(masac.algorithm, Algorithm::kMasac);
  EXPECT_EQ(masac.total_steps, 120);
  EXPECT_EQ(masac.threads, 1);
  EXPECT_EQ(load_train_config((dir / "configs" / "mappo.toml").string()).algorithm,
            Algorithm::kMappo);
}

TEST(TrainingProgressTest, ReadsTheLastCompleteRow) {
  const fs::path dir = fresh_temp_dir("auvtrack_reproduce_progress");
  EXPECT_EQ(read_training_progress(dir).env_steps, 0);  // no metrics.csv yet
  write_text(dir / "metrics.csv", "episode,env_steps,updates,return\n");
  EXPECT_EQ(read_training_progress(dir).episodes, 0);
  write_text(dir / "metrics.csv", "episode,env_steps,updates,return\n1,40,0,-3\n2,80,5,-2\n3,1");
  const TrainingProgress p = read_training_progress(dir);  // "3,1" is still being written
  EXPECT_EQ(p.episodes, 2);
  EXPECT_EQ(p.env_steps, 80);
  write_text(dir / "metrics.csv", "episode,env_steps,updates,return\n1,40,0,-3\nx,y\n");
  const std::string error = error_of([&] { read_training_progress(dir); });
  EXPECT_NE(error.find((dir / "metrics.csv").string() + ":3:"), std::string::npos) << error;
  EXPECT_NE(error.find("'x,y'"), std::string::npos) << error;
}

// An experiment folder whose runs hold fixed per-episode results, as training and evaluation
// would have left them.
struct FinishedExperiment {
  fs::path dir = fresh_temp_dir("auvtrack_reproduce_report");
  ExperimentPlan plan;
  std::vector<ExperimentRun> runs;
  Scenario scenario = load_scenario("paper");

  FinishedExperiment() {
    plan.algorithms = {"masac", "lgvf"};
    plan.seeds = 2;
    plan.eval_episodes = 2;
    plan.total_steps = 120;
    scenario.auv.starts_m.resize(2);  // the fixtures have two AUVs
    runs = plan_runs(plan, dir);
    const double offsets[] = {0.0, 0.2, 0.1};  // masac seed 2 does best
    for (std::size_t k = 0; k < runs.size(); ++k) {
      std::ostringstream csv;
      write_episode_csv(csv, two_episodes(offsets[k]));
      write_text(runs[k].dir / "eval.csv", csv.str());
      if (!runs[k].learns()) continue;
      write_text(runs[k].dir / "trained.json",
                 "{\"env_steps\": 1, \"episodes\": 1, \"wall_s_last_session\": 5.0}\n");
      write_text(runs[k].dir / "metrics.csv",
                 fmt::format("episode,env_steps,updates,return\n3,{},0,-1\n", 120 + k));
    }
  }
  nlohmann::json report() const {
    return experiment_report_json(plan, dir, runs, scenario,
                                  {"auvtrack reproduce", "today", "m", "abc123"});
  }
};

TEST(ExperimentReportTest, FromFixedPerEpisodeFiles) {
  const FinishedExperiment x;
  const nlohmann::json report = x.report();
  EXPECT_EQ(report["command"], "auvtrack reproduce");
  EXPECT_EQ(report["date"], "today");
  EXPECT_EQ(report["machine"], "m");
  EXPECT_EQ(report["scenario_name"], x.scenario.name);
  EXPECT_EQ(report["seeds"], 2);
  EXPECT_EQ(report["total_steps"], 120);
  ASSERT_EQ(report["algorithms"].size(), 2u);
  // Each algorithm's entry is algorithm_report_json of its seeds' files.
  const AlgorithmEvaluation masac{"masac", {{1, two_episodes(0.0)}, {2, two_episodes(0.2)}}};
  EXPECT_EQ(report["algorithms"][0], algorithm_report_json(masac));
  EXPECT_EQ(report["algorithms"][1]["name"], "lgvf");
  EXPECT_EQ(report["algorithms"][1]["seeds"], nlohmann::json::array({0}));
  ASSERT_EQ(report["runs"].size(), 3u);
  EXPECT_EQ(report["runs"][1]["dir"], "runs/masac-seed2");
  // trained.json's numbers are replaced by metrics.csv's last row; its wall time is kept.
  EXPECT_EQ(report["runs"][1]["training"]["env_steps"], 121);
  EXPECT_EQ(report["runs"][1]["training"]["episodes"], 3);
  EXPECT_EQ(report["runs"][1]["training"]["wall_s_last_session"], 5.0);
  EXPECT_FALSE(report["runs"][2].contains("training"));
  EXPECT_EQ(report["figure3_policy"], "masac seed 2");
  const Figure3Choice choice = choose_figure3_run(report, x.runs);
  EXPECT_EQ(choice.trajectory_csv, x.dir / "runs" / "masac-seed2" / "trajectory.csv");

  const std::string md = experiment_report_markdown(report, x.plan);
  EXPECT_NE(md.find("- command: `auvtrack reproduce`"), std::string::npos) << md;
  EXPECT_NE(md.find("120 env decisions per run"), std::string::npos) << md;
  EXPECT_NE(md.find("| runs/masac-seed1 | 120 | 3 | 5s |"), std::string::npos) << md;
  EXPECT_NE(md.find("| lgvf | 1 |"), std::string::npos) << md;
}

TEST(ExperimentReportTest, TheBaselineAloneIsShownInFigure3) {
  FinishedExperiment x;
  x.plan.algorithms = {"lgvf"};
  x.runs = plan_runs(x.plan, x.dir);
  EXPECT_EQ(x.report()["figure3_policy"], "lgvf");
}

TEST(ExperimentReportTest, DamagedFilesAreNamed) {
  const FinishedExperiment x;
  const fs::path marker = x.dir / "runs" / "masac-seed1" / "trained.json";
  write_text(marker, "{\"env_steps\": ");
  std::string error = error_of([&] { x.report(); });
  EXPECT_NE(error.find(marker.string() + ": not a training marker"), std::string::npos) << error;
  write_text(marker, "[1, 2]");
  error = error_of([&] { x.report(); });
  EXPECT_NE(error.find(marker.string() + ": not a training marker"), std::string::npos) << error;
  write_text(marker, "{\"wall_s_last_session\": 1}");
  const fs::path eval = x.dir / "runs" / "lgvf" / "eval.csv";
  write_text(eval, "episode\n");
  error = error_of([&] { x.report(); });
  EXPECT_NE(error.find(eval.string() + ":1:"), std::string::npos) << error;
}

// ---------------------------------------------------------------------------------------------
// Time to success

TEST(TimeToSuccessTest, MedianAndRangeCountUnreachedRunsAsLatest) {
  const std::optional<double> never;
  TimeSpread s = time_spread({30.0, 10.0, 20.0});
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.reached, 3);
  EXPECT_EQ(s.median, 20.0);
  EXPECT_EQ(s.min, 10.0);
  EXPECT_EQ(s.max, 30.0);
  s = time_spread({40.0, 10.0, 20.0, 30.0});
  EXPECT_EQ(s.median, 25.0);  // the mean of the middle two
  // One of three never reached: it is the latest, the median is the middle reached one.
  s = time_spread({never, 10.0, 20.0});
  EXPECT_EQ(s.reached, 2);
  EXPECT_EQ(s.median, 20.0);
  EXPECT_EQ(s.min, 10.0);
  EXPECT_FALSE(s.max);
  // Half never reached: the median's upper middle is "not reached".
  s = time_spread({10.0, never});
  EXPECT_FALSE(s.median);
  EXPECT_EQ(s.min, 10.0);
  s = time_spread({never, never, 5.0});
  EXPECT_FALSE(s.median);
  s = time_spread({never, never});
  EXPECT_EQ(s.reached, 0);
  EXPECT_FALSE(s.median || s.min || s.max);
  EXPECT_EQ(
      time_spread_json(s),
      nlohmann::json(
          {{"runs", 2}, {"reached", 0}, {"median", nullptr}, {"min", nullptr}, {"max", nullptr}}));
  EXPECT_EQ(time_spread({}).runs, 0);
}

TEST(TimeToSuccessTest, FirstSuccessIsTheFirstRowAtTheThreshold) {
  const std::vector<TrainingEvaluationPoint> points = {
      {100, 1.0, 0.5}, {200, 2.0, 0.83}, {300, 3.0, 0.9}, {400, 4.0, 0.2}};
  ASSERT_TRUE(first_success(points, 0.83));
  EXPECT_EQ(first_success(points, 0.83)->decisions, 200);
  EXPECT_EQ(first_success(points, 0.85)->wall_s, 3.0);
  EXPECT_FALSE(first_success(points, 0.95));
  EXPECT_FALSE(first_success({}, 0.1));
}

TEST(TimeToSuccessTest, ReportHasEachAlgorithmsTimeToSuccess) {
  const FinishedExperiment x;
  // Without evaluations.csv there is nothing to report.
  EXPECT_FALSE(x.report()["algorithms"][0].contains("time_to_success"));
  const std::string header =
      "decisions,wall_s,success_auv0,success_auv1,mean_success,system_success,"
      "collisions_per_auv_episode,formation_error,evaluation_s\n";
  write_text(x.runs[0].dir / "evaluations.csv",
             header + "100,10.5,0.5,0.5,0.5,0.6,0,,0.1\n200,20.5,0.9,0.8,0.85,0.9,0,0.2,0.1\n");
  write_text(x.runs[1].dir / "evaluations.csv", header + "100,9,0.1,0.1,0.1,0.2,0,,0.1\n");
  const nlohmann::json report = x.report();
  const nlohmann::json& t = report["algorithms"][0]["time_to_success"];
  EXPECT_EQ(t["threshold"], 0.83);
  EXPECT_EQ(t["wall_s"]["runs"], 2);
  EXPECT_EQ(t["wall_s"]["reached"], 1);
  EXPECT_EQ(t["wall_s"]["min"], 20.5);
  EXPECT_TRUE(t["wall_s"]["median"].is_null());
  EXPECT_TRUE(t["wall_s"]["max"].is_null());
  EXPECT_EQ(t["decisions"]["min"], 200.0);
  EXPECT_EQ(report["runs"][0]["time_to_success"]["decisions"], 200);
  EXPECT_TRUE(report["runs"][1]["time_to_success"]["wall_s"].is_null());
  EXPECT_FALSE(report["algorithms"][1].contains("time_to_success"));  // lgvf does not train
  const std::string md = experiment_report_markdown(report, x.plan);
  EXPECT_NE(md.find("## Time to success"), std::string::npos) << md;
  EXPECT_NE(md.find("| masac | 1/2 | not reached [21s, not reached] | not reached [200, not "
                    "reached] |"),
            std::string::npos)
      << md;
  // The figure: one line per run with evaluations, PNG and SVG.
  bool have_gnuplot = true;
  try {
    report::find_gnuplot();
  } catch (const std::exception&) {
    have_gnuplot = false;
  }
  if (have_gnuplot) {
    fs::create_directories(x.dir / "figures");
    ASSERT_TRUE(draw_success_time_figure(x.dir, x.dir / "figures" / "fig6.png"));
    EXPECT_TRUE(fs::file_size(x.dir / "figures" / "fig6.png") > 0);
    EXPECT_TRUE(fs::file_size(x.dir / "figures" / "fig6.svg") > 0);
    std::ifstream data(x.dir / "figures" / "fig6.runs.dat");
    const std::string text(std::istreambuf_iterator<char>(data), {});
    EXPECT_NE(text.find("# masac-seed1: wall_s  mean_success  decisions\n10.5 0.5 100\n"),
              std::string::npos)
        << text;
  }
  EXPECT_FALSE(draw_success_time_figure(fresh_temp_dir("no_runs"), x.dir / "figures" / "f.png"));
  // A damaged file is named with its line.
  write_text(x.runs[1].dir / "evaluations.csv", header + "100,9,0.1\n");
  const std::string error = error_of([&] { x.report(); });
  EXPECT_NE(error.find((x.runs[1].dir / "evaluations.csv").string() + ":2:"), std::string::npos)
      << error;
}

TEST(JobRunnerTest, OneAtATimeRunsInListOrder) {
  JobRunner runner(1);
  std::vector<int> order;
  runner.run(5, [&](int k) { order.push_back(k); });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(JobRunnerTest, EveryJobRunsOnceOnSeveralWorkers) {
  JobRunner runner(3);
  std::vector<std::atomic<int>> runs(50);
  runner.run(50, [&](int k) { ++runs[static_cast<std::size_t>(k)]; });
  for (const std::atomic<int>& r : runs) EXPECT_EQ(r.load(), 1);
  runner.run(0, [](int) { FAIL(); });
}

TEST(JobRunnerTest, AFailureStartsNoFurtherJobAndIsRethrown) {
  JobRunner runner(1);
  std::vector<int> started;
  EXPECT_THROW(runner.run(5,
                          [&](int k) {
                            started.push_back(k);
                            if (k == 1) throw std::runtime_error("job 1");
                          }),
               std::runtime_error);
  EXPECT_EQ(started, (std::vector<int>{0, 1}));
  EXPECT_TRUE(runner.cancelled());
  // The next run starts afresh.
  started.clear();
  runner.run(2, [&](int k) { started.push_back(k); });
  EXPECT_EQ(started, (std::vector<int>{0, 1}));
}

TEST(JobRunnerTest, AStopStartsNoFurtherJob) {
  JobRunner runner(2);
  std::mutex mutex;
  std::vector<int> started;
  runner.run(
      10,
      [&](int k) {
        std::lock_guard lock(mutex);
        started.push_back(k);
      },
      [&] {
        std::lock_guard lock(mutex);
        return started.size() >= 3;
      });
  EXPECT_GE(started.size(), 3u);
  EXPECT_LE(started.size(), 4u);  // each worker may have taken one before seeing the stop
}

}  // namespace
}  // namespace auvtrack
