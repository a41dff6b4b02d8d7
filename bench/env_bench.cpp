// Decisions per second on the `paper` scenario: one env (also with sonar sensing, and with the
// fossen-3dof vehicle), and VectorEnv
// with N = 64 on 1 and 2 threads. One decision = 10 physics steps of the target and 3 AUVs in 3
// vortices, plus observations, rewards and metrics (VectorEnv also writes the global state).
//
// items_per_second is decisions per wall-clock second. On a machine shared with other work
// that understates what a core does, so each benchmark also reports
// decisions_per_cpu_second: decisions per second of this process's CPU time (all threads),
// i.e. the throughput per fully used core.
#include <benchmark/benchmark.h>

#include <ctime>
#include <vector>

#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"
#include "core/rng.h"
#include "env/vector_env.h"
#include "sim/instance_feasibility.h"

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

void run_single_env(benchmark::State& state, const Scenario& scenario) {
  TrackingEnv env(scenario);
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

void BM_SingleEnv(benchmark::State& state) { run_single_env(state, load_scenario("paper")); }
BENCHMARK(BM_SingleEnv)->Unit(benchmark::kMicrosecond);

// The same with the BlueROV2's 3-DOF dynamics (sim/fossen_vehicle.h): Args {hold_sway,
// integration_steps}: {1, 2} the defaults, {0, 2} sway free, {1, 1} one Runge–Kutta step per
// autopilot period. Against BM_SingleEnv: the dynamics' cost per decision.
void BM_SingleEnvFossen(benchmark::State& state) {
  Scenario s = load_scenario("paper");
  s.auv.model = VehicleModel::kFossen3Dof;
  s.auv.dynamics.hold_sway = state.range(0) != 0;
  s.auv.dynamics.integration_steps = static_cast<int>(state.range(1));
  run_single_env(state, s);
}
BENCHMARK(BM_SingleEnvFossen)
    ->Args({1, 2})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond);

// The single env with sonar sensing (docs/model.md#sensing): every AUV measures every decision
// and always in range, so each decision fuses three contacts. Arg 0: perfect (the paper), 1:
// range-bearing EKF, 2: range-only EKF, 3: range-only particle filter with 2000 particles.
void BM_SingleEnvSensing(benchmark::State& state) {
  Scenario s = load_scenario("paper");
  SensingConfig& sensing = s.sensing;
  sensing.max_range_m = 100.0;
  sensing.measurement_period_s = s.decision_dt_s();
  sensing.particles = 2000;
  switch (state.range(0)) {
    case 1:
      sensing.mode = SensingMode::kRangeBearing;
      state.SetLabel("range-bearing EKF");
      break;
    case 2:
      sensing.mode = SensingMode::kRangeOnly;
      state.SetLabel("range-only EKF");
      break;
    case 3:
      sensing.mode = SensingMode::kRangeOnly;
      sensing.estimator = TargetEstimatorKind::kParticle;
      state.SetLabel("range-only particle filter, 2000 particles");
      break;
    default:
      state.SetLabel("perfect");
  }
  run_single_env(state, s);
}
BENCHMARK(BM_SingleEnvSensing)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// Drawing one instance of `paper-random` (docs/distributions.md): what every reset of a
// distribution adds, rejected draws included. The episode it starts runs 2000 decisions
// (BM_SingleEnv's time each); the label gives the draw as a share of that episode. Arg 1:
// `strong-currents-random` with random.current_weaker_than_auv, the physics rule
// (sim/instance_feasibility.h) evaluating the current along the target's path on every draw.
void BM_InstanceDraw(benchmark::State& state) {
  const bool current_rule = state.range(0) == 1;
  const Scenario s = current_rule ? parse_scenario(
                                        "base = \"strong-currents-random\"\n[random]\n"
                                        "current_weaker_than_auv = true\n",
                                        "bench.toml")
                                  : load_scenario("paper-random");
  std::uint64_t seed = 0;
  long long attempts = 0;
  for (auto _ : state) {
    const InstanceDraw draw = draw_checked_instance(s, InstanceSplit::kTrain, seed++);
    attempts += draw.attempts;
    benchmark::DoNotOptimize(draw.scenario.obstacles.data());
  }
  state.counters["draws_per_instance"] =
      static_cast<double>(attempts) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(current_rule ? "strong-currents-random, current rule" : "paper-random");
}
BENCHMARK(BM_InstanceDraw)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Resets of a paper-random env (drawing the instance and rebuilding the world model) against
// resets of the fixed `paper`.
void BM_Reset(benchmark::State& state) {
  const bool random = state.range(0) == 1;
  TrackingEnv env(load_scenario(random ? "paper-random" : "paper"));
  std::uint64_t seed = 0;
  for (auto _ : state) {
    env.reset(seed++);
    benchmark::DoNotOptimize(env.world().auvs.data());
  }
  state.SetLabel(random ? "paper-random" : "paper");
}
BENCHMARK(BM_Reset)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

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
