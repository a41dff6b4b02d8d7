#include "control/mpc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "control/lgvf.h"
#include "eval/evaluate.h"

namespace auvtrack {
namespace {

// A smaller search (the default horizon): the behaviours below hold for it already.
Scenario quick(Scenario s) {
  s.mpc.samples = 16;
  s.mpc.iterations = 1;
  return s;
}

// A target moving straight at the paper's speed, three AUVs 6 m off, nothing else.
Scenario open_water() {
  Scenario s;
  s.target.start_m = {0.0, 0.0};
  s.target.heading_rad = 0.0;
  s.target.speed_mps = 0.01;
  s.auv.starts_m = {{-6.0, 0.5}, {-6.0, 0.0}, {-6.0, -0.5}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.0;
  s.time.max_decisions = 1000;
  return quick(s);
}

// Runs `decisions` decisions of `policy` from env.reset(seed); returns the contacts counted.
int run(TrackingEnv& env, Policy& policy, int decisions, std::uint64_t seed) {
  env.reset(seed);
  policy.reset(env, seed);
  std::vector<double> action(static_cast<std::size_t>(env.num_agents()));
  int contacts = 0;
  for (int k = 0; k < decisions && !env.done(); ++k) {
    policy.act(env, action);
    env.step(std::span<const double>(action));
    for (const AuvContacts& c : env.world().contacts) contacts += c.any() ? 1 : 0;
  }
  return contacts;
}

// The largest deviation of the phase gaps around the target from 2π/L [rad].
double spacing_error(const TrackingEnv& env) {
  std::vector<double> phase;
  const Vec2 t = env.world().target.position_m;
  for (const VehicleState& a : env.world().auvs) {
    phase.push_back(std::atan2(a.position_m.y - t.y, a.position_m.x - t.x));
  }
  std::sort(phase.begin(), phase.end());
  const int n = static_cast<int>(phase.size());
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double gap = i + 1 < n ? phase[i + 1] - phase[i] : phase[0] + 2.0 * kPi - phase[i];
    worst = std::max(worst, std::abs(gap - 2.0 * kPi / n));
  }
  return worst;
}

class PlannerTest : public testing::TestWithParam<PlannerKnowledge> {};

TEST_P(PlannerTest, ReachesTheBandAndSpreadsAroundAStraightTarget) {
  const Scenario s = open_water();
  TrackingEnv env(s);
  MpcPolicy mpc(s, GetParam());
  EXPECT_EQ(run(env, mpc, 800, 7), 0);
  for (double d : env.distances_to_target()) {
    EXPECT_GT(d, s.success.band_inner_m);
    EXPECT_LT(d, s.success.band_outer_m);
  }
  EXPECT_LT(spacing_error(env), 0.5);
  // It plans: the guidance laws' plans are not what it mostly executes.
  EXPECT_LT(mpc.stats().guidance_fraction(), 0.5);
  EXPECT_EQ(mpc.stats().decisions, 800);
}

TEST_P(PlannerTest, TracksInAUniformCrossCurrent) {
  Scenario s = open_water();
  s.current.background_mps = {0.0, 0.04};  // 40% of the AUV speed across the target's path
  TrackingEnv env(s);
  MpcPolicy mpc(s, GetParam());
  EXPECT_EQ(run(env, mpc, 300, 3), 0);
  // Carried 12 m north with the target, still on the circle around it.
  EXPECT_GT(env.world().target.position_m.y, 11.0);
  for (double d : env.distances_to_target()) {
    EXPECT_GT(d, s.success.band_inner_m);
    EXPECT_LT(d, s.success.band_outer_m);
  }
}

TEST_P(PlannerTest, AvoidsAnObstacleOnTheShortestPath) {
  Scenario s = open_water();
  s.target.speed_mps = 0.0;
  s.auv.starts_m = {{-8.0, 0.0}};
  s.obstacles = {Obstacle{.centre_m = {-4.5, 0.0}, .radius_m = 1.0}};
  TrackingEnv env(s);
  MpcPolicy mpc(s, GetParam());
  EXPECT_EQ(run(env, mpc, 250, 1), 0);
  const double d = env.distances_to_target()[0];
  EXPECT_GT(d, s.success.band_inner_m);
  EXPECT_LT(d, s.success.band_outer_m);
}

TEST_P(PlannerTest, NeverChoosesAPlanItRatesWorseThanTheGuidanceLaws) {
  const Scenario s = quick(load_scenario("strong-currents"));
  TrackingEnv env(s);
  MpcPolicy mpc(s, GetParam());
  env.reset(11);
  mpc.reset(env, 11);
  std::vector<double> action(static_cast<std::size_t>(env.num_agents()));
  for (int k = 0; k < 60; ++k) {
    // The law's plan as the planner makes it is what the planner rated it.
    const std::vector<double> lgvf_plan = mpc.guidance_plan(env, false);
    const double lgvf_cost = mpc.plan_cost(env, lgvf_plan);
    mpc.act(env, action);
    EXPECT_EQ(mpc.lgvf_cost(), lgvf_cost) << "decision " << k;
    EXPECT_LE(mpc.chosen_cost(), mpc.lgvf_cost());
    EXPECT_LE(mpc.chosen_cost(), mpc.lgvf_current_cost());
    EXPECT_EQ(mpc.plan_cost(env, mpc.chosen_plan()), mpc.chosen_cost());
    EXPECT_EQ(action[0], mpc.chosen_plan()[0]);
    env.step(std::span<const double>(action));
  }
}

TEST_P(PlannerTest, IsDeterministicForASeed) {
  const Scenario s = quick(load_scenario("paper"));
  const auto actions = [&](std::uint64_t policy_seed) {
    TrackingEnv env(s);
    MpcPolicy mpc(s, GetParam());
    env.reset(5);
    mpc.reset(env, policy_seed);
    std::vector<double> all, action(static_cast<std::size_t>(env.num_agents()));
    for (int k = 0; k < 40; ++k) {
      mpc.act(env, action);
      all.insert(all.end(), action.begin(), action.end());
      env.step(std::span<const double>(action));
    }
    return all;
  };
  EXPECT_EQ(actions(5), actions(5));
  EXPECT_NE(actions(5), actions(6));
}

TEST_P(PlannerTest, PlansTheSameOnAnyNumberOfThreads) {
  // 13 samples: the threads' shares differ in size.
  Scenario s = load_scenario("obstacle-field");
  s.mpc.samples = 13;
  s.mpc.iterations = 2;
  s.mpc.horizon_decisions = 20;
  const auto actions = [&](int threads) {
    Scenario t = s;
    t.mpc.threads = threads;
    TrackingEnv env(t);
    MpcPolicy mpc(t, GetParam());
    env.reset(3);
    mpc.reset(env, 11);
    std::vector<double> all, action(static_cast<std::size_t>(env.num_agents()));
    for (int k = 0; k < 25; ++k) {
      mpc.act(env, action);
      all.insert(all.end(), action.begin(), action.end());
      all.push_back(mpc.chosen_cost());
      env.step(std::span<const double>(action));
    }
    all.push_back(static_cast<double>(mpc.stats().rollouts));
    return all;
  };
  const std::vector<double> one = actions(1);
  EXPECT_EQ(actions(2), one);
  EXPECT_EQ(actions(3), one);
}

INSTANTIATE_TEST_SUITE_P(BothPlanners, PlannerTest,
                         testing::Values(PlannerKnowledge::kMeasured, PlannerKnowledge::kOracle),
                         [](const testing::TestParamInfo<PlannerKnowledge>& info) {
                           return std::string(info.param == PlannerKnowledge::kMeasured ? "Mpc"
                                                                                        : "Oracle");
                         });

TEST(MpcTest, TheGuidancePlanStartsWithTheLawsOwnCommand) {
  // The oracle's model is the world, so lgvf's first planned command is lgvf's.
  const Scenario s = quick(load_scenario("strong-currents"));
  TrackingEnv env(s);
  env.reset(2);
  for (const bool aware : {false, true}) {
    MpcPolicy mpc(s, PlannerKnowledge::kOracle);
    mpc.reset(env, 2);
    LgvfPolicy law(s, LgvfGains{.current_aware = aware});
    law.reset(env, 2);
    std::vector<double> action(3);
    law.act(env, action);
    const std::vector<double> plan = mpc.guidance_plan(env, aware);
    ASSERT_EQ(plan.size(), 40u * 3u);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(plan[i], action[i]) << "aware " << aware;
  }
}

TEST(MpcTest, TheOracleWithTheWorldsOwnStepsPredictsTheWorldExactly) {
  // oracle_substeps = 0: the planning model is the world itself, so lgvf's plan over the
  // horizon is, command for command, what lgvf then does in the env.
  Scenario s = quick(load_scenario("strong-currents"));
  s.mpc.oracle_substeps = 0;
  for (const bool aware : {false, true}) {
    TrackingEnv env(s);
    env.reset(4);
    MpcPolicy mpc(s, PlannerKnowledge::kOracle);
    mpc.reset(env, 4);
    const std::vector<double> plan = mpc.guidance_plan(env, aware);
    LgvfPolicy law(s, LgvfGains{.current_aware = aware});
    law.reset(env, 4);
    std::vector<double> action(3);
    for (int k = 0; k < s.mpc.horizon_decisions; ++k) {
      law.act(env, action);
      for (int i = 0; i < 3; ++i) ASSERT_EQ(plan[k * 3 + i], action[i]) << k << " " << aware;
      env.step(std::span<const double>(action));
    }
  }
}

TEST(MpcTest, TheGradientForecastExtrapolatesTheMeasuredCurrent) {
  // In the vortices of strong-currents the fitted gradient predicts the current 0.3 m away
  // better than holding each AUV's own measurement; without current both forecasts are zero.
  const Scenario s = quick(load_scenario("strong-currents"));
  TrackingEnv env(s);
  env.reset(3);
  MpcPolicy mpc(s, PlannerKnowledge::kMeasured);
  mpc.reset(env, 3);
  std::vector<double> action(3);
  double error_gradient = 0.0, error_constant = 0.0;
  for (int k = 0; k < 200; ++k) {
    mpc.act(env, action);
    if (k >= 5) {
      const CurrentField::Snapshot field = env.model().current.at(env.world().time_s);
      for (int i = 0; i < 3; ++i) {
        const Vec2 q = env.world().auvs[i].position_m;
        for (const Vec2 offset : {Vec2{0.3, 0.0}, Vec2{0.0, 0.3}, Vec2{-0.3, 0.0}}) {
          const Vec2 truth = field.velocity(q + offset);
          error_gradient += norm(mpc.forecast_drift(i, q + offset) - truth);
          error_constant += norm(mpc.forecast_drift(i, q) - truth);
        }
      }
    }
    env.step(std::span<const double>(action));
  }
  EXPECT_LT(error_gradient, 0.8 * error_constant);

  TrackingEnv still(open_water());
  still.reset(1);
  MpcPolicy calm(open_water(), PlannerKnowledge::kMeasured);
  calm.reset(still, 1);
  calm.act(still, action);
  EXPECT_EQ(calm.forecast_drift(0, {5.0, 5.0}).x, 0.0);
  EXPECT_EQ(calm.forecast_drift(0, {5.0, 5.0}).y, 0.0);
}

TEST(MpcTest, IsRegisteredAsBaselines) {
  const std::vector<std::string>& names = classical_baseline_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "mpc"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "mpc-oracle"), names.end());
  const Scenario paper = load_scenario("paper");
  const auto policy = make_builtin_policy("mpc-oracle", paper);
  const auto figures = policy->diagnostics();
  ASSERT_FALSE(figures.empty());
  EXPECT_EQ(figures.front().first, "decisions");
}

TEST(MpcTest, RejectsAPlanOfTheWrongSize) {
  const Scenario s = quick(load_scenario("paper"));
  TrackingEnv env(s);
  env.reset(1);
  MpcPolicy mpc(s, PlannerKnowledge::kMeasured);
  mpc.reset(env, 1);
  const std::vector<double> plan(7, 0.0);
  EXPECT_THAT([&] { mpc.plan_cost(env, plan); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("120 yaw rates")));
}

TEST(MpcConfigTest, EveryKeyIsReadAndChecked) {
  const Scenario s = parse_scenario(
      "base = \"paper\"\n[mpc]\nhorizon_decisions = 7\nsamples = 3\niterations = 4\nthreads = 3\n"
      "noise_radps = 0.2\ntemperature = 2.0\ndiscount = 0.9\nguidance_candidates = false\n"
      "oracle_substeps = 0\ncurrent_forecast = \"constant\"\ncurrent_history_decisions = 9\n"
      "weight_outside_band = 2\nweight_distance = 3\nweight_spacing = 4\nweight_contact = 5\n"
      "weight_clearance = 6\nclearance_margin_m = 0.3\nweight_arena_exit = 7\n"
      "terminal_weight = 8\n",
      "mpc.toml");
  EXPECT_EQ(s.mpc.horizon_decisions, 7);
  EXPECT_EQ(s.mpc.samples, 3);
  EXPECT_EQ(s.mpc.iterations, 4);
  EXPECT_EQ(s.mpc.threads, 3);
  EXPECT_EQ(s.mpc.noise_radps, 0.2);
  EXPECT_EQ(s.mpc.temperature, 2.0);
  EXPECT_EQ(s.mpc.discount, 0.9);
  EXPECT_FALSE(s.mpc.guidance_candidates);
  EXPECT_EQ(s.mpc.oracle_substeps, 0);
  EXPECT_EQ(s.mpc.current_forecast, MpcCurrentForecast::kConstant);
  EXPECT_EQ(s.mpc.current_history_decisions, 9);
  EXPECT_EQ(s.mpc.weight_outside_band, 2.0);
  EXPECT_EQ(s.mpc.weight_distance, 3.0);
  EXPECT_EQ(s.mpc.weight_spacing, 4.0);
  EXPECT_EQ(s.mpc.weight_contact, 5.0);
  EXPECT_EQ(s.mpc.weight_clearance, 6.0);
  EXPECT_EQ(s.mpc.clearance_margin_m, 0.3);
  EXPECT_EQ(s.mpc.weight_arena_exit, 7.0);
  EXPECT_EQ(s.mpc.terminal_weight, 8.0);

  const struct {
    const char* line;
    const char* message;
  } bad[] = {
      {"horizon_decisions = 0", "mpc.horizon_decisions"},
      {"samples = 0", "mpc.samples"},
      {"iterations = 0", "mpc.iterations"},
      {"threads = 0", "mpc.threads"},
      {"threads = 65", "mpc.threads"},
      {"noise_radps = -0.1", "mpc.noise_radps"},
      {"temperature = 0", "mpc.temperature"},
      {"discount = 0", "mpc.discount"},
      {"discount = 1.5", "mpc.discount"},
      {"guidance_candidates = 1", "mpc.guidance_candidates"},
      {"oracle_substeps = -1", "mpc.oracle_substeps"},
      {"current_forecast = \"linear\"", "mpc.current_forecast"},
      {"current_history_decisions = 0", "mpc.current_history_decisions"},
      {"weight_outside_band = -1", "mpc.weight_outside_band"},
      {"weight_distance = nan", "mpc.weight_distance"},
      {"weight_spacing = -1", "mpc.weight_spacing"},
      {"weight_contact = -1", "mpc.weight_contact"},
      {"weight_clearance = inf", "mpc.weight_clearance"},
      {"clearance_margin_m = 0", "mpc.clearance_margin_m"},
      {"weight_arena_exit = -1", "mpc.weight_arena_exit"},
      {"terminal_weight = -1", "mpc.terminal_weight"},
      {"horizon = 5", "mpc.horizon"},
  };
  for (const auto& c : bad) {
    const std::string text = std::string("base = \"paper\"\n[mpc]\n") + c.line + "\n";
    EXPECT_THAT([&] { parse_scenario(text, "mpc.toml"); },
                testing::ThrowsMessage<ConfigError>(testing::HasSubstr(c.message)))
        << c.line;
  }
}

}  // namespace
}  // namespace auvtrack
