// Decisions per second on the `paper` scenario (issue 2): one env, and VectorEnv with N = 64
// on 1 and 2 threads. One decision = 10 physics steps of the target and 3 AUVs in 3 vortices,
// plus observations, rewards and metrics (VectorEnv also writes the global state).
//
// items_per_second is decisions per wall-clock second. On a machine shared with other work
// that understates what a core does, so each benchmark also reports
// decisions_per_cpu_second: decisions per second of this process's CPU time (all threads),
// i.e. the throughput per fully used core.
#include <benchmark/benchmark.h>

#include <ctime>
#include <vector>

#include "config/scenario_loader.h"
#include "core/rng.h"
#include "env/vector_env.h"

namespace auvtrack {
namespace {

std::vector<float> random_actions(int count) {
  Rng rng(7);
  std::vector<float> a(count);
  for (float& x : a) x = static_cast<float>(rng.uniform(-1.0, 1.0));
  return a;
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void report_cpu_rate(benchmark::State& state, double decisions, double cpu_seconds) {
  state.counters["decisions_per_cpu_second"] = decisions / cpu_seconds;
}

void BM_SingleEnv(benchmark::State& state) {
  TrackingEnv env(load_scenario("paper"));
  env.reset(1);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  const std::vector<float> actions = random_actions(env.num_agents() * 1024);
  std::size_t t = 0;
  const double cpu_start = process_cpu_seconds();
  for (auto _ : state) {
    env.step(
        std::span<const float>(actions.data() + (t++ % 1024) * env.num_agents(), env.num_agents()));
    env.write_observations(obs.data());
    benchmark::DoNotOptimize(obs.data());
    if (env.done()) env.reset(t);
  }
  report_cpu_rate(state, static_cast<double>(state.iterations()),
                  process_cpu_seconds() - cpu_start);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SingleEnv)->Unit(benchmark::kMicrosecond);

void BM_VectorEnv(benchmark::State& state) {
  const int num_envs = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  VectorEnv venv(load_scenario("paper"), num_envs, 1, threads);
  OwnedVectorEnvBuffers buffers = venv.allocate_buffers();
  venv.bind(buffers.view());
  venv.reset();
  const int per_step = num_envs * venv.num_agents();
  const std::vector<float> actions = random_actions(per_step * 64);
  std::size_t t = 0;
  const double cpu_start = process_cpu_seconds();
  for (auto _ : state) {
    venv.step(actions.data() + (t++ % 64) * per_step);
    benchmark::DoNotOptimize(buffers.observations.data());
  }
  report_cpu_rate(state, static_cast<double>(state.iterations()) * num_envs,
                  process_cpu_seconds() - cpu_start);
  state.SetItemsProcessed(state.iterations() * num_envs);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_VectorEnv)
    ->Args({64, 1})
    ->Args({64, 2})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace auvtrack

BENCHMARK_MAIN();
