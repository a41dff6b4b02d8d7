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
#include <string>

#include "eval/experiment_evaluation.h"
#include "eval/experiment_jobs.h"
#include "eval/experiment_plan.h"
#include "eval/experiment_report.h"

namespace auvtrack {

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
  int train_evaluations = 0;    // ExperimentPlan::train_evaluations
  int best_actor_episodes = 0;  // ExperimentPlan::best_actor_episodes
};
// "auvtrack reproduce --scenario ... --out DIR" as report.json records it.
std::string reproduce_command_line(const ReproduceRequest& request);

struct ReproduceOutcome {
  bool finished = false;      // false: interrupted, a rerun resumes
  std::string results_table;  // results_markdown_table of the report
};
// The whole experiment: refuses whatever can be refused (plan, scenario, config, gnuplot,
// no learning code, a DIR another plan or process holds) before any work, then trains,
// evaluates and writes DIR/report.json, DIR/report.md and the figures.
ReproduceOutcome run_reproduce(const ReproduceRequest& request, const ExperimentHooks& hooks);

}  // namespace auvtrack
