#include "rl/trainer.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "core/atomic_file.h"
#include "core/progress.h"
#include "env/vector_env.h"
#include "rl/episode_log.h"
#include "rl/learned_policy.h"
#include "rl/learning_reward.h"
#include "rl/maddpg.h"
#include "rl/mappo.h"
#include "rl/masac.h"
#include "rl/run_files.h"
#include "rl/torch_threads.h"

namespace auvtrack::rl {

namespace {

std::atomic<bool> g_stop_requested{false};

// One team critic head (Eq. 15) unless the learner or the scenario splits the reward.
bool learns_team_reward(const RunConfig& run) {
  return run.train.reward_decomposition == RewardDecomposition::kScenario &&
         run.scenario.reward.mode == RewardMode::kTeam;
}

extern "C" void handle_stop_signal(int) { g_stop_requested.store(true); }

std::unique_ptr<OffPolicyAgent> make_agent(const RunConfig& run, const TrackingEnv& env,
                                           int reward_heads) {
  const std::uint64_t seed = derive_seed(run.seed, 0x6167656e74ULL);  // "agent"
  switch (run.train.algorithm) {
    case Algorithm::kMasac:
      return std::make_unique<Masac>(run.train, env.num_agents(), env.observation_size(),
                                     reward_heads, seed);
    case Algorithm::kMaddpg:
      return std::make_unique<Maddpg>(run.train, env.num_agents(), env.observation_size(),
                                      reward_heads, seed);
    case Algorithm::kMappo:
      break;
  }
  throw std::invalid_argument(
      fmt::format("algorithm '{}' has no off-policy trainer", algorithm_name(run.train.algorithm)));
}

// Everything of one run that lives between steps.
class OffPolicyRun {
 public:
  OffPolicyRun(RunConfig run, std::filesystem::path dir)
      : run_(std::move(run)),
        dir_(std::move(dir)),
        venv_(run_.scenario, run_.train.num_envs, run_.seed, 1),
        buffers_(venv_.allocate_buffers()),
        reward_heads_(learns_team_reward(run_) ? 1 : venv_.num_agents()),
        agent_(make_agent(run_, venv_.env(0), reward_heads_)),
        replay_(run_.train.buffer_size, venv_.num_agents(), venv_.observation_size(), 1,
                reward_heads_),
        rng_(derive_seed(run_.seed, 0x7265706c6179ULL)),  // "replay"
        log_(dir_ / kMetricsFile, venv_.num_envs(), venv_.num_agents()) {
    venv_.bind(buffers_.view());
    venv_.reset();
  }

  TrainSummary train(const TrainOptions& options, bool resumed);
  void load_checkpoint();
  void write_metrics_header() { log_.write_header(); }

 private:
  void act(std::vector<float>& normalised, std::vector<float>& yaw_rates);
  void store_transitions(const std::vector<float>& previous_observations,
                         const std::vector<float>& normalised);
  void run_updates();
  void finish_episode(int k);
  void save_checkpoint();
  double wall_s() const;

  RunConfig run_;
  std::filesystem::path dir_;
  VectorEnv venv_;
  OwnedVectorEnvBuffers buffers_;
  int reward_heads_;
  std::unique_ptr<OffPolicyAgent> agent_;
  ReplayBuffer replay_;
  Rng rng_;  // warm-up actions and replay sampling

  std::int64_t env_steps_ = 0;
  std::int64_t updates_ = 0;
  double update_debt_ = 0.0;
  int episodes_ = 0;
  double wall_offset_s_ = 0.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  EpisodeLog log_;
  UpdateStats stat_sums_;  // loss sums over the current episode's updates
  int stat_count_ = 0;
};

double OffPolicyRun::wall_s() const {
  return wall_offset_s_ +
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void OffPolicyRun::act(std::vector<float>& normalised, std::vector<float>& yaw_rates) {
  const int n = venv_.num_envs() * venv_.num_agents();
  if (env_steps_ < run_.train.warmup_steps) {
    for (int k = 0; k < n; ++k) normalised[k] = static_cast<float>(rng_.uniform(-1.0, 1.0));
  } else {
    const torch::Tensor obs = torch::from_blob(
        buffers_.observations.data(),
        {venv_.num_envs(), venv_.num_agents(), venv_.observation_size()}, torch::kFloat);
    const torch::Tensor a = agent_->act(obs, /*explore=*/true).contiguous();
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + n, normalised.begin());
  }
  const double lo = run_.scenario.auv.yaw_rate_min_radps, hi = run_.scenario.auv.yaw_rate_max_radps;
  for (int k = 0; k < n; ++k) {
    yaw_rates[k] = static_cast<float>(denormalise_action(normalised[k], lo, hi));
  }
}

void OffPolicyRun::store_transitions(const std::vector<float>& previous_observations,
                                     const std::vector<float>& normalised) {
  const int n = venv_.num_envs(), agents = venv_.num_agents();
  const std::size_t obs_stride = static_cast<std::size_t>(agents) * venv_.observation_size();
  std::vector<float> rewards(static_cast<std::size_t>(n) * reward_heads_);
  std::vector<float> terminals(n);
  std::vector<float> next(buffers_.observations.size());
  for (int k = 0; k < n; ++k) {
    learning_rewards(run_.train, run_.scenario, buffers_, k, agents, reward_heads_,
                     &rewards[k * reward_heads_]);
    const bool done = buffers_.terminations[k] > 0.0f || buffers_.truncations[k] > 0.0f;
    const float* next_obs = done ? &buffers_.final_observations[k * obs_stride]
                                 : &buffers_.observations[k * obs_stride];
    std::copy(next_obs, next_obs + obs_stride, next.begin() + k * obs_stride);
    bool terminal = buffers_.terminations[k] > 0.0f;
    if (terminal && run_.train.bootstrap_on_arena_exit && venv_.finished_episode(k) &&
        venv_.finished_episode(k)->left_arena) {
      terminal = false;
    }
    terminals[k] = terminal ? 1.0f : 0.0f;
  }
  replay_.add(n, previous_observations.data(), normalised.data(), rewards.data(), next.data(),
              terminals.data());
}

void OffPolicyRun::run_updates() {
  if (env_steps_ < run_.train.warmup_steps || replay_.size() < run_.train.batch_size) return;
  update_debt_ += venv_.num_envs() * run_.train.updates_per_step;
  while (update_debt_ >= 1.0) {
    update_debt_ -= 1.0;
    const UpdateStats stats = agent_->update(replay_.sample(run_.train.batch_size, rng_));
    ++updates_;
    for (const auto& [name, value] : stats) {
      if (!std::isfinite(value)) {
        throw std::runtime_error(fmt::format(
            "{} became {} at update {} (env step {}); stopped. The last good checkpoint in '{}' "
            "is kept",
            name, value, updates_, env_steps_, dir_.string()));
      }
      stat_sums_[name] += value;
    }
    ++stat_count_;
  }
}

void OffPolicyRun::finish_episode(int k) {
  ++episodes_;
  UpdateStats means;
  for (const auto& [name, sum] : stat_sums_) means[name] = sum / std::max(1, stat_count_);
  log_.finish(k, *venv_.finished_episode(k), episodes_, env_steps_, updates_, means, wall_s());
  stat_sums_.clear();
  stat_count_ = 0;
}

void OffPolicyRun::save_checkpoint() {
  torch::serialize::OutputArchive archive;
  write_header(archive, training_header(run_, venv_.env(0)));
  agent_->save(archive);
  replay_.save(archive);
  const auto& rng_state = rng_.state();
  archive.write("trainer/rng",
                torch::tensor(std::vector<std::int64_t>(rng_state.begin(), rng_state.end())));
  archive.write("trainer/env_steps", torch::tensor(env_steps_));
  archive.write("trainer/updates", torch::tensor(updates_));
  archive.write("trainer/update_debt", torch::tensor(update_debt_, torch::kDouble));
  archive.write("trainer/episodes", torch::tensor(static_cast<std::int64_t>(episodes_)));
  archive.write("trainer/wall_s", torch::tensor(wall_s(), torch::kDouble));
  save_env_seeds(archive, venv_);
  save_archive_atomically(archive, dir_ / kCheckpointFile);

  torch::serialize::OutputArchive policy;
  write_header(policy, policy_header(run_, venv_.env(0)));
  save_module(policy, "actor", *agent_->actor());
  save_archive_atomically(policy, dir_ / kPolicyFile);
}

void OffPolicyRun::load_checkpoint() {
  const std::filesystem::path path = dir_ / kCheckpointFile;
  torch::serialize::InputArchive archive;
  load_archive(archive, path);
  check_header(archive, training_header(run_, venv_.env(0)), path);
  try {
    agent_->load(archive);
    replay_.load(archive);
    auto read_int = [&](const char* key) {
      torch::Tensor t;
      archive.read(key, t);
      return t;
    };
    const torch::Tensor rng_state = read_int("trainer/rng");
    std::array<std::uint64_t, 4> state{};
    for (int k = 0; k < 4; ++k)
      state[k] = static_cast<std::uint64_t>(rng_state[k].item<std::int64_t>());
    rng_.set_state(state);
    env_steps_ = read_int("trainer/env_steps").item<std::int64_t>();
    updates_ = read_int("trainer/updates").item<std::int64_t>();
    update_debt_ = read_int("trainer/update_debt").item<double>();
    episodes_ = static_cast<int>(read_int("trainer/episodes").item<std::int64_t>());
    wall_offset_s_ = read_int("trainer/wall_s").item<double>();
    restore_env_seeds(archive, venv_);
  } catch (const c10::Error& e) {
    std::string reason = e.what();
    if (const auto nl = reason.find('\n'); nl != std::string::npos) reason.resize(nl);
    throw std::runtime_error(fmt::format("checkpoint '{}' is damaged: {}", path.string(), reason));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("checkpoint '{}': {}", path.string(), e.what()));
  }
  log_.keep_rows(episodes_);
}

TrainSummary OffPolicyRun::train(const TrainOptions& options, bool resumed) {
  const TrainConfig& c = run_.train;
  const int max_episodes = options.episodes.value_or(c.episodes);
  const std::int64_t max_steps = options.total_steps.value_or(c.total_steps);
  log_.open(env_steps_, wall_offset_s_);

  const int n = venv_.num_envs() * venv_.num_agents();
  std::vector<float> normalised(n), yaw_rates(n), previous(buffers_.observations.size());
  ProgressReporter progress("episode", max_episodes, options.force_plain_progress);
  TrainSummary summary;
  start_ = std::chrono::steady_clock::now();
  (void)resumed;
  while (episodes_ < max_episodes && (max_steps == 0 || env_steps_ < max_steps)) {
    if (g_stop_requested.load()) {
      summary.interrupted = true;
      break;
    }
    act(normalised, yaw_rates);
    previous = buffers_.observations;
    venv_.step(yaw_rates.data());
    env_steps_ += venv_.num_envs();
    agent_->on_env_steps(env_steps_);
    store_transitions(previous, normalised);
    log_.add_step(buffers_);
    run_updates();
    for (int k = 0; k < venv_.num_envs(); ++k) {
      if (!venv_.finished_episode(k)) continue;
      finish_episode(k);
      if (episodes_ % c.checkpoint_every == 0) save_checkpoint();
    }
    if (env_steps_ % 50 == 0 || !progress.interactive()) {
      progress.update(episodes_, log_.status(env_steps_, wall_s()));
    }
  }
  save_checkpoint();
  summary.episodes = episodes_;
  summary.env_steps = env_steps_;
  summary.updates = updates_;
  summary.wall_s = wall_s();
  progress.finish(
      fmt::format("{} after {} episodes, {} env steps, {} updates, {}; checkpoint in '{}'",
                  summary.interrupted ? "interrupted: saved" : "finished", episodes_, env_steps_,
                  updates_, ProgressReporter::format_duration(summary.wall_s), dir_.string()));
  return summary;
}

}  // namespace

void request_stop() { g_stop_requested.store(true); }
bool stop_requested() { return g_stop_requested.load(); }

void install_stop_handlers() {
  std::signal(SIGINT, handle_stop_signal);
  std::signal(SIGTERM, handle_stop_signal);
}

TrainSummary train_new_run(RunConfig run, const std::filesystem::path& run_dir,
                           const TrainOptions& options) {
  configure_single_threaded_math();
  g_stop_requested.store(false);
  if (options.total_steps) run.train.total_steps = *options.total_steps;
  if (options.episodes) run.train.episodes = *options.episodes;
  validate_train_config(run.train);
  apply_learner_observation(run.train, run.scenario);
  if (run.train.algorithm == Algorithm::kMappo) {
    return train_mappo_new_run(run, run_dir, options.force_plain_progress, g_stop_requested);
  }
  if (std::filesystem::exists(run_dir / kConfigFile)) {
    throw std::runtime_error(
        fmt::format("'{}' already holds a run; use --resume to continue it or choose another --out",
                    run_dir.string()));
  }
  std::filesystem::create_directories(run_dir);
  torch::manual_seed(static_cast<std::uint64_t>(derive_seed(run.seed, 0x696e6974ULL)));  // "init"
  OffPolicyRun loop(run, run_dir);
  write_file_atomically(run_dir / kConfigFile, run_config_to_toml(run));
  loop.write_metrics_header();
  return loop.train(TrainOptions{std::nullopt, std::nullopt, options.force_plain_progress}, false);
}

TrainSummary resume_run(const std::filesystem::path& run_dir, const TrainOptions& options) {
  configure_single_threaded_math();
  g_stop_requested.store(false);
  RunConfig run = read_run_config(run_dir);
  if (options.total_steps) run.train.total_steps = *options.total_steps;
  if (options.episodes) run.train.episodes = *options.episodes;
  validate_train_config(run.train);
  if (run.train.algorithm == Algorithm::kMappo) {
    return resume_mappo_run(run, run_dir, options.force_plain_progress, g_stop_requested);
  }
  torch::manual_seed(static_cast<std::uint64_t>(derive_seed(run.seed, 0x696e6974ULL)));
  OffPolicyRun loop(run, run_dir);
  loop.load_checkpoint();
  write_file_atomically(run_dir / kConfigFile, run_config_to_toml(run));
  return loop.train(TrainOptions{std::nullopt, std::nullopt, options.force_plain_progress}, true);
}

}  // namespace auvtrack::rl
