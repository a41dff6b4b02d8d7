// One team decision of the receding-horizon planners (control/mpc.h) at the [mpc] defaults, on
// each suite task: BM_Mpc/<planner>/<task>/<threads>, planner 0 = mpc, 1 = mpc-oracle, task =
// the index into kSuiteTasks (config/tasks.h; the label names it), threads = [mpc] threads (1
// or 2; the plans are the same, tests/control/mpc_test.cpp). Each iteration is one act() and the
// env step it commands, along an episode from seed 2026 (a new episode when one ends), so the
// cost is the planner's along a real trajectory, approach and orbit alike. The bar of
// docs/control.md: a 100-episode evaluation of a task (200,000 decisions) in 10 min on one
// core, i.e. 3 ms per decision.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "config/tasks.h"
#include "control/mpc.h"

namespace auvtrack {
namespace {

void BM_Mpc(benchmark::State& state) {
  const PlannerKnowledge knowledge =
      state.range(0) == 0 ? PlannerKnowledge::kMeasured : PlannerKnowledge::kOracle;
  const TaskSpec& task = kSuiteTasks[state.range(1)];
  Scenario scenario = load_scenario(std::string(task.name));
  scenario.mpc.threads = static_cast<int>(state.range(2));
  TrackingEnv env(scenario);
  MpcPolicy planner(scenario, knowledge);
  std::uint64_t seed = 2026;
  env.reset(seed);
  planner.reset(env, seed);
  std::vector<double> action(static_cast<std::size_t>(env.num_agents()));
  for (auto _ : state) {
    planner.act(env, action);
    env.step(std::span<const double>(action));
    if (env.done()) {
      env.reset(++seed);
      planner.reset(env, seed);
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(knowledge == PlannerKnowledge::kMeasured ? "mpc " : "mpc-oracle ") +
                 std::string(task.name) + (scenario.mpc.threads > 1 ? " 2 threads" : ""));
  state.counters["ms_per_decision"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Mpc)
    ->ArgsProduct({{0, 1},
                   benchmark::CreateDenseRange(0, static_cast<int64_t>(std::size(kSuiteTasks)) - 1,
                                               1),
                   {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace auvtrack

BENCHMARK_MAIN();
