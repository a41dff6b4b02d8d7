#include "rl/training_evaluation.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "control/rollout.h"
#include "rl/checkpoint.h"
#include "rl/learned_policy.h"
#include "rl/run_files.h"

namespace auvtrack::rl {

namespace {

torch::Tensor scalar_tensor(double value) { return torch::tensor(value, torch::kDouble); }

}  // namespace

TrainingEvaluation::TrainingEvaluation(const RunConfig& run, std::filesystem::path dir)
    : run_(run), dir_(std::move(dir)) {
  const TrackingEnv probe(run_.scenario);
  num_agents_ = probe.num_agents();
  observation_size_ = probe.observation_size();
}

std::string TrainingEvaluation::header() const {
  std::string h = "decisions,wall_s";
  for (int i = 0; i < num_agents_; ++i) h += fmt::format(",success_auv{}", i);
  return h + ",mean_success,system_success,collisions_per_auv_episode,formation_error,evaluation_s";
}

bool TrainingEvaluation::due(std::int64_t env_steps) const {
  const std::int64_t every = run_.train.eval_every;
  return every > 0 && env_steps / every > last_decisions_ / every;
}

void TrainingEvaluation::evaluate(const MultiAgentActor& actor, std::int64_t env_steps,
                                  double training_wall_s) {
  const auto started = std::chrono::steady_clock::now();
  const std::unique_ptr<LearnedPolicy> policy = LearnedPolicy::of_actor(run_, actor);
  // On training instances: the best actor is chosen here, so the test split stays untouched.
  const EvaluationResult result = evaluate_policy(run_.scenario, *policy, run_.train.eval_episodes,
                                                  static_cast<std::uint64_t>(run_.train.eval_seed),
                                                  nullptr, 0, {}, InstanceSplit::kTrain);

  const double episodes = static_cast<double>(result.episodes.size());
  std::vector<double> per_auv(num_agents_, 0.0);
  double system = 0.0, collisions = 0.0, formation = 0.0;
  int formation_episodes = 0;
  for (const EpisodeMetrics& m : result.episodes) {
    for (int i = 0; i < num_agents_; ++i) per_auv[i] += m.per_auv_success[i] / episodes;
    system += m.system_success / episodes;
    for (int c : m.collisions) collisions += c / (episodes * num_agents_);
    if (std::isfinite(m.formation_error_m)) {
      formation += m.formation_error_m;
      ++formation_episodes;
    }
  }
  double mean_success = 0.0;
  for (double s : per_auv) mean_success += s / num_agents_;

  const double evaluation_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::string row = fmt::format("{},{:.2f}", env_steps, training_wall_s - evaluation_wall_s_);
  for (double s : per_auv) row += fmt::format(",{}", s);
  row += fmt::format(
      ",{},{},{},{},{:.3f}\n", mean_success, system, collisions,
      formation_episodes > 0 ? fmt::format("{}", formation / formation_episodes) : std::string(),
      evaluation_s);
  write_run_file(dir_ / kEvaluationsFile, contents_ + row);
  contents_ += row;
  ++rows_;
  last_decisions_ = env_steps;
  last_success_ = mean_success;
  evaluation_wall_s_ += evaluation_s;

  if (!best_success_ || mean_success > *best_success_) {
    best_success_ = mean_success;
    best_actor_ = {};
    for (const auto& item : actor->named_parameters()) {
      best_actor_.parameters.emplace_back(item.key(), item.value().detach().clone());
    }
    for (const auto& item : actor->named_buffers()) {
      best_actor_.buffers.emplace_back(item.key(), item.value().detach().clone());
    }
    write_best_policy();
  }
}

bool TrainingEvaluation::success_reached() const {
  return run_.train.stop_at_success > 0.0 && last_success_ &&
         *last_success_ >= run_.train.stop_at_success;
}

std::string TrainingEvaluation::status() const {
  if (!last_success_) return {};
  return fmt::format("eval {:.2f} @ {}", *last_success_, last_decisions_);
}

void TrainingEvaluation::write_best_policy() const {
  torch::serialize::OutputArchive policy;
  write_header(policy, policy_header(run_, TrackingEnv(run_.scenario)));
  for (const auto& [key, value] : best_actor_.parameters) policy.write("actor/" + key, value);
  for (const auto& [key, value] : best_actor_.buffers) {
    policy.write("actor/" + key, value, /*is_buffer=*/true);
  }
  save_archive_atomically(policy, dir_ / kBestPolicyFile);
}

void TrainingEvaluation::start_file() {
  if (!enabled()) return;
  contents_ = header() + "\n";
  write_run_file(dir_ / kEvaluationsFile, contents_);
}

void TrainingEvaluation::resume_file() {
  const std::filesystem::path path = dir_ / kEvaluationsFile;
  std::ifstream in(path);
  if (!in) {
    if (rows_ > 0) {
      throw std::runtime_error(fmt::format(
          "'{}' is missing: the checkpoint covers {} evaluations; restore the file to resume, "
          "or start a new run",
          path.string(), rows_));
    }
    start_file();
    if (best_success_) write_best_policy();
    return;
  }
  std::string line;
  if (!std::getline(in, line) || line != header()) {
    throw std::runtime_error(fmt::format(
        "'{}' does not start with the evaluation header of this run ({}...): restore the file to "
        "resume, or start a new run",
        path.string(), header().substr(0, 40)));
  }
  std::string kept = line + "\n";
  std::int64_t rows = 0;
  while (rows < rows_ && std::getline(in, line)) {
    kept += line + "\n";
    ++rows;
  }
  if (rows < rows_) {
    throw std::runtime_error(fmt::format(
        "'{}' holds {} evaluation rows but the checkpoint covers {}: restore the file to resume, "
        "or start a new run",
        path.string(), rows, rows_));
  }
  contents_ = kept;
  write_run_file(path, contents_);
  if (best_success_) write_best_policy();
}

void TrainingEvaluation::save(torch::serialize::OutputArchive& archive) const {
  archive.write("evaluation/rows", torch::tensor(rows_));
  archive.write("evaluation/last_decisions", torch::tensor(last_decisions_));
  archive.write("evaluation/wall_s", scalar_tensor(evaluation_wall_s_));
  if (last_success_) archive.write("evaluation/last_success", scalar_tensor(*last_success_));
  if (best_success_) {
    archive.write("evaluation/best_success", scalar_tensor(*best_success_));
    for (const auto& [key, value] : best_actor_.parameters) {
      archive.write("evaluation/best_actor/" + key, value);
    }
    for (const auto& [key, value] : best_actor_.buffers) {
      archive.write("evaluation/best_actor/" + key, value, /*is_buffer=*/true);
    }
  }
}

void TrainingEvaluation::load(torch::serialize::InputArchive& archive,
                              const MultiAgentActor& actor) {
  const std::optional<torch::Tensor> rows = try_read_tensor(archive, "evaluation/rows");
  if (!rows) return;  // evaluation was off
  rows_ = rows->item<std::int64_t>();
  last_decisions_ = read_tensor(archive, "evaluation/last_decisions").item<std::int64_t>();
  evaluation_wall_s_ = read_tensor(archive, "evaluation/wall_s").item<double>();
  last_success_.reset();
  if (const auto last = try_read_tensor(archive, "evaluation/last_success")) {
    last_success_ = last->item<double>();
  }
  best_success_.reset();
  best_actor_ = {};
  const std::optional<torch::Tensor> best = try_read_tensor(archive, "evaluation/best_success");
  if (!best) return;
  best_success_ = best->item<double>();
  const auto read_like = [&](const std::string& key, const torch::Tensor& like, bool is_buffer) {
    torch::Tensor value;
    if (!archive.try_read("evaluation/best_actor/" + key, value, is_buffer)) {
      throw std::runtime_error(fmt::format("tensor 'evaluation/best_actor/{}' is missing", key));
    }
    if (value.sizes() != like.sizes()) {
      throw std::runtime_error(
          fmt::format("tensor 'evaluation/best_actor/{}' has shape {} but the actor's is {}", key,
                      fmt::join(value.sizes(), "x"), fmt::join(like.sizes(), "x")));
    }
    return value;
  };
  for (const auto& item : actor->named_parameters()) {
    best_actor_.parameters.emplace_back(item.key(), read_like(item.key(), item.value(), false));
  }
  for (const auto& item : actor->named_buffers()) {
    best_actor_.buffers.emplace_back(item.key(), read_like(item.key(), item.value(), true));
  }
}

}  // namespace auvtrack::rl
