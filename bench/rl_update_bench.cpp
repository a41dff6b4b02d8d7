// MASAC gradient updates per second on `paper`-shaped batches (3 agents, 22 observations,
// batch 256) for hidden widths 64 and 256, 1 or 2 learner threads and the joint critic with the
// indexed actor or the tuned agent-centred critic with the index-free actor (third argument
// 0 / 1), with the GFLOP/s achieved counted from the layer
// shapes (forward 2·B·in·out; backward twice that).
#include <benchmark/benchmark.h>

#include "config/train_config.h"
#include "rl/masac.h"
#include "rl/torch_threads.h"

namespace auvtrack::rl {
namespace {

constexpr int kAgents = 3, kObs = 22, kBatch = 256;

// FLOPs of one forward pass of an MLP over `rows` rows.
double mlp_flops(int rows, int in, int width, int out) {
  return 2.0 * rows *
         (static_cast<double>(in) * width + static_cast<double>(width) * width +
          static_cast<double>(width) * out);
}

// One MASAC update: critic step (target actor fwd, 2 target critic fwd, 2 critics fwd+bwd)
// and actor step (actor fwd+bwd, 2 mirror critics fwd + input-gradient bwd).
// The agent-centred critic evaluates every sample once per agent.
double masac_update_flops(int width, bool agent_index, bool agent_centred) {
  const int actor_rows = kBatch * kAgents;
  const int actor_in = kObs + (agent_index ? kAgents : 0);
  const double actor = mlp_flops(actor_rows, actor_in, width, 2);
  const double critic =
      mlp_flops(agent_centred ? kBatch * kAgents : kBatch, kAgents * (kObs + 1), width, 1);
  return (actor + 2 * critic + 2 * 3 * critic) + (3 * actor + 2 * 2 * critic);
}

void BM_MasacUpdate(benchmark::State& state) {
  configure_single_threaded_math();
  TrainConfig config;
  config.hidden_sizes = {static_cast<int>(state.range(0)), static_cast<int>(state.range(0))};
  config.threads = static_cast<int>(state.range(1));
  // 0: the joint critic with the indexed shared actor (the update of
  // bench/masac_update_pytorch.py); 1: the tuned networks (agent-centred critic, no index).
  config.critic_view = state.range(2) == 1 ? CriticView::kAgentCentred : CriticView::kJoint;
  config.actor_agent_index = state.range(2) == 0;
  torch::manual_seed(1);
  Masac agent(config, kAgents, kObs, 1, 1);
  ReplayBuffer replay(4096, kAgents, kObs, 1, 1);
  std::vector<float> obs(kAgents * kObs), act(kAgents), rew(1), term(1, 0.0f);
  Rng rng(1);
  for (int k = 0; k < 4096; ++k) {
    for (float& x : obs) x = static_cast<float>(rng.uniform(-1, 1));
    for (float& x : act) x = static_cast<float>(rng.uniform(-1, 1));
    rew[0] = static_cast<float>(rng.uniform(-1, 0));
    replay.add(1, obs.data(), act.data(), rew.data(), obs.data(), term.data());
  }
  for (int k = 0; k < 5; ++k) agent.update(replay.sample(kBatch, rng));  // warm-up
  for (auto _ : state) {
    benchmark::DoNotOptimize(agent.update(replay.sample(kBatch, rng)));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["GFLOP/s"] =
      benchmark::Counter(masac_update_flops(static_cast<int>(state.range(0)),
                                            config.shared_actor && config.actor_agent_index,
                                            config.critic_view == CriticView::kAgentCentred) *
                             1e-9 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["threads"] = static_cast<double>(config.threads);
}
BENCHMARK(BM_MasacUpdate)
    ->Args({64, 1, 0})
    ->Args({64, 2, 0})
    ->Args({256, 1, 0})
    ->Args({256, 2, 0})
    ->Args({64, 1, 1})
    ->Args({64, 2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace auvtrack::rl

BENCHMARK_MAIN();
