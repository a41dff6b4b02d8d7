// `auvtrack sweep`: a hyperparameter sweep. Every point of a grid (the Cartesian product of
// --grid value lists) or of a random search (--samples draws from --random distributions) is a
// training config, the base config with some [train] keys overridden; every point is trained
// and evaluated on every task as a `reproduce` experiment of its own (src/eval/reproduce.h),
// all points' training runs pooled into one job list (longest first), and the points are
// ranked by their system success. Resumable: a rerun of the same command finishes what is
// missing and recomputes the reports.
//
// OUT/sweep-plan.json               what was asked: base config, points, tasks, seeds, budget,
//                                   evaluation (a rerun must ask the same)
// OUT/points/<id>/config.toml       the point's resolved training config (a train file)
// OUT/points/<id>/tasks/<task>/     a reproduce directory of that point's algorithm on that
//                                   task: plan.json, scenario.toml, configs/, runs/, logs/,
//                                   report.json and report.md
// OUT/sweep.json                    every point: its overrides, per task the statistics of
//                                   algorithm_report_json, the mean over tasks, its rank
// OUT/sweep.md                      the points ranked, with per-task 95% CIs
// OUT/best.toml                     the best point's config (auvtrack train --config OUT/best.toml)
// OUT/figures/sweep_success.{png,svg,gp}  system success of the best points per task, with CIs
//
// Point ids are p00, p01, ... in point order (three digits from 101 points on, so that they sort
// in point order).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "config/train_config.h"
#include "eval/reproduce.h"

namespace auvtrack {

// The most points one sweep runs (a grid's product, or --samples).
inline constexpr std::size_t kMaxSweepPoints = 1000;

// The [train] keys a sweep may set: every key of the [train] table except those the experiment
// sets for every run (total_steps and episodes: the budget; threads: one per run).
std::vector<std::string> sweep_key_names();

// `text` cut at the commas outside brackets ([], {}) and TOML strings ("...", '...'); pieces are
// trimmed of spaces. Throws std::invalid_argument("{option}: ...") for an unbalanced bracket
// or an unterminated string.
std::vector<std::string> split_top_level(const std::string& text, const std::string& option);

// One override of a point: a [train] key and its value as TOML text in canonical form
// (1e-3 is "0.001"; a double in the shortest form that reads back to the same bits).
struct SweepOverride {
  std::string key;
  std::string value;
};

// --grid KEY=V1,V2,...: the key and its values (canonical TOML text), in the given order.
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};
// Parses one --grid spec. Throws std::invalid_argument("--grid ...: ...") for a missing '=',
// an empty key, a key sweep_key_names() lacks (suggesting the closest), no values, an empty
// value, a value that is not TOML, or a value listed twice.
GridAxis parse_grid_spec(const std::string& spec);

// --random KEY=DIST.
struct RandomAxis {
  enum class Kind { kUniform, kLogUniform, kInt, kChoice };
  std::string key;
  Kind kind = Kind::kUniform;
  double lo = 0.0, hi = 0.0;            // uniform, loguniform
  std::int64_t int_lo = 0, int_hi = 0;  // int (both included)
  std::vector<std::string> choices;     // choice (canonical TOML text)
};
// Parses one --random spec: uniform:LO:HI and loguniform:LO:HI (finite numbers, LO <= HI,
// loguniform LO > 0), int:LO:HI (TOML integers, LO <= HI), choice:V1,V2,... (TOML values, as
// --grid). Throws std::invalid_argument("--random ...: ...") naming what is wrong.
RandomAxis parse_random_spec(const std::string& spec);

struct SweepPoint {
  std::string id;                        // "p00"
  std::vector<SweepOverride> overrides;  // in the order of the --grid / --random options
};
// "p00".."p99" for up to 100 points, "p000".. for more.
std::string sweep_point_id(std::size_t index, std::size_t count);

// The Cartesian product of the axes: the first axis varies slowest (its first value with every
// combination of the others first). Throws std::invalid_argument for no axes, a key on two
// axes, or more than kMaxSweepPoints points.
std::vector<SweepPoint> grid_points(const std::vector<GridAxis>& axes);

// `samples` points; point k draws its axes in order from Rng(derive_seed(search_seed, k))
// (core/rng.h): the same seed gives the same points, and more samples extend the list.
// uniform: LO + (HI − LO)·u; loguniform: exp of uniform in [ln LO, ln HI]; both kept in
// [LO, HI] against rounding; int: every integer of [LO, HI] equally likely; choice: every value
// equally likely. Throws std::invalid_argument for no axes, a key on two axes, or samples
// outside [1, kMaxSweepPoints].
std::vector<SweepPoint> random_points(const std::vector<RandomAxis>& axes, int samples,
                                      std::uint64_t search_seed);

// `base` with the point's overrides read as a [train] table on top of it and validated by the
// train config loader (train_config_from_table): its ConfigError names `source_name`, the key
// and the problem, e.g. "--grid point p01 (actor_lr = 2): train.actor_lr: must be in (0, 1] (got
// 2)".
TrainConfig sweep_point_config(const TrainConfig& base, const SweepPoint& point,
                               const std::string& source_name);
// {"key": value, ...} of the overrides as JSON values.
nlohmann::json sweep_overrides_json(const std::vector<SweepOverride>& overrides);
// "actor_lr = 0.001, hidden_sizes = [64, 64]"
std::string sweep_overrides_text(const std::vector<SweepOverride>& overrides);

// What `auvtrack sweep` was asked, as given on its command line.
struct SweepRequest {
  std::string config = "tuned";              // the base: a train preset or a TOML file
  std::vector<std::string> grid;             // --grid specs, in order
  std::vector<std::string> random;           // --random specs, in order
  std::optional<int> samples;                // --samples (random search only)
  std::optional<std::uint64_t> search_seed;  // --search-seed (random search only; default 1)
  std::string tasks = "paper";
  int seeds = 3;
  std::string budget = "quick";  // or "full" (the paper's 500 episodes per run)
  int eval_episodes = 100;
  // The tuning evaluation seed (docs/experiments.md): the reported experiments evaluate on
  // 2026, which tuning must not see.
  std::uint64_t eval_seed = 1000;
  int jobs = 2;
  std::string out;
  bool plain_progress = false;
  bool figures = true;           // figures/sweep_success.{png,svg} (gnuplot)
  std::int64_t total_steps = 0;  // overrides the budget's run length when > 0
};
// The default --search-seed.
inline constexpr std::uint64_t kDefaultSearchSeed = 1;

// The points the request asks for: grid_points or random_points of its parsed specs. Throws
// std::invalid_argument for --grid with --random, neither, --samples or --search-seed without
// --random, --random without --samples, and whatever the parsers refuse.
std::vector<SweepPoint> sweep_request_points(const SweepRequest& request);
// "auvtrack sweep --config ... --out DIR" as sweep.json records it.
std::string sweep_command_line(const SweepRequest& request);

// The order of `points` (sweep.json's "points": each with "tasks": [{"system_success":
// {"mean"}}]) best first: by the mean over tasks of the system success (mean over seeds ×
// episodes), highest first; a point without a finite mean last; ties in point order.
std::vector<std::size_t> rank_sweep_points(const nlohmann::json& points);

// sweep.md from sweep.json.
std::string sweep_report_markdown(const nlohmann::json& sweep);

struct SweepOutcome {
  bool finished = false;  // false: interrupted, a rerun resumes
  std::string summary;    // the ranking table of sweep.md
};
// The whole sweep: refuses whatever can be refused (specs, every point's config, tasks, a
// build without LibTorch, an OUT that another plan or process holds) before any work, then
// trains, evaluates, and writes the reports and best.toml.
SweepOutcome run_sweep(const SweepRequest& request, const ExperimentHooks& hooks);

}  // namespace auvtrack
