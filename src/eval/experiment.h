// The statistics of an experiment: several algorithms, each trained with several seeds and
// evaluated on the same evaluation episodes. Per-episode results are kept on disk (one CSV
// per run, so an interrupted `reproduce` re-evaluates nothing), and summarised as rliable
// recommends: the mean over seeds × episodes with a 95% bootstrap CI that resamples both
// levels (seeds, then episodes within each seed), and the interquartile mean (IQM) of the
// per-seed means.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "eval/evaluate.h"

namespace auvtrack {

// One stratum: the evaluation episodes of the policy trained with one seed.
struct SeedEvaluation {
  std::uint64_t train_seed = 0;
  EvaluationResult result;
};

struct AlgorithmEvaluation {
  std::string name;                   // "masac", "lgvf", ...
  std::vector<SeedEvaluation> seeds;  // a fixed controller has one stratum
};

// Per-episode CSV: episode,num_decisions,return,system_success,formation_error,estimation_rmse,
// left_arena, then for each AUV i
// success_auvI,first_contact_auvI,collisions_auvI,collision_steps_auvI. Numbers are written in
// their shortest exact form; formation_error is "nan" when undefined.
void write_episode_csv(std::ostream& out, const EvaluationResult& result);
// Reads what write_episode_csv wrote; throws std::runtime_error naming the file and line
// when it is missing, malformed, or does not hold `expected_episodes` rows of `num_auvs` AUVs.
EvaluationResult read_episode_csv(const std::filesystem::path& path, int expected_episodes,
                                  int num_auvs);

// {"name", "seeds": [..], "episodes_per_seed", "per_auv_success": [summary per AUV],
//  "system_success", "collisions_per_episode", "formation_error_m", "estimation_rmse_m",
//  "first_contact_step": [summary per AUV], "never_contact_episodes": [per AUV], "return"}
// where a summary is {"mean", "ci95": [lo, hi], "iqm", "per_seed": [..]} (null where a
// value is undefined, e.g. no episode ever made contact).
nlohmann::json algorithm_report_json(const AlgorithmEvaluation& evaluation, int resamples = 2000,
                                     std::uint64_t seed = 12345);

// The Markdown tables of report.md for the "algorithms" array of a report.
std::string results_markdown_table(const nlohmann::json& algorithms);

}  // namespace auvtrack
