// The training run, read top to bottom: seeds and stop signal, the run's state, the two ways of
// learning from the env (off-policy replay, on-policy rollouts), the loop, checkpoints, and
// the new-run and resume entry points.
#include "rl/training_run.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <stdexcept>
#include <string_view>

#include "config/scenario_loader.h"
#include "core/directory_lock.h"
#include "core/progress.h"
#include "core/rng.h"
#include "env/vector_env.h"
#include "rl/checkpoint.h"
#include "rl/episode_log.h"
#include "rl/learned_policy.h"
#include "rl/learners.h"
#include "rl/learning_reward.h"
#include "rl/run_files.h"
#include "rl/torch_threads.h"
#include "rl/trainer.h"
#include "rl/training_evaluation.h"

namespace auvtrack::rl {

// ---------------------------------------------------------------------------------------------
// Seeds and the stop signal

namespace {

// A stream's salt is its name as big-endian ASCII ("init" = 0x696e6974).
constexpr std::uint64_t salt_of(std::string_view name) {
  std::uint64_t salt = 0;
  for (char c : name) salt = (salt << 8) | static_cast<unsigned char>(c);
  return salt;
}

struct NamedStream {
  SeedStream stream;
  std::string_view name;
};
constexpr NamedStream kSeedStreams[] = {
    {SeedStream::kNetworkInit, "init"},
    {SeedStream::kAgent, "agent"},
    {SeedStream::kReplay, "replay"},
    {SeedStream::kEpisodeStart, "start"},
};

std::atomic<bool> g_stop_requested{false};
extern "C" void handle_stop_signal(int) { g_stop_requested.store(true); }

}  // namespace

std::uint64_t stream_seed(std::uint64_t run_seed, SeedStream stream) {
  for (const NamedStream& s : kSeedStreams) {
    if (s.stream == stream) return derive_seed(run_seed, salt_of(s.name));
  }
  throw std::logic_error("a seed stream without a salt");
}

void request_stop() { g_stop_requested.store(true); }
bool stop_requested() { return g_stop_requested.load(); }

void install_stop_handlers() {
  std::signal(SIGINT, handle_stop_signal);
  std::signal(SIGTERM, handle_stop_signal);
}

// ---------------------------------------------------------------------------------------------
// The run's state

// Named, not anonymous: TrainingRun::State holds them.
namespace learning_kinds {

// What one env decision means for learning, per copy k.
struct StepOutcome {
  std::vector<float> rewards;    // [N·H] learning rewards
  std::vector<float> dones;      // [N] 1 where the episode ended
  std::vector<float> terminals;  // [N] 1 where it ended without a bootstrap
};

class Learning;

}  // namespace learning_kinds
using learning_kinds::Learning;
using learning_kinds::StepOutcome;

struct TrainingRun::State {
  State(RunConfig run_config, std::filesystem::path run_dir, std::unique_ptr<DirectoryLock> lock,
        bool plain_progress);

  // One team critic head (Eq. 15) unless the learner or the scenario splits the reward.
  static int reward_heads_of(const RunConfig& run, int num_agents) {
    const bool team = run.train.reward_decomposition == RewardDecomposition::kScenario &&
                      run.scenario.reward.mode == RewardMode::kTeam;
    return team ? 1 : num_agents;
  }
  torch::Tensor observations_tensor() {
    return torch::from_blob(buffers.observations.data(),
                            {venv.num_envs(), venv.num_agents(), venv.observation_size()},
                            torch::kFloat);
  }
  torch::Tensor states_tensor(std::vector<float>& states) {
    return torch::from_blob(states.data(), {venv.num_envs(), venv.state_size()}, torch::kFloat);
  }
  double wall_s() const {
    return wall_offset_s +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  StepOutcome step_outcome() const;
  // Counts one gradient step; stops the run on a non-finite loss.
  void count_gradient_step(const UpdateStats& stats);
  void finish_episode(int k);
  // The start-phase curriculum (TrainConfig::fast_forward_max_decisions) of the episode that
  // has just begun; true when that episode ended within it.
  bool play_episode_start();
  void save_checkpoint();
  void load_checkpoint();
  TrainSummary train();

  RunConfig run;
  std::filesystem::path dir;
  std::unique_ptr<DirectoryLock> lock;  // held for the whole run
  bool plain_progress;
  VectorEnv venv;
  OwnedVectorEnvBuffers buffers;
  int reward_heads;
  std::unique_ptr<Learning> learning;
  EpisodeLog log;
  TrainingEvaluation evaluation;  // train.eval_every > 0: evaluations.csv, best_policy.pt

  std::int64_t env_steps = 0;
  std::int64_t updates = 0;  // gradient steps
  int episodes = 0;
  std::optional<int> checkpoint_episodes;  // episodes covered by checkpoint.pt, once there
  // The curriculum: decisions it played, and whether the episode now beginning (or restarting
  // after a resume) gets its start played: not when the previous one ended within its own, so
  // that a policy that cannot survive the start does not skip episode after episode.
  std::int64_t curriculum_steps = 0;
  bool curriculum_next = true;
  double wall_offset_s = 0.0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

namespace learning_kinds {

using State = TrainingRun::State;

// The part of the loop that depends on the kind of learner.
class Learning {
 public:
  virtual ~Learning() = default;
  // Normalised actions [N·L] in [−1, 1] for the env's current observations.
  virtual void act(State& s, std::vector<float>& normalised) = 0;
  // After the env step: keeps the step for learning and runs the updates that are due.
  virtual void learn(State& s, const std::vector<float>& normalised,
                     const StepOutcome& outcome) = 0;
  // The loss columns of an episode that just ended.
  virtual UpdateStats episode_stats() = 0;
  // The learner, its buffer and its own counters, in the training checkpoint.
  virtual void save(State& s, torch::serialize::OutputArchive& archive) = 0;
  virtual void load(State& s, torch::serialize::InputArchive& archive) = 0;
  virtual MultiAgentActor actor() = 0;
  // The learner's own count beyond the run's ("6 PPO update cycles"), or empty.
  virtual std::string counters() const { return {}; }
};

// ---------------------------------------------------------------------------------------------
// Off-policy: replay, updates at the update-to-data ratio

AgentShape agent_shape(const State& s) {
  return {s.venv.num_agents(),
          s.venv.observation_size(),
          s.venv.state_size(),
          s.reward_heads,
          stream_seed(s.run.seed, SeedStream::kAgent),
          s.venv.action_size()};
}

class OffPolicyLearning final : public Learning {
 public:
  explicit OffPolicyLearning(const State& s)
      : agent_(make_off_policy_agent(s.run.train, agent_shape(s))),
        replay_(s.run.train.buffer_size, s.venv.num_agents(), s.venv.observation_size(),
                s.venv.action_size(), s.reward_heads),
        rng_(stream_seed(s.run.seed, SeedStream::kReplay)) {}

  void act(State& s, std::vector<float>& normalised) override {
    previous_observations_ = s.buffers.observations;
    if (s.env_steps < s.run.train.warmup_steps) {
      for (float& u : normalised) u = static_cast<float>(rng_.uniform(-1.0, 1.0));
      return;
    }
    const torch::Tensor a = agent_->act(s.observations_tensor(), Acting::kExplore).contiguous();
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + normalised.size(), normalised.begin());
  }

  void learn(State& s, const std::vector<float>& normalised, const StepOutcome& outcome) override {
    agent_->on_env_steps(s.env_steps);
    store_transitions(s, normalised, outcome);
    const TrainConfig& c = s.run.train;
    if (s.env_steps < c.warmup_steps || replay_.size() < c.batch_size) return;
    update_debt_ += s.venv.num_envs() * c.updates_per_step;
    while (update_debt_ >= 1.0) {
      update_debt_ -= 1.0;
      const UpdateStats stats = agent_->update(replay_.sample(c.batch_size, rng_));
      s.count_gradient_step(stats);
      for (const auto& [name, value] : stats) {
        stat_sums_[name] += value;
        ++stat_counts_[name];
      }
    }
  }

  UpdateStats episode_stats() override {
    UpdateStats means;
    for (const auto& [name, sum] : stat_sums_) means[name] = sum / stat_counts_[name];
    stat_sums_.clear();
    stat_counts_.clear();
    return means;
  }

  void save(State&, torch::serialize::OutputArchive& archive) override {
    agent_->save(archive);
    replay_.save(archive);
    const auto& rng_state = rng_.state();
    archive.write("trainer/rng",
                  torch::tensor(std::vector<std::int64_t>(rng_state.begin(), rng_state.end())));
    archive.write("trainer/update_debt", torch::tensor(update_debt_, torch::kDouble));
  }

  void load(State&, torch::serialize::InputArchive& archive) override {
    agent_->load(archive);
    replay_.load(archive);
    const torch::Tensor rng_state = read_tensor(archive, "trainer/rng");
    if (rng_state.numel() != 4) throw std::runtime_error("trainer/rng has the wrong size");
    std::array<std::uint64_t, 4> state{};
    for (int k = 0; k < 4; ++k) {
      state[k] = static_cast<std::uint64_t>(rng_state[k].item<std::int64_t>());
    }
    rng_.set_state(state);
    update_debt_ = read_tensor(archive, "trainer/update_debt").item<double>();
  }

  MultiAgentActor actor() override { return agent_->actor(); }

 private:
  // Transitions (o, a, r, o', terminal): o' of an ended episode is its final observation.
  void store_transitions(const State& s, const std::vector<float>& normalised,
                         const StepOutcome& outcome) {
    const int n = s.venv.num_envs();
    const std::size_t stride =
        static_cast<std::size_t>(s.venv.num_agents()) * s.venv.observation_size();
    std::vector<float> next(s.buffers.observations.size());
    for (int k = 0; k < n; ++k) {
      const float* next_obs = outcome.dones[k] > 0.0f ? &s.buffers.final_observations[k * stride]
                                                      : &s.buffers.observations[k * stride];
      std::copy(next_obs, next_obs + stride, next.begin() + k * stride);
    }
    replay_.add(n, previous_observations_.data(), normalised.data(), outcome.rewards.data(),
                next.data(), outcome.terminals.data());
  }

  std::unique_ptr<OffPolicyAgent> agent_;
  ReplayBuffer replay_;
  Rng rng_;  // warm-up actions and replay sampling
  std::vector<float> previous_observations_;
  double update_debt_ = 0.0;
  // Loss sums over the current episode's updates, and how many updates gave each (MATD3's
  // actor loss comes every policy_delay-th update only).
  UpdateStats stat_sums_;
  std::map<std::string, int> stat_counts_;
};

// ---------------------------------------------------------------------------------------------
// On-policy: rollouts, one update per full rollout

class OnPolicyLearning final : public Learning {
 public:
  explicit OnPolicyLearning(const State& s)
      : agent_(make_on_policy_agent(s.run.train, agent_shape(s))),
        rollout_(s.run.train.rollout_steps, s.venv.num_envs(), s.venv.num_agents(),
                 s.venv.observation_size(), s.venv.state_size(), s.reward_heads,
                 s.venv.action_size()) {}

  void act(State& s, std::vector<float>& normalised) override {
    const OnPolicyAgent::Decision d =
        agent_->act(s.observations_tensor(), s.states_tensor(s.buffers.states));
    rollout_.add_decision(s.buffers.observations.data(), s.buffers.states.data(), d.pre_squash,
                          d.log_prob, d.raw_value);
    const torch::Tensor action = d.action.contiguous();
    std::copy(action.data_ptr<float>(), action.data_ptr<float>() + normalised.size(),
              normalised.begin());
  }

  void learn(State& s, const std::vector<float>&, const StepOutcome& outcome) override {
    const int n = s.venv.num_envs();
    // Ends that are not terminal continue from V(final state).
    std::vector<float> bootstrapped(n);
    bool any_bootstrapped = false;
    for (int k = 0; k < n; ++k) {
      bootstrapped[k] = outcome.dones[k] > 0.0f && outcome.terminals[k] == 0.0f ? 1.0f : 0.0f;
      any_bootstrapped = any_bootstrapped || bootstrapped[k] > 0.0f;
    }
    torch::Tensor bootstrap = torch::zeros({n, s.reward_heads});
    if (any_bootstrapped) {
      const torch::Tensor mask = torch::from_blob(bootstrapped.data(), {n, 1}, torch::kFloat);
      bootstrap = agent_->value(s.states_tensor(s.buffers.final_states)) * mask;
    }
    rollout_.set_outcome(outcome.rewards.data(), outcome.dones.data(), bootstrap);
    if (!rollout_.full()) return;
    ++rollouts_;
    last_stats_ = agent_->update(rollout_, agent_->value(s.states_tensor(s.buffers.states)),
                                 [&](const UpdateStats& stats) { s.count_gradient_step(stats); });
    rollout_.clear();
  }

  UpdateStats episode_stats() override { return last_stats_; }

  void save(State& s, torch::serialize::OutputArchive& archive) override {
    agent_->save(archive);
    rollout_.save(archive);
    archive.write("trainer/rollouts", torch::tensor(rollouts_));
    // The last cycle's stats as [present, actor_loss, critic_loss, entropy].
    std::vector<double> stats = {last_stats_.empty() ? 0.0 : 1.0};
    for (const char* name : kSavedStats) {
      const auto it = last_stats_.find(name);
      stats.push_back(it == last_stats_.end() ? 0.0 : it->second);
    }
    archive.write("trainer/last_stats", torch::tensor(stats, torch::kDouble));
    // V(current state) of every copy: the bootstrap of a copy that is mid-episode now and will
    // restart its episode on resume.
    archive.write("trainer/cut_values", agent_->value(s.states_tensor(s.buffers.states)));
  }

  void load(State& s, torch::serialize::InputArchive& archive) override {
    agent_->load(archive);
    rollout_.load(archive);
    rollouts_ = read_tensor(archive, "trainer/rollouts").item<std::int64_t>();
    const torch::Tensor stats = read_tensor(archive, "trainer/last_stats");
    if (stats.numel() != 4) throw std::runtime_error("trainer/last_stats has the wrong size");
    last_stats_.clear();
    if (stats[0].item<double>() > 0.0) {
      for (int k = 0; k < 3; ++k) last_stats_[kSavedStats[k]] = stats[k + 1].item<double>();
    }
    const torch::Tensor cut_values = read_tensor(archive, "trainer/cut_values");
    if (cut_values.dim() != 2 || cut_values.size(0) != s.venv.num_envs() ||
        cut_values.size(1) != s.reward_heads) {
      throw std::runtime_error("the env seed state is for another num_envs");
    }
    // Copies whose episode had not just ended restart it: their trajectory stops here.
    if (rollout_.size() > 0) {
      const torch::Tensor last_dones = rollout_.dones()[rollout_.size() - 1];
      for (int k = 0; k < s.venv.num_envs(); ++k) {
        if (last_dones[k].item<float>() == 0.0f) rollout_.cut(k, cut_values[k]);
      }
    }
  }

  MultiAgentActor actor() override { return agent_->actor(); }
  std::string counters() const override { return fmt::format("{} PPO update cycles", rollouts_); }

 private:
  static constexpr const char* kSavedStats[] = {"actor_loss", "critic_loss", "entropy"};
  std::unique_ptr<OnPolicyAgent> agent_;
  RolloutBuffer rollout_;
  std::int64_t rollouts_ = 0;  // update cycles
  UpdateStats last_stats_;     // means of the most recent update cycle
};

std::unique_ptr<Learning> make_learning(const State& s) {
  if (learner_spec(s.run.train.algorithm).family == LearnerFamily::kOnPolicy) {
    return std::make_unique<OnPolicyLearning>(s);
  }
  return std::make_unique<OffPolicyLearning>(s);
}

}  // namespace learning_kinds

// ---------------------------------------------------------------------------------------------
// The loop

TrainingRun::State::State(RunConfig run_config, std::filesystem::path run_dir,
                          std::unique_ptr<DirectoryLock> dir_lock, bool plain)
    : run(std::move(run_config)),
      dir(std::move(run_dir)),
      lock(std::move(dir_lock)),
      plain_progress(plain),
      venv(run.scenario, run.train.num_envs, run.seed, 1),
      buffers(venv.allocate_buffers()),
      reward_heads(reward_heads_of(run, venv.num_agents())),
      learning(learning_kinds::make_learning(*this)),
      log(dir / kMetricsFile, venv.num_envs(), venv.num_agents()),
      evaluation(run, dir) {
  venv.bind(buffers.view());
  venv.reset();
}

StepOutcome TrainingRun::State::step_outcome() const {
  const int n = venv.num_envs(), agents = venv.num_agents();
  StepOutcome o{std::vector<float>(static_cast<std::size_t>(n) * reward_heads),
                std::vector<float>(n), std::vector<float>(n)};
  for (int k = 0; k < n; ++k) {
    learning_rewards(run.train, run.scenario, buffers, k, agents, reward_heads,
                     &o.rewards[k * reward_heads]);
    const bool done = buffers.terminations[k] > 0.0f || buffers.truncations[k] > 0.0f;
    bool terminal = buffers.terminations[k] > 0.0f;
    if (terminal && run.train.bootstrap_on_arena_exit && venv.finished_episode(k) &&
        venv.finished_episode(k)->left_arena) {
      terminal = false;
    }
    o.dones[k] = done ? 1.0f : 0.0f;
    o.terminals[k] = terminal ? 1.0f : 0.0f;
  }
  return o;
}

void TrainingRun::State::count_gradient_step(const UpdateStats& stats) {
  ++updates;
  for (const auto& [name, value] : stats) {
    if (std::isfinite(value)) continue;
    const std::string detail = learning->counters();
    const std::string kept =
        checkpoint_episodes
            ? fmt::format("The last good checkpoint '{}' (after episode {}) is kept",
                          (dir / kCheckpointFile).string(), *checkpoint_episodes)
            : fmt::format(
                  "No checkpoint was written yet (the first comes after episode {}), so '{}' "
                  "cannot be resumed: start a new run",
                  run.train.checkpoint_every, dir.string());
    throw std::runtime_error(fmt::format("{} became {} at update {} ({}env step {}); stopped. {}",
                                         name, value, updates, detail.empty() ? "" : detail + ", ",
                                         env_steps, kept));
  }
}

void TrainingRun::State::finish_episode(int k) {
  ++episodes;
  log.finish(k, *venv.finished_episode(k), episodes, env_steps, updates, learning->episode_stats(),
             wall_s());
}

bool TrainingRun::State::play_episode_start() {
  const TrainConfig& c = run.train;
  if (c.fast_forward_max_decisions == 0 || env_steps < c.warmup_steps || !curriculum_next) {
    return false;
  }
  const std::uint64_t draw = derive_seed(stream_seed(run.seed, SeedStream::kEpisodeStart),
                                         static_cast<std::uint64_t>(episodes));
  const auto count = static_cast<std::int64_t>(
      draw % static_cast<std::uint64_t>(c.fast_forward_max_decisions + 1));
  MultiAgentActor actor = learning->actor();
  std::vector<float> actions(static_cast<std::size_t>(venv.num_agents()) * venv.action_size());
  torch::NoGradGuard no_grad;
  for (std::int64_t step = 0; step < count; ++step) {
    const torch::Tensor u = actor->mean_action(observations_tensor()).contiguous();
    denormalise_actions(run.scenario.auv, u.data_ptr<float>(), actions.size(), actions.data());
    venv.step(actions.data());
    ++curriculum_steps;
    log.add_step(buffers);
    if (venv.finished_episode(0)) {
      curriculum_next = false;
      finish_episode(0);
      if (episodes % c.checkpoint_every == 0) save_checkpoint();
      return true;
    }
  }
  return false;
}

TrainSummary TrainingRun::State::train() {
  const TrainConfig& c = run.train;
  log.open(env_steps, wall_offset_s);
  const std::size_t n =
      static_cast<std::size_t>(venv.num_envs()) * venv.num_agents() * venv.action_size();
  std::vector<float> normalised(n), actions(n);
  // The bar counts what the run's limit counts: decisions when total_steps is set (the suite,
  // --total-steps), else episodes.
  const bool by_decisions = c.total_steps > 0;
  ProgressReporter progress(by_decisions ? "decision" : "episode",
                            by_decisions ? c.total_steps : c.episodes, plain_progress);
  TrainSummary summary;
  start = std::chrono::steady_clock::now();
  bool episode_begins = true;  // the env was reset: a new run, a resume or an episode's end
  bool stop_announced = false;
  while (episodes < c.episodes && (c.total_steps == 0 || env_steps < c.total_steps) &&
         !evaluation.success_reached()) {
    if (g_stop_requested.load()) {
      // With one env copy the episode in progress is played to its end first: a checkpoint on
      // an episode boundary resumes exactly as if the run had never stopped, while one taken
      // mid-episode restarts that episode. Several copies are never all at a boundary at once.
      if (episode_begins || venv.num_envs() > 1) {
        summary.interrupted = true;
        break;
      }
      if (!stop_announced) {
        stop_announced = true;
        progress.note(fmt::format(
            "stop requested: finishing episode {} (at most {} decisions), then saving a "
            "checkpoint",
            episodes + 1, run.scenario.time.max_decisions));
      }
    }
    if (episode_begins) {
      episode_begins = false;
      if (play_episode_start()) {
        episode_begins = true;
        continue;
      }
    }
    learning->act(*this, normalised);
    denormalise_actions(run.scenario.auv, normalised.data(), n, actions.data());
    venv.step(actions.data());
    env_steps += venv.num_envs();
    learning->learn(*this, normalised, step_outcome());
    log.add_step(buffers);
    // Before this step's checkpoints, so that a checkpoint covers the evaluations up to it.
    if (evaluation.due(env_steps)) evaluation.evaluate(learning->actor(), env_steps, wall_s());
    for (int k = 0; k < venv.num_envs(); ++k) {
      if (!venv.finished_episode(k)) continue;
      curriculum_next = true;
      episode_begins = true;
      finish_episode(k);
      if (episodes % c.checkpoint_every == 0) save_checkpoint();
    }
    if (env_steps % 50 == 0 || !progress.interactive()) {
      const std::string evaluated = evaluation.status();
      const std::string counts =
          by_decisions ? fmt::format("episode {}", episodes) : fmt::format("steps {}", env_steps);
      progress.update(by_decisions ? env_steps : episodes,
                      counts + " | " + log.status(env_steps, wall_s()) +
                          (evaluated.empty() ? "" : " | " + evaluated));
    }
  }
  save_checkpoint();
  summary.stop_reason = summary.interrupted            ? StopReason::kSignal
                        : evaluation.success_reached() ? StopReason::kSuccess
                        : episodes >= c.episodes       ? StopReason::kEpisodes
                                                       : StopReason::kTotalSteps;
  summary.evaluated_success = evaluation.last_success();
  summary.episodes = episodes;
  summary.env_steps = env_steps;
  summary.updates = updates;
  summary.wall_s = wall_s();
  const std::string detail = learning->counters();
  progress.finish(fmt::format(
      "{} after {} episodes, {} env steps{}, {} updates{}, {}{}; checkpoint in "
      "'{}'",
      summary.interrupted ? "interrupted: saved" : "finished", episodes, env_steps,
      curriculum_steps > 0
          ? fmt::format(" (+ {} played by the start-phase curriculum)", curriculum_steps)
          : std::string(),
      updates, detail.empty() ? "" : " (" + detail + ")",
      ProgressReporter::format_duration(summary.wall_s),
      summary.stop_reason == StopReason::kSuccess
          ? fmt::format(", stopped at evaluated success {:.3f} >= {}", *summary.evaluated_success,
                        c.stop_at_success)
          : std::string(),
      dir.string()));
  return summary;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints

void TrainingRun::State::save_checkpoint() {
  torch::serialize::OutputArchive archive;
  write_header(archive, training_header(run, venv.env(0)));
  learning->save(*this, archive);
  archive.write("trainer/env_steps", torch::tensor(env_steps));
  archive.write("trainer/updates", torch::tensor(updates));
  archive.write("trainer/episodes", torch::tensor(static_cast<std::int64_t>(episodes)));
  archive.write("trainer/wall_s", torch::tensor(wall_s(), torch::kDouble));
  archive.write("trainer/curriculum_steps", torch::tensor(curriculum_steps));
  archive.write("trainer/curriculum_next", torch::tensor(curriculum_next ? 1 : 0));
  evaluation.save(archive);
  save_env_seeds(archive, venv);
  save_archive_atomically(archive, dir / kCheckpointFile);
  checkpoint_episodes = episodes;

  torch::serialize::OutputArchive policy;
  write_header(policy, policy_header(run, venv.env(0)));
  save_module(policy, "actor", *learning->actor());
  save_archive_atomically(policy, dir / kPolicyFile);
}

void TrainingRun::State::load_checkpoint() {
  const std::filesystem::path path = dir / kCheckpointFile;
  torch::serialize::InputArchive archive;
  load_archive(archive, path);
  check_header(archive, training_header(run, venv.env(0)), path);
  try {
    learning->load(*this, archive);
    env_steps = read_tensor(archive, "trainer/env_steps").item<std::int64_t>();
    updates = read_tensor(archive, "trainer/updates").item<std::int64_t>();
    episodes = static_cast<int>(read_tensor(archive, "trainer/episodes").item<std::int64_t>());
    wall_offset_s = read_tensor(archive, "trainer/wall_s").item<double>();
    // Checkpoints from before the curriculum existed: it was off, nothing played.
    if (const auto t = try_read_tensor(archive, "trainer/curriculum_steps")) {
      curriculum_steps = t->item<std::int64_t>();
    }
    if (const auto t = try_read_tensor(archive, "trainer/curriculum_next")) {
      curriculum_next = t->item<int>() != 0;
    }
    evaluation.load(archive, learning->actor());
    restore_env_seeds(archive, venv);
  } catch (const c10::Error& e) {
    std::string reason = e.what();
    if (const auto nl = reason.find('\n'); nl != std::string::npos) reason.resize(nl);
    throw std::runtime_error(fmt::format("checkpoint '{}' is damaged: {}", path.string(), reason));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("checkpoint '{}': {}", path.string(), e.what()));
  }
  checkpoint_episodes = episodes;
}

// ---------------------------------------------------------------------------------------------
// Entry points

namespace {

constexpr const char* kLockHolder = "`auvtrack train`";

void apply_overrides(RunConfig& run, const TrainOptions& options) {
  run.train = apply_train_overrides(run.train, options.overrides);
  validate_train_config(run.train);
}

}  // namespace

TrainOptions::TrainOptions(std::optional<std::int64_t> total_steps, std::optional<int> episodes,
                           bool plain_progress)
    : force_plain_progress(plain_progress) {
  if (total_steps) overrides["total_steps"] = std::to_string(*total_steps);
  if (episodes) overrides["episodes"] = std::to_string(*episodes);
}

TrainingRun::TrainingRun(std::unique_ptr<State> state) : state_(std::move(state)) {}

std::unique_ptr<TrainingRun> TrainingRun::start(RunConfig run, const std::filesystem::path& dir,
                                                const TrainOptions& options) {
  configure_single_threaded_math();
  g_stop_requested.store(false);
  apply_overrides(run, options);
  apply_learner_observation(run.train, run.scenario);
  std::filesystem::create_directories(dir);
  auto lock = std::make_unique<DirectoryLock>(dir, kLockHolder);
  if (std::filesystem::exists(dir / kConfigFile)) {
    throw std::runtime_error(
        fmt::format("'{}' already holds a run; use --resume to continue it or choose another --out",
                    dir.string()));
  }
  torch::manual_seed(stream_seed(run.seed, SeedStream::kNetworkInit));
  auto state = std::make_unique<State>(run, dir, std::move(lock), options.force_plain_progress);
  write_run_file(dir / kConfigFile, run_config_to_toml(state->run));
  state->log.write_header();
  state->evaluation.start_file();
  return std::unique_ptr<TrainingRun>(new TrainingRun(std::move(state)));
}

std::unique_ptr<TrainingRun> TrainingRun::resume(const std::filesystem::path& dir,
                                                 const TrainOptions& options) {
  configure_single_threaded_math();
  g_stop_requested.store(false);
  RunConfig run = read_run_config(dir);
  auto lock = std::make_unique<DirectoryLock>(dir, kLockHolder);
  apply_overrides(run, options);
  torch::manual_seed(stream_seed(run.seed, SeedStream::kNetworkInit));
  auto state = std::make_unique<State>(run, dir, std::move(lock), options.force_plain_progress);
  state->load_checkpoint();
  const auto refuse_limit = [&](const char* option, std::int64_t limit) {
    throw std::runtime_error(fmt::format(
        "the run in '{}' has already trained {} env steps ({} episodes): {} {} would end it "
        "before it continues; give a larger {} (the run's config.toml is unchanged)",
        dir.string(), state->env_steps, state->episodes, option, limit, option));
  };
  if (options.overrides.count("total_steps") && run.train.total_steps > 0 &&
      run.train.total_steps <= state->env_steps) {
    refuse_limit("--total-steps", run.train.total_steps);
  }
  if (options.overrides.count("episodes") && run.train.episodes <= state->episodes) {
    refuse_limit("--episodes", run.train.episodes);
  }
  if (state->evaluation.success_reached()) {
    throw std::runtime_error(fmt::format(
        "the run in '{}' already reached stop_at_success {} (evaluated mean per-AUV success {} "
        "at decision {}): give a larger --stop-at-success, or 0 to train on (the run's "
        "config.toml is unchanged)",
        dir.string(), state->run.train.stop_at_success, *state->evaluation.last_success(),
        state->evaluation.last_decisions()));
  }
  state->log.check_resumable(state->episodes);
  state->evaluation.resume_file();
  state->log.keep_rows(state->episodes);
  write_run_file(dir / kConfigFile, run_config_to_toml(state->run));
  return std::unique_ptr<TrainingRun>(new TrainingRun(std::move(state)));
}

TrainSummary train_new_run(RunConfig run, const std::filesystem::path& run_dir,
                           const TrainOptions& options) {
  return TrainingRun::start(std::move(run), run_dir, options)->train();
}

TrainSummary resume_run(const std::filesystem::path& run_dir, const TrainOptions& options) {
  return TrainingRun::resume(run_dir, options)->train();
}
TrainingRun::~TrainingRun() = default;

const RunConfig& TrainingRun::run() const { return state_->run; }
const std::filesystem::path& TrainingRun::directory() const { return state_->dir; }

TrainSummary TrainingRun::train() { return state_->train(); }

}  // namespace auvtrack::rl
