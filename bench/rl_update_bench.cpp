// Gradient updates per second of every learner on `paper`-shaped data (3 agents, 22
// observations, one action each), for hidden widths 64 and 256 and 1 or 2 learner threads, with
// the GFLOP/s achieved counted from the layer shapes (the FLOP model below).
//
// Arguments: {width, threads, networks[, kernels]}; networks 0 = the joint critic with the shared
// actor that reads a one-hot agent index (the networks of bench/update_pytorch.py's "joint"), 1 =
// the tuned networks (agent-centred critic, index-free shared actor; TrainConfig's defaults).
// - BM_MasacUpdate: one MASAC update (critic step and actor + α step) on a replay batch of 256;
//   kernels 0 = the fused update (update_kernels = fused), 1 = LibTorch autograd.
// - BM_Matd3Update: one MATD3 update() call on a replay batch of 256, i.e. one critic step; the
//   actor step and the target updates run on every policy_delay-th call (2), so the rate is
//   critic steps per second and the FLOPs are those of the calls actually timed.
// - BM_MaddpgUpdate: one MADDPG update (critic step, actor step, targets) on a batch of 256.
// - BM_MappoUpdate (arguments {width, threads}; tuned networks): one PPO update over a rollout
//   of the tuned config's shape (rollout_steps × num_envs samples, GAE, then ppo_epochs ×
//   minibatches gradient steps). items_per_second counts minibatch gradient steps,
//   `samples/s` rollout samples (decisions learnt from per second).
// Only MASAC has a two-thread update (config.threads); the other learners' updates run on the
// calling thread whatever `threads` says, so their 2-thread rows measure the same work.
//
// FLOP model: only the matrix products of the linear layers count (elementwise operations,
// Adam, Polyak averaging and copies are not counted). A layer in → out over R rows costs
// 2·R·in·out forward; backward, 2·R·in·out for its weight gradient when its weights learn and
// 2·R·in·out for its input gradient when its input needs one — not for the first layer of a
// network fed with data (autograd skips it), but for a critic fed with an actor's actions.
// Per update, with actor rows B·L and critic rows B (joint) or B·L (agent-centred):
// - MASAC: mirror actor forward, 2 target critics forward, 2 critics trained on data;
//   actor trained on data, 2 frozen mirror critics differentiated for their input.
// - MATD3, per critic step: target actor forward, 2 target critics forward, 2 critics trained
//   on data; per actor step: actor trained, critic 1 forward and backward (its weight gradients
//   are computed too: it is trainable, and the next critic step zeroes them).
// - MADDPG: target actor forward, target critic forward, critic trained on data; actor
//   trained, the critic forward and backward (weights and input, as MATD3's actor step).
// - MAPPO, per minibatch of b = samples / minibatches rows: the actor trained on b·L rows and
//   the value network trained on b rows of the global state.
#include <benchmark/benchmark.h>

#include "config/train_config.h"
#include "rl/maddpg.h"
#include "rl/mappo.h"
#include "rl/masac.h"
#include "rl/matd3.h"
#include "rl/torch_threads.h"

namespace auvtrack::rl {
namespace {

constexpr int kAgents = 3, kObs = 22, kBatch = 256;
// TrackingEnv's global state for 3 AUVs: target position and velocity, each AUV's position
// and heading, the episode's progress (4 + 4·L + 1).
constexpr int kState = 4 + 4 * kAgents + 1;
constexpr int kReplayRows = 4096;

// An MLP of networks.cpp: in → width → width → out, ReLU between the layers.
struct MlpShape {
  int in = 1;
  int width = 1;
  int out = 1;
};

// What a pass over an MLP computes (the FLOP model above).
enum class Pass {
  kForward,        // forward only (targets, no-grad)
  kTrainOnData,    // forward, weight gradients, input gradients of all but the first layer
  kInputGradient,  // frozen weights: forward and input gradients of every layer
  kTrainAndInput,  // forward, weight gradients, input gradients of every layer
};

double mlp_flops(const MlpShape& s, double rows, Pass pass) {
  const double first = 2.0 * rows * s.in * s.width;
  const double forward = first + 2.0 * rows * s.width * s.width + 2.0 * rows * s.width * s.out;
  switch (pass) {
    case Pass::kForward:
      return forward;
    case Pass::kTrainOnData:
      return forward + forward + (forward - first);
    case Pass::kInputGradient:
      return forward + forward;
    case Pass::kTrainAndInput:
      return 3.0 * forward;
  }
  return 0.0;
}

// The configuration of a benchmark's {width, threads, networks} arguments.
TrainConfig bench_config(const benchmark::State& state, Algorithm algorithm) {
  TrainConfig config;
  config.algorithm = algorithm;
  config.hidden_sizes = {static_cast<int>(state.range(0)), static_cast<int>(state.range(0))};
  config.threads = static_cast<int>(state.range(1));
  if (state.range(2) == 0) {
    config.critic_view = CriticView::kJoint;
    config.actor_agent_index = true;
  } else {
    config.critic_view = CriticView::kAgentCentred;
    config.actor_agent_index = false;
  }
  return config;
}

MlpShape actor_shape(const TrainConfig& config, int outputs) {
  const bool index = config.shared_actor && config.actor_agent_index;
  return {kObs + (index ? kAgents : 0), config.hidden_sizes[0], outputs};
}

// One-head critic rows and shape over a replay batch.
double critic_rows(const TrainConfig& config) {
  return config.critic_view == CriticView::kAgentCentred ? kBatch * kAgents : kBatch;
}
MlpShape critic_shape(const TrainConfig& config) {
  return {kAgents * (kObs + 1), config.hidden_sizes[0], 1};
}

double masac_update_flops(const TrainConfig& config) {
  const MlpShape actor = actor_shape(config, 2), critic = critic_shape(config);
  const double a_rows = kBatch * kAgents, c_rows = critic_rows(config);
  const double critic_step = mlp_flops(actor, a_rows, Pass::kForward) +
                             2 * mlp_flops(critic, c_rows, Pass::kForward) +
                             2 * mlp_flops(critic, c_rows, Pass::kTrainOnData);
  const double actor_step = mlp_flops(actor, a_rows, Pass::kTrainOnData) +
                            2 * mlp_flops(critic, c_rows, Pass::kInputGradient);
  return critic_step + actor_step;
}

double matd3_critic_step_flops(const TrainConfig& config) {
  const MlpShape actor = actor_shape(config, 1), critic = critic_shape(config);
  const double a_rows = kBatch * kAgents, c_rows = critic_rows(config);
  return mlp_flops(actor, a_rows, Pass::kForward) + 2 * mlp_flops(critic, c_rows, Pass::kForward) +
         2 * mlp_flops(critic, c_rows, Pass::kTrainOnData);
}

double matd3_actor_step_flops(const TrainConfig& config) {
  return mlp_flops(actor_shape(config, 1), kBatch * kAgents, Pass::kTrainOnData) +
         mlp_flops(critic_shape(config), critic_rows(config), Pass::kTrainAndInput);
}

double maddpg_update_flops(const TrainConfig& config) {
  const MlpShape actor = actor_shape(config, 1), critic = critic_shape(config);
  const double a_rows = kBatch * kAgents, c_rows = critic_rows(config);
  return mlp_flops(actor, a_rows, Pass::kForward) + mlp_flops(critic, c_rows, Pass::kForward) +
         mlp_flops(critic, c_rows, Pass::kTrainOnData) +
         mlp_flops(actor, a_rows, Pass::kTrainOnData) +
         mlp_flops(critic, c_rows, Pass::kTrainAndInput);
}

// A replay buffer of kReplayRows random transitions (a team reward).
ReplayBuffer filled_replay(Rng& rng) {
  ReplayBuffer replay(kReplayRows, kAgents, kObs, 1, 1);
  std::vector<float> obs(kAgents * kObs), act(kAgents), rew(1), term(1, 0.0f);
  for (int k = 0; k < kReplayRows; ++k) {
    for (float& x : obs) x = static_cast<float>(rng.uniform(-1, 1));
    for (float& x : act) x = static_cast<float>(rng.uniform(-1, 1));
    rew[0] = static_cast<float>(rng.uniform(-1, 0));
    replay.add(1, obs.data(), act.data(), rew.data(), obs.data(), term.data());
  }
  return replay;
}

void set_rate_counters(benchmark::State& state, double flops, const TrainConfig& config) {
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsRate);
  state.counters["threads"] = static_cast<double>(config.threads);
}

// Times an off-policy learner's update() on batches of the filled replay, after `warmup`
// untimed updates; one item per update.
template <class Learner>
void time_replay_updates(benchmark::State& state, Learner& agent, int warmup) {
  Rng rng(1);
  const ReplayBuffer replay = filled_replay(rng);
  for (int k = 0; k < warmup; ++k) agent.update(replay.sample(kBatch, rng));
  for (auto _ : state) {
    benchmark::DoNotOptimize(agent.update(replay.sample(kBatch, rng)));
  }
  state.SetItemsProcessed(state.iterations());
}

// The kernels argument (range 3): 0 the fused update, 1 LibTorch autograd.
UpdateKernels kernels_of(const benchmark::State& state) {
  return state.range(3) == 0 ? UpdateKernels::kFused : UpdateKernels::kLibTorch;
}

void BM_MasacUpdate(benchmark::State& state) {
  configure_single_threaded_math();
  TrainConfig config = bench_config(state, Algorithm::kMasac);
  config.update_kernels = kernels_of(state);
  torch::manual_seed(1);
  Masac agent(config, kAgents, kObs, 1, 1);
  time_replay_updates(state, agent, 5);
  set_rate_counters(state, masac_update_flops(config) * static_cast<double>(state.iterations()),
                    config);
}
BENCHMARK(BM_MasacUpdate)
    ->ArgsProduct({{64, 256}, {1, 2}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Matd3Update(benchmark::State& state) {
  configure_single_threaded_math();
  TrainConfig config = bench_config(state, Algorithm::kMatd3);
  config.update_kernels = kernels_of(state);
  torch::manual_seed(1);
  Matd3 agent(config, kAgents, kObs, 1, 1);
  time_replay_updates(state, agent, 6);
  // Every update() is a critic step; the actor steps are those that fell in the timed ones.
  const std::int64_t after = agent.critic_updates();
  const std::int64_t before = after - static_cast<std::int64_t>(state.iterations());
  const auto actor_steps =
      static_cast<double>(after / config.policy_delay - before / config.policy_delay);
  set_rate_counters(state,
                    matd3_critic_step_flops(config) * static_cast<double>(after - before) +
                        matd3_actor_step_flops(config) * actor_steps,
                    config);
}

void BM_MaddpgUpdate(benchmark::State& state) {
  configure_single_threaded_math();
  TrainConfig config = bench_config(state, Algorithm::kMaddpg);
  config.update_kernels = kernels_of(state);
  torch::manual_seed(1);
  Maddpg agent(config, kAgents, kObs, 1, 1);
  time_replay_updates(state, agent, 5);
  set_rate_counters(state, maddpg_update_flops(config) * static_cast<double>(state.iterations()),
                    config);
}

// The off-policy learners other than MASAC: the same shapes and kernels as MASAC's rows.
BENCHMARK(BM_Matd3Update)
    ->ArgsProduct({{64, 256}, {1, 2}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MaddpgUpdate)
    ->ArgsProduct({{64, 256}, {1, 2}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A full rollout of the config's shape, collected by the agent's own policy on random
// observations and states, with random rewards and an episode end every 500 decisions.
RolloutBuffer filled_rollout(Mappo& agent, const TrainConfig& config, int heads, Rng& rng) {
  const int envs = config.num_envs;
  RolloutBuffer rollout(config.rollout_steps, envs, kAgents, kObs, kState, heads);
  std::vector<float> obs(static_cast<std::size_t>(envs) * kAgents * kObs),
      states(static_cast<std::size_t>(envs) * kState),
      rewards(static_cast<std::size_t>(envs) * heads), dones(envs);
  for (int t = 0; t < config.rollout_steps; ++t) {
    for (float& x : obs) x = static_cast<float>(rng.uniform(-1, 1));
    for (float& x : states) x = static_cast<float>(rng.uniform(-1, 1));
    const auto decision = agent.act(torch::from_blob(obs.data(), {envs, kAgents, kObs}).clone(),
                                    torch::from_blob(states.data(), {envs, kState}).clone());
    rollout.add_decision(obs.data(), states.data(), decision.pre_squash, decision.log_prob,
                         decision.raw_value);
    for (float& x : rewards) x = static_cast<float>(rng.uniform(-1, 0));
    for (float& x : dones) x = (t + 1) % 500 == 0 ? 1.0f : 0.0f;
    rollout.set_outcome(rewards.data(), dones.data(), torch::zeros({envs, heads}));
  }
  return rollout;
}

void BM_MappoUpdate(benchmark::State& state) {
  configure_single_threaded_math();
  // The tuned config: rollout shape, PPO epochs and minibatches, networks, per-agent rewards.
  TrainConfig config;
  config.algorithm = Algorithm::kMappo;
  config.hidden_sizes = {static_cast<int>(state.range(0)), static_cast<int>(state.range(0))};
  config.threads = static_cast<int>(state.range(1));
  const int heads = config.reward_decomposition == RewardDecomposition::kPerAgent ? kAgents : 1;
  torch::manual_seed(1);
  Mappo agent(config, kAgents, kObs, kState, heads, 1);
  Rng rng(1);
  const RolloutBuffer rollout = filled_rollout(agent, config, heads, rng);
  const torch::Tensor last_values = torch::zeros({config.num_envs, heads});
  agent.update(rollout, last_values, nullptr);  // warm-up

  const double samples = static_cast<double>(config.rollout_steps) * config.num_envs;
  const double steps = static_cast<double>(config.ppo_epochs) * config.minibatches;
  const double rows = samples / config.minibatches;
  const double step_flops =
      mlp_flops(actor_shape(config, 2), rows * kAgents, Pass::kTrainOnData) +
      mlp_flops({kState, config.hidden_sizes[0], heads}, rows, Pass::kTrainOnData);
  for (auto _ : state) {
    benchmark::DoNotOptimize(agent.update(rollout, last_values, nullptr));
  }
  const auto updates = static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(updates * steps));
  set_rate_counters(state, step_flops * steps * updates, config);
  state.counters["samples/s"] = benchmark::Counter(samples * updates, benchmark::Counter::kIsRate);
  state.counters["rollout_steps"] = config.rollout_steps;
  state.counters["num_envs"] = config.num_envs;
  state.counters["minibatches"] = config.minibatches;
  state.counters["ppo_epochs"] = config.ppo_epochs;
}
BENCHMARK(BM_MappoUpdate)
    ->Args({64, 1})
    ->Args({64, 2})
    ->Args({256, 1})
    ->Args({256, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace auvtrack::rl

BENCHMARK_MAIN();
