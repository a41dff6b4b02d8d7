#include "env/target_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/lgvf.h"
#include "env/tracking_env.h"
#include "env_fixtures.h"

namespace auvtrack {
namespace {

// The target's true state (x, y, vx, vy).
using State = std::array<double, 4>;

SensingConfig Config(SensingMode mode, TargetEstimatorKind estimator = TargetEstimatorKind::kEkf) {
  SensingConfig c;
  c.mode = mode;
  c.estimator = estimator;
  c.max_range_m = 1e3;
  c.detection_probability = 1.0;
  return c;
}

std::vector<SonarMeasurement> Measure(SonarSensor& sensor, double t, Vec2 target,
                                      const std::vector<Vec2>& sensors) {
  std::vector<SonarMeasurement> out;
  sensor.measure(t, target, sensors, out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Exact measurements

TEST(TargetEstimator, StartsAtThePrior) {
  SensingConfig c = Config(SensingMode::kRangeOnly);
  c.prior_mean_m = {3.0, -4.0};
  c.prior_position_sigma_m = 6.0;
  c.prior_velocity_sigma_mps = 0.5;
  c.process_noise_m2ps3 = 0.0;
  TargetEstimator estimator(c);
  estimator.reset(1);
  const TargetEstimate e = estimator.estimate_at(10.0);
  EXPECT_EQ(e.position_m.x, 3.0);
  EXPECT_EQ(e.position_m.y, -4.0);
  EXPECT_EQ(e.velocity_mps.x, 0.0);
  // Var x(t) = σ_p² + t² σ_v² with q = 0.
  EXPECT_DOUBLE_EQ(e.covariance[0], 36.0 + 100.0 * 0.25);
  EXPECT_DOUBLE_EQ(e.covariance[2], 10.0 * 0.25);
  EXPECT_DOUBLE_EQ(e.position_ellipse().major_sigma_m, std::sqrt(61.0));
}

TEST(TargetEstimator, RangeBearingWithoutNoiseIsExactAfterOneMeasurement) {
  SensingConfig c = Config(SensingMode::kRangeBearing);
  c.range_sigma_m = 0.0;
  c.bearing_sigma_rad = 0.0;
  c.process_noise_m2ps3 = 0.0;
  c.prior_mean_m = {-8.0, 9.0};
  SonarSensor sensor(c);
  sensor.reset(7);
  TargetEstimator estimator(c);
  estimator.reset(7);
  const Vec2 velocity{0.03, -0.02};
  const Vec2 start{1.0, 2.0};
  const std::vector<Vec2> auv{{6.0, 5.0}};
  estimator.process(0.0, Measure(sensor, 0.0, start, auv));
  TargetEstimate e = estimator.estimate_at(0.0);
  EXPECT_NEAR(e.position_m.x, start.x, 1e-6);
  EXPECT_NEAR(e.position_m.y, start.y, 1e-6);
  EXPECT_LT(e.position_ellipse().major_sigma_m, 1e-4);
  // The second fixes the velocity (constant-velocity target, q = 0).
  const Vec2 later = start + 2.0 * velocity;
  estimator.process(2.0, Measure(sensor, 2.0, later, auv));
  e = estimator.estimate_at(2.0);
  EXPECT_NEAR(e.position_m.x, later.x, 1e-6);
  EXPECT_NEAR(e.velocity_mps.x, velocity.x, 1e-6);
  EXPECT_NEAR(e.velocity_mps.y, velocity.y, 1e-6);
  // And the prediction follows the target.
  e = estimator.estimate_at(12.0);
  EXPECT_NEAR(e.position_m.x, (start + 12.0 * velocity).x, 1e-5);
  EXPECT_NEAR(e.position_m.y, (start + 12.0 * velocity).y, 1e-5);
}

// Two ranges at once fix the position (the circles' intersection on the prior's side).
TEST(TargetEstimator, RangeOnlyWithoutNoiseIsExactWithTwoSensors) {
  SensingConfig c = Config(SensingMode::kRangeOnly);
  c.range_sigma_m = 0.0;
  c.process_noise_m2ps3 = 0.0;
  c.prior_mean_m = {0.0, 0.0};
  c.prior_position_sigma_m = 5.0;
  SonarSensor sensor(c);
  sensor.reset(3);
  TargetEstimator estimator(c);
  estimator.reset(3);
  const Vec2 start{1.5, 2.5};
  const Vec2 velocity{-0.02, 0.01};
  const std::vector<Vec2> auvs{{10.0, 0.0}, {0.0, 10.0}};
  estimator.process(0.0, Measure(sensor, 0.0, start, auvs));
  TargetEstimate e = estimator.estimate_at(0.0);
  EXPECT_NEAR(e.position_m.x, start.x, 1e-6);
  EXPECT_NEAR(e.position_m.y, start.y, 1e-6);
  const Vec2 later = start + 3.0 * velocity;
  estimator.process(3.0, Measure(sensor, 3.0, later, auvs));
  e = estimator.estimate_at(3.0);
  EXPECT_NEAR(e.position_m.x, later.x, 1e-6);
  EXPECT_NEAR(e.position_m.y, later.y, 1e-6);
  EXPECT_NEAR(e.velocity_mps.x, velocity.x, 1e-6);
  EXPECT_NEAR(e.velocity_mps.y, velocity.y, 1e-6);
}

TEST(TargetEstimator, RefusesMeasurementsOutOfTimeOrder) {
  TargetEstimator estimator(Config(SensingMode::kRangeOnly));
  estimator.process(2.0, {});
  EXPECT_THROW(estimator.process(1.0, {}), std::logic_error);
}

// ---------------------------------------------------------------------------------------------
// Consistency: the normalised estimation error squared ε = eᵀ P⁻¹ e of the 4-dof state, averaged
// over N Monte-Carlo runs, lies in its two-sided 95% interval [χ²_{4N}(0.025), χ²_{4N}(0.975)]/N
// when the filter is consistent (Bar-Shalom, Li & Kirubarajan 2001, §5.4.2).

// χ²_k quantile by the Wilson–Hilferty approximation, k (1 − 2/(9k) + z √(2/(9k)))³ (Wilson &
// Hilferty 1931; accurate to well under 1% for k ≥ 100).
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}
constexpr double kZ975 = 1.959963984540054;  // standard normal 97.5% quantile

// eᵀ P⁻¹ e for a 4 × 4 SPD P (Cholesky).
double Nees(const State& truth, const TargetEstimate& e) {
  std::array<double, 4> d{truth[0] - e.position_m.x, truth[1] - e.position_m.y,
                          truth[2] - e.velocity_mps.x, truth[3] - e.velocity_mps.y};
  std::array<double, 16> l = e.covariance;
  for (int j = 0; j < 4; ++j) {
    double s = l[j * 4 + j];
    for (int k = 0; k < j; ++k) s -= l[j * 4 + k] * l[j * 4 + k];
    l[j * 4 + j] = std::sqrt(s);
    for (int i = j + 1; i < 4; ++i) {
      double t = l[i * 4 + j];
      for (int k = 0; k < j; ++k) t -= l[i * 4 + k] * l[j * 4 + k];
      l[i * 4 + j] = t / l[j * 4 + j];
    }
  }
  double nees = 0.0;
  for (int i = 0; i < 4; ++i) {  // y = L⁻¹ d, ε = |y|²
    double s = d[i];
    for (int k = 0; k < i; ++k) s -= l[i * 4 + k] * d[k];
    d[i] = s / l[i * 4 + i];
    nees += d[i] * d[i];
  }
  return nees;
}

// The mean NEES after each of `epochs` measurement times (1 s apart) over `runs` runs: the truth
// starts from a draw of the prior and moves with the filter's own white-acceleration model.
std::vector<double> MeanNees(const SensingConfig& c, int runs, int epochs) {
  const std::vector<Vec2> sensors{{10.0, 0.0}, {-9.0, 6.0}, {-2.0, -11.0}};
  std::vector<double> mean(epochs, 0.0);
  for (int run = 0; run < runs; ++run) {
    Rng truth_rng(1000 + run);
    State x{c.prior_mean_m.x + c.prior_position_sigma_m * truth_rng.normal(),
            c.prior_mean_m.y + c.prior_position_sigma_m * truth_rng.normal(),
            c.prior_velocity_sigma_mps * truth_rng.normal(),
            c.prior_velocity_sigma_mps * truth_rng.normal()};
    SonarSensor sensor(c);
    sensor.reset(2000 + run);
    TargetEstimator estimator(c);
    estimator.reset(3000 + run);
    const double dt = 1.0, q = c.process_noise_m2ps3;
    for (int k = 0; k < epochs; ++k) {
      const double t = dt * (k + 1);
      for (int a = 0; a < 2; ++a) {  // exact discretisation of the white-acceleration model
        const double n1 = truth_rng.normal(), n2 = truth_rng.normal();
        x[a] += dt * x[a + 2] + std::sqrt(q * dt * dt * dt / 3.0) * n1;
        x[a + 2] += 0.5 * std::sqrt(3.0 * q * dt) * n1 + 0.5 * std::sqrt(q * dt) * n2;
      }
      estimator.process(t, Measure(sensor, t, {x[0], x[1]}, sensors));
      mean[k] += Nees(x, estimator.estimate_at(t)) / runs;
    }
  }
  return mean;
}

void ExpectConsistent(const SensingConfig& c) {
  constexpr int kRuns = 200;
  const double k = 4.0 * kRuns;
  const double low = ChiSquareQuantile(k, -kZ975) / kRuns;
  const double high = ChiSquareQuantile(k, kZ975) / kRuns;
  const std::vector<double> nees = MeanNees(c, kRuns, 40);
  for (const int epoch : {5, 20, 40}) {
    SCOPED_TRACE(epoch);
    EXPECT_GT(nees[epoch - 1], low);
    EXPECT_LT(nees[epoch - 1], high);
  }
}

TEST(TargetEstimatorConsistency, WilsonHilfertyQuantiles) {
  // χ²_800 quantiles: 2.5% 723.5, 97.5% 880.3 (exact values to 0.1).
  EXPECT_NEAR(ChiSquareQuantile(800, -kZ975), 723.5, 0.2);
  EXPECT_NEAR(ChiSquareQuantile(800, kZ975), 880.3, 0.2);
}

TEST(TargetEstimatorConsistency, RangeBearingEkfNeesIsWithinItsBounds) {
  SensingConfig c = Config(SensingMode::kRangeBearing);
  c.range_sigma_m = 0.1;
  c.bearing_sigma_rad = 0.01;
  c.process_noise_m2ps3 = 1e-4;
  c.prior_mean_m = {1.0, -1.0};
  c.prior_position_sigma_m = 3.0;
  c.prior_velocity_sigma_mps = 0.1;
  ExpectConsistent(c);
}

TEST(TargetEstimatorConsistency, RangeOnlyEkfNeesIsWithinItsBounds) {
  SensingConfig c = Config(SensingMode::kRangeOnly);
  c.range_sigma_m = 0.1;
  c.process_noise_m2ps3 = 1e-4;
  c.prior_mean_m = {1.0, -1.0};
  c.prior_position_sigma_m = 1.0;
  c.prior_velocity_sigma_mps = 0.1;
  ExpectConsistent(c);
}

// ---------------------------------------------------------------------------------------------
// Particle filter

TEST(TargetEstimatorParticle, ConvergesToTheTruthFromAWidePrior) {
  SensingConfig c = Config(SensingMode::kRangeOnly, TargetEstimatorKind::kParticle);
  c.range_sigma_m = 0.1;
  c.process_noise_m2ps3 = 1e-6;
  c.particles = 2000;
  c.prior_mean_m = {0.0, 0.0};
  c.prior_position_sigma_m = 5.0;
  c.prior_velocity_sigma_mps = 0.02;
  const std::vector<Vec2> sensors{{10.0, 0.0}, {-9.0, 6.0}, {-2.0, -11.0}};
  SonarSensor sensor(c);
  sensor.reset(11);
  TargetEstimator estimator(c);
  estimator.reset(12);
  const Vec2 start{2.0, 3.0}, velocity{0.01, -0.005};
  for (int k = 0; k <= 60; ++k) {
    const double t = 2.0 * k;
    estimator.process(t, Measure(sensor, t, start + t * velocity, sensors));
  }
  const TargetEstimate e = estimator.estimate_at(120.0);
  const Vec2 truth = start + 120.0 * velocity;
  EXPECT_LT(norm(e.position_m - truth), 0.1);
  EXPECT_LT(norm(e.velocity_mps - velocity), 0.01);
  EXPECT_LT(e.position_ellipse().major_sigma_m, 0.2);
}

TEST(TargetEstimatorParticle, SameSeedSameEstimates) {
  SensingConfig c = Config(SensingMode::kRangeOnly, TargetEstimatorKind::kParticle);
  c.particles = 300;
  const std::vector<Vec2> sensors{{10.0, 0.0}, {-9.0, 6.0}};
  const auto run = [&](std::uint64_t seed) {
    SonarSensor sensor(c);
    sensor.reset(seed);
    TargetEstimator estimator(c);
    estimator.reset(seed + 1);
    std::vector<double> xs;
    for (int k = 0; k < 10; ++k) {
      estimator.process(k, Measure(sensor, k, {1.0, 2.0}, sensors));
      xs.push_back(estimator.estimate_at(k).position_m.x);
    }
    return xs;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

// ---------------------------------------------------------------------------------------------
// Sensor

TEST(SonarSensor, RespectsTheMaximumRangeAndTheDetectionProbability) {
  SensingConfig c = Config(SensingMode::kRangeBearing);
  c.max_range_m = 10.0;
  c.detection_probability = 0.3;
  SonarSensor sensor(c);
  sensor.reset(99);
  // In range, just beyond it, exactly at it.
  const std::vector<Vec2> auvs{{5.0, 0.0}, {10.000001, 0.0}, {0.0, 10.0}};
  constexpr int kTimes = 20000;
  int near = 0, at = 0;
  for (int k = 0; k < kTimes; ++k) {
    for (const SonarMeasurement& m : Measure(sensor, k, {0.0, 0.0}, auvs)) {
      EXPECT_NE(m.sensor_m.x, 10.000001) << "a contact beyond the maximum range";
      (m.sensor_m.x == 5.0 ? near : at) += 1;
      EXPECT_EQ(m.time_s, k);
    }
  }
  // Binomial(20000, 0.3): σ = 65; 5σ bounds.
  EXPECT_NEAR(near, 0.3 * kTimes, 325);
  EXPECT_NEAR(at, 0.3 * kTimes, 325);
}

TEST(SonarSensor, NoiseHasTheConfiguredSpread) {
  SensingConfig c = Config(SensingMode::kRangeBearing);
  c.range_sigma_m = 0.2;
  c.bearing_sigma_rad = 0.05;
  SonarSensor sensor(c);
  sensor.reset(5);
  double sr = 0.0, sr2 = 0.0, sb2 = 0.0;
  constexpr int kTimes = 20000;
  const Vec2 target{3.0, 4.0};  // range 5, bearing atan2(4, 3)
  for (int k = 0; k < kTimes; ++k) {
    const SonarMeasurement m = Measure(sensor, k, target, {{0.0, 0.0}}).at(0);
    sr += m.range_m - 5.0;
    sr2 += (m.range_m - 5.0) * (m.range_m - 5.0);
    const double eb = m.bearing_rad - std::atan2(4.0, 3.0);
    sb2 += eb * eb;
  }
  EXPECT_NEAR(sr / kTimes, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sr2 / kTimes), 0.2, 0.005);
  EXPECT_NEAR(std::sqrt(sb2 / kTimes), 0.05, 0.00125);
}

// ---------------------------------------------------------------------------------------------
// In the env

Scenario SensingScenario(SensingMode mode, TargetEstimatorKind estimator) {
  Scenario s = test::three_auvs_near_the_obstacle();
  s.time.max_decisions = 60;
  s.sensing.mode = mode;
  s.sensing.estimator = estimator;
  s.sensing.max_range_m = 40.0;
  s.sensing.particles = 500;
  return s;
}

TEST(TrackingEnvSensing, PerfectEstimateIsTheTruth) {
  TrackingEnv env(test::three_auvs_near_the_obstacle());
  env.reset(4);
  EXPECT_EQ(env.sensing(), nullptr);
  EXPECT_EQ(env.observation_layout().offset_of("target_uncertainty"), -1);
  const std::vector<double> actions{0.1, -0.2, 0.3};
  for (int k = 0; k < 5; ++k) {
    env.step(std::span<const double>(actions));
    EXPECT_EQ(env.target_estimate().position_m.x, env.world().target.position_m.x);
    EXPECT_EQ(env.target_estimate().position_m.y, env.world().target.position_m.y);
    EXPECT_EQ(env.target_estimate().velocity_mps.x, env.world().target.ground_velocity_mps.x);
    EXPECT_EQ(env.target_estimate().velocity_mps.y, env.world().target.ground_velocity_mps.y);
  }
  EXPECT_EQ(env.metrics().estimation_rmse_m, 0.0);
}

TEST(TrackingEnvSensing, ObservationUsesTheEstimateAndItsUncertainty) {
  Scenario s = SensingScenario(SensingMode::kRangeOnly, TargetEstimatorKind::kEkf);
  s.observation.frame = ObservationFrame::kWorld;
  TrackingEnv env(s);
  env.reset(8);
  const std::vector<double> actions{0.0, 0.0, 0.0};
  env.step(std::span<const double>(actions));
  const ObservationLayout& layout = env.observation_layout();
  EXPECT_EQ(env.observation_size(),
            TrackingEnv(test::three_auvs_near_the_obstacle()).observation_size() + 4);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  env.write_observations(obs.data());
  const TargetEstimate& e = env.target_estimate();
  EXPECT_NE(e.position_m.x, env.world().target.position_m.x);
  const double scale = s.observation.position_scale_m;
  const int rel = layout.offset_of("target_rel");
  EXPECT_EQ(obs[rel],
            static_cast<float>((1.0 / scale) * (e.position_m - env.world().auvs[0].position_m).x));
  const int vel = layout.offset_of("target_vel");
  EXPECT_EQ(obs[vel], static_cast<float>((1.0 / s.auv.speed_mps) * e.velocity_mps.x));
  const int u = layout.offset_of("target_uncertainty");
  ASSERT_GE(u, 0);
  const TargetEstimate::Ellipse ellipse = e.position_ellipse();
  EXPECT_EQ(obs[u], static_cast<float>((1.0 / scale) * ellipse.major_sigma_m));
  EXPECT_EQ(obs[u + 1], static_cast<float>((1.0 / scale) * ellipse.minor_sigma_m));
  const Vec2 a = ellipse.major_axis;
  EXPECT_NEAR(obs[u + 2], a.x * a.x - a.y * a.y, 1e-6);
  EXPECT_NEAR(obs[u + 3], 2.0 * a.x * a.y, 1e-6);
  EXPECT_GE(obs[u], obs[u + 1]);
}

TEST(TrackingEnvSensing, DelayedContactsReachTheEstimatorLater) {
  Scenario s = SensingScenario(SensingMode::kRangeBearing, TargetEstimatorKind::kEkf);
  s.sensing.measurement_period_s = 2.0;
  s.sensing.sharing_delay_s = 3.0;
  TrackingEnv env(s);
  env.reset(2);
  // Taken at decisions 0, 2, 4, …, fused 3 decisions later; 3 AUVs all in range.
  std::vector<int> fused{env.sensing()->contacts_fused()};
  std::vector<std::size_t> taken{env.sensing()->last_contacts().size()};
  const std::vector<double> actions{0.0, 0.0, 0.0};
  for (int k = 1; k <= 8; ++k) {
    env.step(std::span<const double>(actions));
    fused.push_back(env.sensing()->contacts_fused());
    taken.push_back(env.sensing()->last_contacts().size());
  }
  EXPECT_EQ(fused, (std::vector<int>{0, 0, 0, 3, 3, 6, 6, 9, 9}));
  EXPECT_EQ(taken, (std::vector<std::size_t>{3, 0, 3, 0, 3, 0, 3, 0, 3}));
  // Before the first fused contact the estimate is the prior.
  TrackingEnv fresh(s);
  fresh.reset(2);
  EXPECT_EQ(fresh.target_estimate().position_m.x, s.sensing.prior_mean_m.x);
}

TEST(TrackingEnvSensing, MetricsHaveTheEstimationRmse) {
  TrackingEnv env(SensingScenario(SensingMode::kRangeOnly, TargetEstimatorKind::kParticle));
  env.reset(6);
  const std::vector<double> actions{0.0, 0.1, -0.1};
  double sum = 0.0;
  int steps = 0;
  while (!env.done()) {
    env.step(std::span<const double>(actions));
    sum += norm_squared(env.target_estimate().position_m - env.world().target.position_m);
    ++steps;
  }
  EXPECT_DOUBLE_EQ(env.metrics().estimation_rmse_m, std::sqrt(sum / steps));
  EXPECT_GT(env.metrics().estimation_rmse_m, 0.0);
}

TEST(TrackingEnvSensing, SameSeedSameEstimateSequence) {
  for (const TargetEstimatorKind kind :
       {TargetEstimatorKind::kEkf, TargetEstimatorKind::kParticle}) {
    const Scenario s = SensingScenario(SensingMode::kRangeOnly, kind);
    const auto run = [&](std::uint64_t seed) {
      TrackingEnv env(s);
      env.reset(seed);
      std::vector<double> out;
      const std::vector<double> actions{0.2, 0.0, -0.2};
      for (int k = 0; k < 20; ++k) {
        env.step(std::span<const double>(actions));
        out.push_back(env.target_estimate().position_m.x);
        out.push_back(env.target_estimate().velocity_mps.y);
      }
      return out;
    };
    EXPECT_EQ(run(31), run(31));
    EXPECT_NE(run(31), run(32));
  }
}

// The sonar draws from its own stream: the world (AUV headings, the target) is the same as with
// perfect sensing.
TEST(TrackingEnvSensing, SensingLeavesTheWorldStreamAlone) {
  TrackingEnv perfect(test::three_auvs_near_the_obstacle());
  TrackingEnv sonar(SensingScenario(SensingMode::kRangeBearing, TargetEstimatorKind::kEkf));
  perfect.reset(17);
  sonar.reset(17);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(perfect.world().auvs[i].heading_rad, sonar.world().auvs[i].heading_rad);
  }
}

// Before any contact the lgvf controller circles the prior mean.
TEST(TrackingEnvSensing, LgvfHeadsForThePriorMeanBeforeContact) {
  Scenario s = SensingScenario(SensingMode::kRangeOnly, TargetEstimatorKind::kEkf);
  s.sensing.max_range_m = 1e-3;  // never a contact
  s.sensing.prior_mean_m = {-5.0, 10.0};
  s.sensing.process_noise_m2ps3 = 0.0;
  s.time.max_decisions = 600;
  TrackingEnv env(s);
  env.reset(1);
  LgvfPolicy policy(s);
  policy.reset(env, 1);
  std::vector<double> actions(3);
  while (!env.done()) {
    policy.act(env, actions);
    env.step(std::span<const double>(actions));
  }
  for (const VehicleState& auv : env.world().auvs) {
    EXPECT_NEAR(norm(auv.position_m - Vec2{-5.0, 10.0}), 2.0, 0.5);
  }
  EXPECT_EQ(env.sensing()->contacts_fused(), 0);
}

}  // namespace
}  // namespace auvtrack
