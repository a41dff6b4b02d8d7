// MAPPO, read top to bottom: the value normaliser, the agent (acting, one PPO update over a
// rollout batch, its checkpoint state), then the on-policy training loop (rollouts from the
// vectorized env, GAE, metrics rows, checkpoints, resume) and its two entry points.
#include "rl/mappo.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "core/atomic_file.h"
#include "core/progress.h"
#include "env/vector_env.h"
#include "rl/checkpoint.h"
#include "rl/episode_log.h"
#include "rl/learned_policy.h"
#include "rl/learning_reward.h"
#include "rl/run_files.h"

namespace auvtrack::rl {

// ---------------------------------------------------------------------------------------------
// Value normalisation

ValueNormalizer::ValueNormalizer(int heads)
    : mean_(torch::zeros({heads}, torch::kDouble)), m2_(torch::zeros({heads}, torch::kDouble)) {}

void ValueNormalizer::update(const torch::Tensor& targets) {
  const torch::Tensor x = targets.to(torch::kDouble).reshape({-1, mean_.size(0)});
  const double n = static_cast<double>(x.size(0));
  if (n == 0.0) return;
  // Chan et al.'s parallel update of (count, mean, M2).
  const torch::Tensor batch_mean = x.mean(0);
  const torch::Tensor batch_m2 = (x - batch_mean).pow(2).sum(0);
  const double total = count_ + n;
  const torch::Tensor delta = batch_mean - mean_;
  mean_ = mean_ + delta * (n / total);
  m2_ = m2_ + batch_m2 + delta.pow(2) * (count_ * n / total);
  count_ = total;
}

torch::Tensor ValueNormalizer::std_() const {
  if (count_ == 0.0) return torch::ones_like(mean_);
  return (m2_ / count_).clamp_min(kMinVariance).sqrt();
}

torch::Tensor ValueNormalizer::normalize(const torch::Tensor& x) const {
  return ((x.to(torch::kDouble) - mean_) / std_()).to(x.scalar_type());
}

torch::Tensor ValueNormalizer::denormalize(const torch::Tensor& x) const {
  return (x.to(torch::kDouble) * std_() + mean_).to(x.scalar_type());
}

void ValueNormalizer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("value_norm/count", torch::tensor(count_, torch::kDouble));
  archive.write("value_norm/mean", mean_);
  archive.write("value_norm/m2", m2_);
}

void ValueNormalizer::load(torch::serialize::InputArchive& archive) {
  torch::Tensor count, mean, m2;
  archive.read("value_norm/count", count);
  archive.read("value_norm/mean", mean);
  archive.read("value_norm/m2", m2);
  if (mean.sizes() != mean_.sizes() || m2.sizes() != m2_.sizes()) {
    throw std::runtime_error("value_norm has the wrong number of heads");
  }
  count_ = count.item<double>();
  mean_ = mean.to(torch::kDouble).clone();
  m2_ = m2.to(torch::kDouble).clone();
}

// ---------------------------------------------------------------------------------------------
// The agent

Mappo::Mappo(const TrainConfig& config, int num_agents, int observation_size, int state_size,
             int reward_heads, std::uint64_t seed)
    : config_(config),
      num_agents_(num_agents),
      reward_heads_(reward_heads),
      generator_(at::detail::createCPUGenerator(seed)),
      actor_(make_actor(config, num_agents, observation_size, true)),
      critic_(state_size, config.hidden_sizes, reward_heads),
      value_norm_(reward_heads) {
  std::vector<torch::Tensor> parameters = actor_->parameters();
  for (const auto& p : critic_->parameters()) parameters.push_back(p);
  optimizer_ = std::make_unique<torch::optim::Adam>(
      parameters, torch::optim::AdamOptions(config.ppo_lr).eps(1e-5));
}

Mappo::Decision Mappo::act(const torch::Tensor& observations, const torch::Tensor& states) {
  torch::NoGradGuard no_grad;
  auto [mean, log_std] = actor_->heads(observations);
  const torch::Tensor noise = torch::randn(mean.sizes(), generator_);
  const torch::Tensor z = mean + log_std.exp() * noise;
  return {z, torch::tanh(z), squashed_gaussian_log_prob(z, mean, log_std),
          critic_->forward(states)};
}

torch::Tensor Mappo::value(const torch::Tensor& states) {
  torch::NoGradGuard no_grad;
  return value_norm_.denormalize(critic_->forward(states));
}

torch::Tensor Mappo::denormalize(const torch::Tensor& raw_values) const {
  return value_norm_.denormalize(raw_values);
}

torch::Tensor Mappo::log_prob(const torch::Tensor& observations, const torch::Tensor& pre_squash) {
  auto [mean, log_std] = actor_->heads(observations);
  return squashed_gaussian_log_prob(pre_squash, mean, log_std);
}

UpdateStats Mappo::update(PpoBatch batch,
                          const std::function<void(const UpdateStats&)>& after_step) {
  const std::int64_t samples = batch.observations.size(0);
  value_norm_.update(batch.returns);
  const torch::Tensor targets = value_norm_.normalize(batch.returns);
  const torch::Tensor advantages =
      (batch.advantages - batch.advantages.mean()) /
      ((batch.advantages - batch.advantages.mean()).pow(2).mean().sqrt() + 1e-8);
  const double half_log_two_pi_e = 0.5 * std::log(2.0 * M_PI * M_E);
  const double clip = config_.clip_ratio;
  const std::int64_t parts = config_.minibatches;

  UpdateStats sums;
  double ratio_error_first = 0.0;
  int steps = 0;
  for (int epoch = 0; epoch < config_.ppo_epochs; ++epoch) {
    const torch::Tensor order = torch::randperm(samples, generator_, torch::kLong);
    for (std::int64_t part = 0; part < parts; ++part) {
      const std::int64_t begin = part * samples / parts, end = (part + 1) * samples / parts;
      const torch::Tensor index = order.slice(0, begin, end);
      const auto b = end - begin;

      // Clipped surrogate on each agent's ratio.
      auto [mean, log_std] = actor_->heads(batch.observations.index_select(0, index));
      const torch::Tensor log_prob =
          squashed_gaussian_log_prob(batch.pre_squash.index_select(0, index), mean, log_std);
      const torch::Tensor log_ratio = log_prob - batch.log_probs.index_select(0, index);
      const torch::Tensor ratio = log_ratio.exp();  // [b, L]
      torch::Tensor advantage = advantages.index_select(0, index);
      if (reward_heads_ == 1) advantage = advantage.expand({b, num_agents_});
      const torch::Tensor surrogate =
          torch::min(ratio * advantage, ratio.clamp(1.0 - clip, 1.0 + clip) * advantage);
      const torch::Tensor policy_loss = -surrogate.mean();
      const torch::Tensor entropy = (log_std + half_log_two_pi_e).sum(-1).mean();

      // Value regression on normalised targets, optionally clipped around the old prediction.
      const torch::Tensor v = critic_->forward(batch.states.index_select(0, index));
      const torch::Tensor target = targets.index_select(0, index);
      torch::Tensor value_loss;
      if (config_.value_clip > 0.0) {
        const torch::Tensor v_old = batch.raw_values.index_select(0, index);
        const torch::Tensor v_clipped =
            v_old + (v - v_old).clamp(-config_.value_clip, config_.value_clip);
        value_loss = 0.5 * torch::max((v - target).pow(2), (v_clipped - target).pow(2)).mean();
      } else {
        value_loss = 0.5 * (v - target).pow(2).mean();
      }

      const torch::Tensor loss =
          policy_loss - config_.entropy_coef * entropy + config_.value_coef * value_loss;
      optimizer_->zero_grad();
      loss.backward();
      clip_gradients(actor_->parameters(), config_.grad_clip_norm);
      clip_gradients(critic_->parameters(), config_.grad_clip_norm);
      optimizer_->step();

      torch::NoGradGuard no_grad;
      if (epoch == 0 && part == 0) ratio_error_first = (ratio - 1.0).abs().max().item<double>();
      const UpdateStats stats = {
          {"actor_loss", policy_loss.item<double>()},
          {"critic_loss", value_loss.item<double>()},
          {"entropy", entropy.item<double>()},
          {"approx_kl", ((ratio - 1.0) - log_ratio).mean().item<double>()},
          {"clip_fraction", ((ratio - 1.0).abs() > clip).to(torch::kFloat).mean().item<double>()},
      };
      if (after_step) after_step(stats);
      for (const auto& [name, value] : stats) sums[name] += value;
      ++steps;
    }
  }
  for (auto& [name, value] : sums) value /= steps;
  sums["ratio_error_first"] = ratio_error_first;
  return sums;
}

void Mappo::save(torch::serialize::OutputArchive& archive) {
  save_module(archive, "actor", *actor_);
  save_module(archive, "critic", *critic_);
  value_norm_.save(archive);
  save_optimizer(archive, "optimizer", *optimizer_);
  archive.write("generator", generator_.get_state());
}

void Mappo::load(torch::serialize::InputArchive& archive) {
  load_module(archive, "actor", *actor_);
  load_module(archive, "critic", *critic_);
  value_norm_.load(archive);
  load_optimizer(archive, "optimizer", *optimizer_);
  torch::Tensor state;
  archive.read("generator", state);
  generator_.set_state(state);
}

// ---------------------------------------------------------------------------------------------
// The training loop

namespace {

// One team value head (Eq. 15) unless the learner or the scenario splits the reward (the same
// rule as trainer.cpp's).
bool learns_team_reward(const RunConfig& run) {
  return run.train.reward_decomposition == RewardDecomposition::kScenario &&
         run.scenario.reward.mode == RewardMode::kTeam;
}

// Everything of one MAPPO run that lives between steps.
class MappoRun {
 public:
  MappoRun(RunConfig run, std::filesystem::path dir)
      : run_(std::move(run)),
        dir_(std::move(dir)),
        venv_(run_.scenario, run_.train.num_envs, run_.seed, 1),
        buffers_(venv_.allocate_buffers()),
        reward_heads_(learns_team_reward(run_) ? 1 : venv_.num_agents()),
        agent_(run_.train, venv_.num_agents(), venv_.observation_size(), venv_.state_size(),
               reward_heads_, derive_seed(run_.seed, 0x6167656e74ULL)),  // "agent"
        rollout_(run_.train.rollout_steps, venv_.num_envs(), venv_.num_agents(),
                 venv_.observation_size(), venv_.state_size(), reward_heads_),
        log_(dir_ / kMetricsFile, venv_.num_envs(), venv_.num_agents()) {
    venv_.bind(buffers_.view());
    venv_.reset();
  }

  TrainSummary train(bool force_plain_progress, const std::atomic<bool>& stop);
  void load_checkpoint();
  void write_metrics_header() { log_.write_header(); }

 private:
  torch::Tensor observations_tensor() {
    return torch::from_blob(buffers_.observations.data(),
                            {venv_.num_envs(), venv_.num_agents(), venv_.observation_size()},
                            torch::kFloat);
  }
  torch::Tensor states_tensor(std::vector<float>& states) {
    return torch::from_blob(states.data(), {venv_.num_envs(), venv_.state_size()}, torch::kFloat);
  }
  void collect_step();
  void update();
  void finish_episode(int k);
  void save_checkpoint();
  double wall_s() const;

  RunConfig run_;
  std::filesystem::path dir_;
  VectorEnv venv_;
  OwnedVectorEnvBuffers buffers_;
  int reward_heads_;
  Mappo agent_;
  RolloutBuffer rollout_;

  std::int64_t env_steps_ = 0;
  std::int64_t updates_ = 0;   // gradient steps
  std::int64_t rollouts_ = 0;  // update cycles
  int episodes_ = 0;
  double wall_offset_s_ = 0.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  EpisodeLog log_;
  UpdateStats last_stats_;  // means of the most recent update cycle
};

double MappoRun::wall_s() const {
  return wall_offset_s_ +
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void MappoRun::collect_step() {
  const int n = venv_.num_envs(), agents = venv_.num_agents();
  const Mappo::Decision d = agent_.act(observations_tensor(), states_tensor(buffers_.states));
  rollout_.add_decision(buffers_.observations.data(), buffers_.states.data(), d.pre_squash,
                        d.log_prob, d.raw_value);
  const torch::Tensor action = d.action.contiguous();
  const float* a = action.data_ptr<float>();
  std::vector<float> yaw_rates(static_cast<std::size_t>(n) * agents);
  const double lo = run_.scenario.auv.yaw_rate_min_radps, hi = run_.scenario.auv.yaw_rate_max_radps;
  for (std::size_t k = 0; k < yaw_rates.size(); ++k) {
    yaw_rates[k] = static_cast<float>(denormalise_action(a[k], lo, hi));
  }
  venv_.step(yaw_rates.data());
  env_steps_ += n;

  // The learning reward, exactly as the off-policy trainer's store_transitions makes it.
  std::vector<float> rewards(static_cast<std::size_t>(n) * reward_heads_);
  std::vector<float> dones(n), bootstrapped(n);
  bool any_bootstrapped = false;
  for (int k = 0; k < n; ++k) {
    learning_rewards(run_.train, run_.scenario, buffers_, k, agents, reward_heads_,
                     &rewards[k * reward_heads_]);
    const bool done = buffers_.terminations[k] > 0.0f || buffers_.truncations[k] > 0.0f;
    bool terminal = buffers_.terminations[k] > 0.0f;
    if (terminal && run_.train.bootstrap_on_arena_exit && venv_.finished_episode(k) &&
        venv_.finished_episode(k)->left_arena) {
      terminal = false;
    }
    dones[k] = done ? 1.0f : 0.0f;
    bootstrapped[k] = done && !terminal ? 1.0f : 0.0f;
    any_bootstrapped = any_bootstrapped || bootstrapped[k] > 0.0f;
  }
  // Truncated (and bootstrapped arena-exit) ends continue from V(final state).
  torch::Tensor bootstrap = torch::zeros({n, reward_heads_});
  if (any_bootstrapped) {
    const torch::Tensor mask = torch::from_blob(bootstrapped.data(), {n, 1}, torch::kFloat);
    bootstrap = agent_.value(states_tensor(buffers_.final_states)) * mask;
  }
  rollout_.set_outcome(rewards.data(), dones.data(), bootstrap);
}

void MappoRun::update() {
  const TrainConfig& c = run_.train;
  const torch::Tensor last_values = agent_.value(states_tensor(buffers_.states));
  const GaeResult gae =
      compute_gae(rollout_.rewards(), agent_.denormalize(rollout_.raw_values()), rollout_.dones(),
                  rollout_.bootstrap_values(), last_values, c.gamma, c.gae_lambda);
  const std::int64_t samples = std::int64_t{rollout_.size()} * venv_.num_envs();
  PpoBatch batch{
      rollout_.observations().reshape({samples, venv_.num_agents(), venv_.observation_size()}),
      rollout_.states().reshape({samples, venv_.state_size()}),
      rollout_.pre_squash().reshape({samples, venv_.num_agents(), 1}),
      rollout_.log_probs().reshape({samples, venv_.num_agents()}),
      rollout_.raw_values().reshape({samples, reward_heads_}),
      gae.advantages.reshape({samples, reward_heads_}),
      gae.returns.reshape({samples, reward_heads_}),
  };
  ++rollouts_;
  last_stats_ = agent_.update(std::move(batch), [&](const UpdateStats& stats) {
    ++updates_;
    for (const auto& [name, value] : stats) {
      if (!std::isfinite(value)) {
        throw std::runtime_error(fmt::format(
            "{} became {} at update {} (PPO update cycle {}, env step {}); stopped. The last good "
            "checkpoint in '{}' is kept",
            name, value, updates_, rollouts_, env_steps_, dir_.string()));
      }
    }
  });
  rollout_.clear();
}

void MappoRun::finish_episode(int k) {
  ++episodes_;
  log_.finish(k, *venv_.finished_episode(k), episodes_, env_steps_, updates_, last_stats_,
              wall_s());
}

void MappoRun::save_checkpoint() {
  torch::serialize::OutputArchive archive;
  write_header(archive, training_header(run_, venv_.env(0)));
  agent_.save(archive);
  rollout_.save(archive);
  archive.write("trainer/env_steps", torch::tensor(env_steps_));
  archive.write("trainer/updates", torch::tensor(updates_));
  archive.write("trainer/rollouts", torch::tensor(rollouts_));
  archive.write("trainer/episodes", torch::tensor(static_cast<std::int64_t>(episodes_)));
  archive.write("trainer/wall_s", torch::tensor(wall_s(), torch::kDouble));
  // The last cycle's stats as [present, actor_loss, critic_loss, entropy].
  std::vector<double> stats = {last_stats_.empty() ? 0.0 : 1.0};
  for (const char* name : {"actor_loss", "critic_loss", "entropy"}) {
    const auto it = last_stats_.find(name);
    stats.push_back(it == last_stats_.end() ? 0.0 : it->second);
  }
  archive.write("trainer/last_stats", torch::tensor(stats, torch::kDouble));
  // V(current state) of every copy: the bootstrap of a copy that is mid-episode now and will
  // restart its episode on resume.
  archive.write("trainer/cut_values", agent_.value(states_tensor(buffers_.states)));
  save_env_seeds(archive, venv_);
  save_archive_atomically(archive, dir_ / kCheckpointFile);

  torch::serialize::OutputArchive policy;
  write_header(policy, policy_header(run_, venv_.env(0)));
  save_module(policy, "actor", *agent_.actor());
  save_archive_atomically(policy, dir_ / kPolicyFile);
}

void MappoRun::load_checkpoint() {
  const std::filesystem::path path = dir_ / kCheckpointFile;
  torch::serialize::InputArchive archive;
  load_archive(archive, path);
  check_header(archive, training_header(run_, venv_.env(0)), path);
  try {
    agent_.load(archive);
    rollout_.load(archive);
    auto read = [&](const char* key) {
      torch::Tensor t;
      archive.read(key, t);
      return t;
    };
    env_steps_ = read("trainer/env_steps").item<std::int64_t>();
    updates_ = read("trainer/updates").item<std::int64_t>();
    rollouts_ = read("trainer/rollouts").item<std::int64_t>();
    episodes_ = static_cast<int>(read("trainer/episodes").item<std::int64_t>());
    wall_offset_s_ = read("trainer/wall_s").item<double>();
    const torch::Tensor stats = read("trainer/last_stats");
    if (stats.numel() != 4) throw std::runtime_error("trainer/last_stats has the wrong size");
    last_stats_.clear();
    if (stats[0].item<double>() > 0.0) {
      last_stats_["actor_loss"] = stats[1].item<double>();
      last_stats_["critic_loss"] = stats[2].item<double>();
      last_stats_["entropy"] = stats[3].item<double>();
    }
    const torch::Tensor cut_values = read("trainer/cut_values");
    if (cut_values.dim() != 2 || cut_values.size(0) != venv_.num_envs() ||
        cut_values.size(1) != reward_heads_) {
      throw std::runtime_error("the env seed state is for another num_envs");
    }
    restore_env_seeds(archive, venv_);
    // Copies whose episode had not just ended restart it: their trajectory stops here.
    if (rollout_.size() > 0) {
      const torch::Tensor last_dones = rollout_.dones()[rollout_.size() - 1];
      for (int k = 0; k < venv_.num_envs(); ++k) {
        if (last_dones[k].item<float>() == 0.0f) rollout_.cut(k, cut_values[k]);
      }
    }
  } catch (const c10::Error& e) {
    std::string reason = e.what();
    if (const auto nl = reason.find('\n'); nl != std::string::npos) reason.resize(nl);
    throw std::runtime_error(fmt::format("checkpoint '{}' is damaged: {}", path.string(), reason));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("checkpoint '{}': {}", path.string(), e.what()));
  }
  log_.keep_rows(episodes_);
}

TrainSummary MappoRun::train(bool force_plain_progress, const std::atomic<bool>& stop) {
  const TrainConfig& c = run_.train;
  const int max_episodes = c.episodes;
  const std::int64_t max_steps = c.total_steps;
  log_.open(env_steps_, wall_offset_s_);

  ProgressReporter progress("episode", max_episodes, force_plain_progress);
  TrainSummary summary;
  start_ = std::chrono::steady_clock::now();
  while (episodes_ < max_episodes && (max_steps == 0 || env_steps_ < max_steps)) {
    if (stop.load()) {
      summary.interrupted = true;
      break;
    }
    collect_step();
    log_.add_step(buffers_);
    // The update runs as soon as the rollout is full, before this step's episode rows and
    // checkpoints: a checkpoint never holds a full rollout.
    if (rollout_.full()) update();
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
  progress.finish(fmt::format(
      "{} after {} episodes, {} env steps, {} updates ({} PPO cycles), {}; checkpoint "
      "in '{}'",
      summary.interrupted ? "interrupted: saved" : "finished", episodes_, env_steps_, updates_,
      rollouts_, ProgressReporter::format_duration(summary.wall_s), dir_.string()));
  return summary;
}

}  // namespace

TrainSummary train_mappo_new_run(const RunConfig& run, const std::filesystem::path& run_dir,
                                 bool force_plain_progress, const std::atomic<bool>& stop) {
  if (std::filesystem::exists(run_dir / kConfigFile)) {
    throw std::runtime_error(
        fmt::format("'{}' already holds a run; use --resume to continue it or choose another --out",
                    run_dir.string()));
  }
  std::filesystem::create_directories(run_dir);
  torch::manual_seed(static_cast<std::uint64_t>(derive_seed(run.seed, 0x696e6974ULL)));  // "init"
  MappoRun loop(run, run_dir);
  write_file_atomically(run_dir / kConfigFile, run_config_to_toml(run));
  loop.write_metrics_header();
  return loop.train(force_plain_progress, stop);
}

TrainSummary resume_mappo_run(const RunConfig& run, const std::filesystem::path& run_dir,
                              bool force_plain_progress, const std::atomic<bool>& stop) {
  torch::manual_seed(static_cast<std::uint64_t>(derive_seed(run.seed, 0x696e6974ULL)));
  MappoRun loop(run, run_dir);
  loop.load_checkpoint();
  write_file_atomically(run_dir / kConfigFile, run_config_to_toml(run));
  return loop.train(force_plain_progress, stop);
}

}  // namespace auvtrack::rl
