#include "eval/experiment_report.h"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/csv.h"
#include "core/directory_lock.h"
#include "core/progress.h"
#include "core/run_file_names.h"
#include "core/statistics.h"
#include "core/subprocess.h"
#include "eval/experiment.h"
#include "eval/experiment_jobs.h"
#include "eval/job_runner.h"
#include "report/figures.h"
#include "report/gnuplot.h"

namespace auvtrack {

namespace fs = std::filesystem;

std::string report_date_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  return fmt::format("{:%Y-%m-%d %H:%M} UTC", tm);
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.starts_with("model name")) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  long memory_kib = 0;
  std::ifstream meminfo("/proc/meminfo");
  while (std::getline(meminfo, line)) {
    if (line.starts_with("MemTotal:")) memory_kib = std::stol(line.substr(9));
  }
  return fmt::format("{}, {} cores, {:.0f} GiB", cpu, std::thread::hardware_concurrency(),
                     memory_kib / 1048576.0);
}

ReportContext report_context_now(std::string command) {
  return {std::move(command), report_date_now(), machine_description(), build_commit()};
}

void put_report_context(nlohmann::json& report, const ReportContext& context) {
  report["command"] = context.command;
  report["date"] = context.date;
  report["machine"] = context.machine;
  report["commit"] = context.commit;
}

std::string report_context_markdown(const nlohmann::json& report) {
  std::string md = fmt::format(
      "- command: `{}`\n- date: {}\n- machine: {}\n", report.at("command").get<std::string>(),
      report.at("date").get<std::string>(), report.at("machine").get<std::string>());
  if (report.contains("commit")) {
    md += fmt::format("- commit: {}\n", report.at("commit").get<std::string>());
  }
  return md;
}

// ---------------------------------------------------------------------------------------------
// Time to success

std::optional<std::vector<TrainingEvaluationPoint>> read_training_evaluations(
    const fs::path& run_dir) {
  const fs::path path = run_dir / rl::kEvaluationsFile;
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) {
    throw std::runtime_error(fmt::format("{}: cannot be read or is empty", path.string()));
  }
  const std::vector<std::string_view> header = split_csv_line(line);
  const auto column = [&](std::string_view name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw std::runtime_error(fmt::format("{}:1: no '{}' column", path.string(), name));
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t decisions = column("decisions"), wall = column("wall_s"),
                    success = column("mean_success"), system = column("system_success");
  std::vector<TrainingEvaluationPoint> points;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = split_csv_line(line);
    if (fields.size() != header.size()) {
      throw std::runtime_error(fmt::format("{}:{}: {} fields, the header has {}", path.string(),
                                           number, fields.size(), header.size()));
    }
    const std::optional<double> d = parse_number(fields[decisions]);
    const std::optional<double> w = parse_number(fields[wall]);
    const std::optional<double> m = parse_number(fields[success]);
    const std::optional<double> s = parse_number(fields[system]);
    if (!d || !w || !m || !s || !std::isfinite(*d) || !std::isfinite(*w) || !std::isfinite(*m) ||
        !std::isfinite(*s)) {
      throw std::runtime_error(
          fmt::format("{}:{}: decisions, wall_s, mean_success and system_success must be numbers",
                      path.string(), number));
    }
    points.push_back({static_cast<std::int64_t>(*d), *w, *m, *s});
  }
  return points;
}

std::optional<TrainingEvaluationPoint> first_success(
    const std::vector<TrainingEvaluationPoint>& points, double threshold) {
  for (const TrainingEvaluationPoint& p : points) {
    if (p.mean_success >= threshold) return p;
  }
  return std::nullopt;
}

nlohmann::json sample_efficiency_json(
    const std::vector<std::vector<TrainingEvaluationPoint>>& seeds) {
  // decisions -> the seeds' (mean per-AUV, system) success there
  std::map<std::int64_t, std::vector<std::pair<double, double>>> at;
  for (const std::vector<TrainingEvaluationPoint>& points : seeds) {
    for (const TrainingEvaluationPoint& p : points) {
      at[p.decisions].emplace_back(p.mean_success, p.system_success);
    }
  }
  nlohmann::json out = {{"decisions", nlohmann::json::array()}, {"seeds", nlohmann::json::array()}};
  nlohmann::json per_auv = {{"mean", nlohmann::json::array()},
                            {"lo", nlohmann::json::array()},
                            {"hi", nlohmann::json::array()}};
  nlohmann::json system = per_auv;
  const auto put = [](nlohmann::json& curve, const std::vector<double>& values) {
    const MeanWithCi m = bootstrap_mean_ci(values);
    curve["mean"].push_back(m.mean);
    curve["lo"].push_back(m.ci95.lo);
    curve["hi"].push_back(m.ci95.hi);
  };
  for (const auto& [decisions, values] : at) {
    out["decisions"].push_back(decisions);
    out["seeds"].push_back(values.size());
    std::vector<double> a, s;
    for (const auto& [x, y] : values) {
      a.push_back(x);
      s.push_back(y);
    }
    put(per_auv, a);
    put(system, s);
  }
  out["mean_per_auv_success"] = per_auv;
  out["system_success"] = system;
  return out;
}

TimeSpread time_spread(const std::vector<std::optional<double>>& times) {
  TimeSpread spread;
  spread.runs = static_cast<int>(times.size());
  std::vector<double> reached;
  for (const std::optional<double>& t : times) {
    if (t) reached.push_back(*t);
  }
  std::sort(reached.begin(), reached.end());
  spread.reached = static_cast<int>(reached.size());
  if (reached.empty()) return spread;
  spread.min = reached.front();
  if (spread.reached == spread.runs) spread.max = reached.back();
  // Sorted with the unreached last: the median's one or two middle entries must be reached.
  const std::size_t n = times.size(), upper = n / 2, lower = (n - 1) / 2;
  if (upper < reached.size()) spread.median = 0.5 * (reached[lower] + reached[upper]);
  return spread;
}

nlohmann::json time_spread_json(const TimeSpread& spread) {
  const auto value = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"runs", spread.runs},
          {"reached", spread.reached},
          {"median", value(spread.median)},
          {"min", value(spread.min)},
          {"max", value(spread.max)}};
}

nlohmann::json experiment_report_json(const ExperimentPlan& plan, const fs::path& dir,
                                      const std::vector<ExperimentRun>& runs,
                                      const Scenario& scenario, const ReportContext& context) {
  nlohmann::json algorithms = nlohmann::json::array();
  nlohmann::json runs_json = nlohmann::json::array();
  for (const std::string& algorithm : plan.algorithms) {
    AlgorithmEvaluation evaluation{algorithm, {}};
    std::vector<std::optional<double>> success_wall_s, success_decisions;
    std::vector<std::vector<TrainingEvaluationPoint>> evaluations;
    for (const ExperimentRun& run : runs) {
      if (run.algorithm != algorithm) continue;
      evaluation.seeds.push_back(
          {run.seed,
           read_episode_csv(run.dir / "eval.csv", plan.eval_episodes, scenario.num_auvs())});
      nlohmann::json entry = {{"algorithm", algorithm},
                              {"seed", run.seed},
                              {"dir", fs::relative(run.dir, dir).string()}};
      if (fs::exists(run.dir / kPolicyDiagnosticsFile)) {
        entry["policy_diagnostics"] =
            read_json_file(run.dir / kPolicyDiagnosticsFile, "a policy's diagnostics");
      }
      if (fs::exists(run.dir / "trained.json")) {
        nlohmann::json training = read_json_file(run.dir / "trained.json", "a training marker");
        if (!training.is_object() || !training.contains("wall_s_last_session") ||
            !training["wall_s_last_session"].is_number()) {
          throw std::runtime_error(
              fmt::format("{}: not a training marker (no number wall_s_last_session)",
                          (run.dir / "trained.json").string()));
        }
        const TrainingProgress progress = read_training_progress(run.dir);
        training["env_steps"] = progress.env_steps;
        training["episodes"] = progress.episodes;
        entry["training"] = training;
      }
      if (const auto points = read_training_evaluations(run.dir)) {
        evaluations.push_back(*points);
        const std::optional<TrainingEvaluationPoint> reached =
            first_success(*points, kTimeToSuccessThreshold);
        success_wall_s.push_back(reached ? std::optional<double>(reached->wall_s) : std::nullopt);
        success_decisions.push_back(
            reached ? std::optional<double>(static_cast<double>(reached->decisions))
                    : std::nullopt);
        entry["time_to_success"] = {
            {"wall_s", reached ? nlohmann::json(reached->wall_s) : nlohmann::json(nullptr)},
            {"decisions", reached ? nlohmann::json(reached->decisions) : nlohmann::json(nullptr)}};
      }
      runs_json.push_back(entry);
    }
    nlohmann::json algorithm_json = algorithm_report_json(evaluation);
    if (is_distribution(scenario)) {
      // Held-out test instances (eval.csv) against training instances (eval-train.csv).
      EvaluationResult test, train;
      for (const SeedEvaluation& seed : evaluation.seeds) {
        test.episodes.insert(test.episodes.end(), seed.result.episodes.begin(),
                             seed.result.episodes.end());
      }
      for (const ExperimentRun& run : runs) {
        if (run.algorithm != algorithm) continue;
        const EvaluationResult r = read_episode_csv(run.dir / kTrainSplitEvaluationFile,
                                                    plan.eval_episodes, scenario.num_auvs());
        train.episodes.insert(train.episodes.end(), r.episodes.begin(), r.episodes.end());
      }
      algorithm_json["generalization"] = generalization_json(test, train);
    }
    if (!success_wall_s.empty()) {
      algorithm_json["time_to_success"] = {
          {"threshold", kTimeToSuccessThreshold},
          {"wall_s", time_spread_json(time_spread(success_wall_s))},
          {"decisions", time_spread_json(time_spread(success_decisions))}};
      algorithm_json["sample_efficiency"] = sample_efficiency_json(evaluations);
    }
    algorithms.push_back(algorithm_json);
    if (plan.best_actor_episodes > 0 && is_learning_algorithm(algorithm)) {
      // The best evaluated actor of each run on best_actor_episodes episodes (eval-best.csv).
      AlgorithmEvaluation best{algorithm + std::string(kBestActorSuffix), {}};
      for (const ExperimentRun& run : runs) {
        if (run.algorithm != algorithm) continue;
        best.seeds.push_back(
            {run.seed, read_episode_csv(run.dir / kBestActorEvaluationFile,
                                        plan.best_actor_episodes, scenario.num_auvs())});
      }
      nlohmann::json best_json = algorithm_report_json(best);
      best_json["actor"] = "best";
      algorithms.push_back(best_json);
    }
  }
  nlohmann::json report = plan.to_json();
  report["scenario_name"] = scenario.name;
  put_report_context(report, context);
  report["statistics"] =
      "mean over seeds x episodes with a 95% two-level bootstrap CI (2000 resamples, each "
      "redrawing the training seeds, then the episodes within each drawn seed); iqm = "
      "interquartile mean of the per-seed means";
  report["algorithms"] = algorithms;
  report["policies"] = reported_policies(plan);
  report["best_actor_episodes"] = plan.best_actor_episodes;
  report["runs"] = runs_json;
  report["figure3_policy"] = choose_figure3_run(report, runs).label;
  return report;
}

Figure3Choice choose_figure3_run(const nlohmann::json& report,
                                 const std::vector<ExperimentRun>& runs) {
  const nlohmann::json& algorithms = report.at("algorithms");
  std::size_t shown = 0;
  for (std::size_t k = 0; k < algorithms.size(); ++k) {
    if (is_learning_algorithm(algorithms[k].at("name").get<std::string>())) {
      shown = k;
      break;
    }
  }
  const std::string name = algorithms.at(shown).at("name").get<std::string>();
  std::vector<const ExperimentRun*> seeds;
  for (const ExperimentRun& run : runs) {
    if (run.algorithm == name) seeds.push_back(&run);
  }
  Figure3Choice choice;
  double best_score = -1.0;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    double score = 0.0;
    for (const nlohmann::json& auv : algorithms[shown].at("per_auv_success")) {
      const nlohmann::json& value = auv.at("per_seed").at(s);
      score += value.is_number() ? value.get<double>() : 0.0;
    }
    if (score > best_score) {
      best_score = score;
      choice.trajectory_csv = seeds[s]->dir / "trajectory.csv";
      choice.label = seeds[s]->seed == 0 ? name : fmt::format("{} seed {}", name, seeds[s]->seed);
    }
  }
  return choice;
}

namespace {

// "12m 5s [8m 1s, not reached]" from a time_spread_json of seconds, or of decisions.
std::string spread_text(const nlohmann::json& spread, bool seconds) {
  const auto one = [&](const nlohmann::json& v) {
    if (v.is_null()) return std::string("not reached");
    return seconds ? ProgressReporter::format_duration(v.get<double>())
                   : fmt::format("{:.0f}", v.get<double>());
  };
  if (spread.at("reached").get<int>() == 0) return "not reached";
  return fmt::format("{} [{}, {}]", one(spread.at("median")), one(spread.at("min")),
                     one(spread.at("max")));
}

std::string time_to_success_markdown(const nlohmann::json& algorithms) {
  std::string rows;
  for (const nlohmann::json& a : algorithms) {
    if (!a.contains("time_to_success")) continue;
    const nlohmann::json& t = a["time_to_success"];
    rows += fmt::format("| {} | {}/{} | {} | {} |\n", a.at("name").get<std::string>(),
                        t["wall_s"]["reached"].get<int>(), t["wall_s"]["runs"].get<int>(),
                        spread_text(t["wall_s"], true), spread_text(t["decisions"], false));
  }
  if (rows.empty()) return {};
  return fmt::format(
             "\n## Time to success\n\nTraining until the mean per-AUV success of an evaluation "
             "during training (evaluations.csv) first reached {}: median [min, max] over the "
             "seeds with evaluations; a seed that never reached it counts as later than any "
             "that did. Wall time excludes the evaluations themselves.\n\n"
             "| algorithm | seeds reaching {} | wall time | env decisions |\n|---|---|---|---|\n",
             kTimeToSuccessThreshold, kTimeToSuccessThreshold) +
         rows;
}

// The generalization table of a distribution's experiment; empty for a fixed scenario.
std::string generalization_markdown(const nlohmann::json& algorithms) {
  const auto cell = [](const nlohmann::json& m) {
    if (!m.at("mean").is_number()) return std::string("–");
    return fmt::format("{:.3f} [{:.3f}, {:.3f}]", m.at("mean").get<double>(),
                       m.at("ci95").at(0).get<double>(), m.at("ci95").at(1).get<double>());
  };
  std::string rows;
  for (const nlohmann::json& a : algorithms) {
    if (!a.contains("generalization")) continue;
    const nlohmann::json& g = a["generalization"];
    rows += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", a.at("name").get<std::string>(),
                        cell(g["system_success"]["test"]), cell(g["system_success"]["train"]),
                        cell(g["system_success"]["gap"]), cell(g["mean_per_auv_success"]["test"]),
                        cell(g["mean_per_auv_success"]["train"]),
                        cell(g["mean_per_auv_success"]["gap"]));
  }
  if (rows.empty()) return {};
  return "\n## Generalization\n\nThe scenario is a distribution (docs/distributions.md): the "
         "tables above are on held-out test instances (eval.csv); the same evaluation episodes on "
         "training instances are in eval-train.csv. Gap = train − test; 95% bootstrap CIs over "
         "seeds × episodes, each episode its own instance.\n\n"
         "| algorithm | system, test | system, train | system gap | per-AUV, test | per-AUV, "
         "train | per-AUV gap |\n|---|---|---|---|---|---|---|\n" +
         rows;
}

// How often each planner executed a guidance law's plan (control/mpc.h), from the runs'
// policy-diagnostics.json.
std::string planner_choices_markdown(const nlohmann::json& runs) {
  std::string rows;
  for (const nlohmann::json& run : runs) {
    if (!run.contains("policy_diagnostics")) continue;
    const nlohmann::json& d = run["policy_diagnostics"];
    if (!d.contains("guidance_chosen_fraction")) continue;
    const auto share = [&](const char* key) {
      return d.contains(key) && d[key].is_number() ? fmt::format("{:.3f}", d[key].get<double>())
                                                   : std::string("–");
    };
    rows += fmt::format("| {} | {} | {} | {} | {} | {} |\n", run.at("algorithm").get<std::string>(),
                        share("guidance_chosen_fraction"), share("warm_start_chosen_fraction"),
                        share("sample_chosen_fraction"), share("mean_chosen_fraction"),
                        share("rollouts_per_decision"));
  }
  if (rows.empty()) return {};
  return "\n## Planner choices\n\nWhere each executed plan came from over the evaluation "
         "episodes (docs/control.md): a guidance law's (lgvf or lgvf-current), the previous "
         "plan shifted, a sample, a weighted mean.\n\n| policy | guidance law | warm start | "
         "sample | mean | plans rated per decision |\n|---|---|---|---|---|---|\n" +
         rows;
}

}  // namespace

std::string experiment_report_markdown(const nlohmann::json& report, const ExperimentPlan& plan) {
  std::string budget_line;
  if (plan.total_steps > 0) {
    budget_line = fmt::format("{} env decisions per run", plan.total_steps);
  } else if (plan.budget == "quick") {
    std::vector<std::string> budgets;
    for (const LearnerSpec& learner : kLearners) {
      std::string name(learner.name);
      for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      budgets.push_back(fmt::format("{} {}", name, learner.quick_budget_steps));
    }
    budget_line = fmt::format("env decisions per run: {}", fmt::join(budgets, ", "));
  } else {
    budget_line = fmt::format("{} episodes per run", kPaperEpisodes);
  }
  std::string md = fmt::format(
      "# auvtrack reproduce: {}\n\n"
      "{}- budget: {} ({}), training config `{}`, "
      "seeds 1..{}, {} evaluation episodes per policy (evaluation seed {}, disjoint from "
      "training)\n\n"
      "Mean over seeds × episodes with its 95% bootstrap CI over both levels (each resample "
      "redraws the training seeds, then the episodes within each drawn seed, so the interval "
      "shows the spread between seeds; a fixed controller has one seed). Success rates as "
      "docs/model.md#success-metrics defines them.\n\n{}\n",
      report.at("scenario_name").get<std::string>(), report_context_markdown(report), plan.budget,
      budget_line, plan.config, plan.seeds, plan.eval_episodes, plan.eval_seed,
      results_markdown_table(report.at("algorithms")));
  if (plan.best_actor_episodes > 0) {
    md += fmt::format(
        "\n`<learner>@best`: each run's best evaluated actor (best_policy.pt) re-evaluated on {} "
        "episodes of the same evaluation seed (marl-eval's absolute metric); the learner's own "
        "row is its last actor (policy.pt).\n",
        plan.best_actor_episodes);
  }
  md +=
      "\n## Training runs\n\n| run | env decisions at its last finished episode | episodes | "
      "wall time of its last training process |\n"
      "|---|---|---|---|\n";
  for (const nlohmann::json& run : report.at("runs")) {
    if (!run.contains("training")) continue;
    const nlohmann::json& t = run["training"];
    md += fmt::format("| {} | {} | {} | {} |\n", run["dir"].get<std::string>(),
                      t["env_steps"].get<std::int64_t>(), t["episodes"].get<int>(),
                      ProgressReporter::format_duration(t["wall_s_last_session"].get<double>()));
  }
  md += time_to_success_markdown(report.at("algorithms"));
  md += generalization_markdown(report.at("algorithms"));
  md += planner_choices_markdown(report.at("runs"));
  return md;
}

std::string draw_experiment_figures(const fs::path& dir, const Scenario& scenario,
                                    const Figure3Choice& figure3, bool any_learning) {
  const fs::path figures = dir / "figures";
  fs::create_directories(figures);
  report::draw_field_figure(scenario, 0.0, report::kDefaultFieldGrid, figures / "fig2_field.png");
  if (!figure3.trajectory_csv.empty()) {
    report::draw_trajectory_figure(scenario, figure3.trajectory_csv,
                                   figures / "fig3_trajectory.png");
  }
  if (any_learning) report::draw_training_curves(dir, "return", figures / "fig4_curves.png");
  report::draw_success_bars(dir / "report.json", figures / "fig5_success.png");
  const bool success_time =
      any_learning && draw_success_time_figure(dir, figures / "fig6_success_time.png");
  return fmt::format(
      "\n## Figures\n\n![Fig. 2 current field](figures/fig2_field.png)\n\n"
      "![Fig. 3 trajectories ({})](figures/fig3_trajectory.png)\n\n{}"
      "![Fig. 5 success rates](figures/fig5_success.png)\n{}",
      figure3.label, any_learning ? "![Fig. 4 training curves](figures/fig4_curves.png)\n\n" : "",
      success_time ? "\n![Evaluated success against training wall time]"
                     "(figures/fig6_success_time.png)\n"
                   : "");
}

bool draw_success_time_figure(const fs::path& dir, const fs::path& out_png) {
  // Runs "<algo>-seed<K>" with evaluations, grouped by algorithm (sorted by name).
  std::map<std::string, std::vector<std::pair<std::string, std::vector<TrainingEvaluationPoint>>>>
      by_algorithm;
  const fs::path runs_dir = dir / "runs";
  if (!fs::is_directory(runs_dir)) return false;
  std::vector<fs::path> run_dirs;
  for (const fs::directory_entry& entry : fs::directory_iterator(runs_dir)) {
    if (entry.is_directory()) run_dirs.push_back(entry.path());
  }
  std::sort(run_dirs.begin(), run_dirs.end());
  for (const fs::path& run_dir : run_dirs) {
    const std::string name = run_dir.filename().string();
    const std::size_t at = name.rfind("-seed");
    if (at == std::string::npos || at == 0) continue;
    std::optional<std::vector<TrainingEvaluationPoint>> points = read_training_evaluations(run_dir);
    if (!points || points->empty()) continue;
    by_algorithm[name.substr(0, at)].emplace_back(name, std::move(*points));
  }
  if (by_algorithm.empty()) return false;

  report::FigureFiles files(out_png, ".png");
  static constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                             "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  std::string data, styles;
  std::vector<std::string> clauses;
  int index = 0;
  std::size_t colour = 0;
  for (const auto& [algorithm, runs] : by_algorithm) {
    styles += fmt::format("set linetype {} lc rgb '{}' lw 2  # {}\n", colour + 1,
                          kColours[colour % std::size(kColours)], algorithm);
    for (std::size_t r = 0; r < runs.size(); ++r) {
      fmt::format_to(std::back_inserter(data), "# {}: wall_s  mean_success  decisions\n",
                     runs[r].first);
      for (const TrainingEvaluationPoint& p : runs[r].second) {
        fmt::format_to(std::back_inserter(data), "{} {} {}\n", report::data_number(p.wall_s),
                       report::data_number(p.mean_success), p.decisions);
      }
      data += "\n\n";
      // One legend entry per algorithm, on its first seed's line.
      const std::string title = r == 0 ? "title " + report::gnuplot_quote(fmt::format(
                                                        "{} ({} seed{})", algorithm, runs.size(),
                                                        runs.size() == 1 ? "" : "s"))
                                       : "notitle";
      clauses.push_back(fmt::format("DATA index {} using 1:2 with linespoints lt {} pt 7 ps 0.5 {}",
                                    index, colour + 1, title));
      ++index;
    }
    ++colour;
  }
  const std::string data_file = report::gnuplot_quote(files.add_data("runs", data));
  for (std::string& clause : clauses) clause.replace(0, 4, data_file);
  clauses.push_back(fmt::format("{} with lines dt 2 lc rgb '#555555' title {}",
                                kTimeToSuccessThreshold,
                                report::gnuplot_quote(fmt::format("{}", kTimeToSuccessThreshold))));
  std::string script =
      report::script_header(files, "evaluated mean per-AUV success against training wall time",
                            "auvtrack reproduce", "the PNG and SVG");
  script += "set encoding utf8\nset grid\nset key below horizontal\n";
  script += "set xlabel 'training wall time [s] (evaluations excluded)'\n";
  script += "set ylabel 'evaluated mean per-AUV success'\nset yrange [0:1]\n";
  script += "set title " +
            report::gnuplot_quote(
                "evaluations during training (evaluations.csv), one line per "
                "seed") +
            "\n";
  script += styles;
  script += report::png_and_svg(files, 900, 600, report::plot_command(clauses));
  files.draw(script, {files.name(".png"), files.name(".svg")});
  return true;
}

}  // namespace auvtrack
