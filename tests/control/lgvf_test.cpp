#include "control/lgvf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "eval/evaluate.h"

namespace auvtrack {
namespace {

constexpr std::uint64_t kSeed = 1000;

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

// Mean over episodes of each AUV's success.
std::vector<double> mean_success(const EvaluationResult& r) {
  std::vector<double> mean(r.episodes.at(0).per_auv_success.size(), 0.0);
  for (const EpisodeMetrics& m : r.episodes) {
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += m.per_auv_success[i];
  }
  for (double& x : mean) x /= static_cast<double>(r.episodes.size());
  return mean;
}

int total_collisions(const EvaluationResult& r) {
  int n = 0;
  for (const EpisodeMetrics& m : r.episodes) {
    for (int c : m.collisions) n += c;
  }
  return n;
}

double mean_formation_error(const EvaluationResult& r) {
  double sum = 0.0;
  for (const EpisodeMetrics& m : r.episodes) sum += m.formation_error_m;
  return sum / static_cast<double>(r.episodes.size());
}

// A still target at the origin, no current, no obstacle; AUVs placed by hand.
Scenario still_target(std::vector<Vec2> starts, double heading_rad) {
  Scenario s;
  s.auv.starts_m = std::move(starts);
  s.auv.heading_min_rad = s.auv.heading_max_rad = heading_rad;
  s.target.speed_mps = 0.0;
  return s;
}

// ---- The field itself --------------------------------------------------------------------

TEST(LgvfFieldTest, HasUnitSpeedEverywhere) {
  for (double direction : {1.0, -1.0}) {
    for (double x = -30.0; x <= 30.0; x += 0.7) {
      for (double y = -30.0; y <= 30.0; y += 1.3) {
        const Vec2 f = lgvf::guidance_field({x, y}, 2.0, direction);
        EXPECT_NEAR(norm(f), 1.0, 1e-12) << x << ", " << y;
      }
    }
  }
  EXPECT_NEAR(norm(lgvf::guidance_field({0.0, 0.0}, 2.0, 1.0)), 1.0, 1e-15);
}

TEST(LgvfFieldTest, IsTheUnitTangentOnTheCircle) {
  for (double radius : {0.5, 2.0, 7.0}) {
    for (double theta = -3.0; theta < 3.2; theta += 0.25) {
      const Vec2 p{radius * std::cos(theta), radius * std::sin(theta)};
      const Vec2 ccw = lgvf::guidance_field(p, radius, 1.0);
      const Vec2 cw = lgvf::guidance_field(p, radius, -1.0);
      EXPECT_NEAR(dot(ccw, p), 0.0, 1e-12);
      EXPECT_NEAR(norm(ccw), 1.0, 1e-12);
      EXPECT_NEAR(cross(p, ccw), radius, 1e-12);  // counter-clockwise
      EXPECT_NEAR(dot(cw, p), 0.0, 1e-12);
      EXPECT_NEAR(cross(p, cw), -radius, 1e-12);  // clockwise
    }
  }
}

TEST(LgvfFieldTest, PointsAtTheTargetFarAwayAndOutwardInside) {
  for (double theta = -3.0; theta < 3.2; theta += 0.5) {
    const Vec2 u{std::cos(theta), std::sin(theta)};
    // Radial component −(r² − r0²)/(r² + r0²): 1 − 8e−8 at r = 10⁴, r0 = 2.
    EXPECT_GT(dot(lgvf::guidance_field(1e4 * u, 2.0, 1.0), -1.0 * u), 1.0 - 1e-7);
    EXPECT_GT(dot(lgvf::guidance_field(20.0 * u, 2.0, 1.0), -1.0 * u), 0.98);
    EXPECT_GT(dot(lgvf::guidance_field(1.0 * u, 2.0, 1.0), u), 0.5);  // inside: outward
  }
}

TEST(LgvfFieldTest, AlphaGivesTheAuvSpeedExactlyWhenARootExists) {
  const double v = 0.1;
  for (double bx = -0.09; bx <= 0.09; bx += 0.03) {
    for (double by = -0.06; by <= 0.06; by += 0.03) {
      for (double theta = -3.0; theta < 3.2; theta += 0.4) {
        const Vec2 b{bx, by};
        if (norm(b) >= v) continue;
        const Vec2 f{std::cos(theta), std::sin(theta)};
        const std::optional<double> alpha = lgvf::speed_along(b, f, v);
        ASSERT_TRUE(alpha.has_value());  // |b| < v: always a positive root
        EXPECT_GE(*alpha, 0.0);
        EXPECT_NEAR(norm(b + *alpha * f), v, 1e-15);
      }
    }
  }
  // |b| > v: with b against f two positive roots, the larger is taken.
  const Vec2 f{1.0, 0.0};
  const std::optional<double> alpha = lgvf::speed_along({-0.2, 0.05}, f, v);
  ASSERT_TRUE(alpha.has_value());
  EXPECT_NEAR(*alpha, 0.2 + std::sqrt(v * v - 0.05 * 0.05), 1e-15);
  EXPECT_NEAR(norm(Vec2{-0.2, 0.05} + *alpha * f), v, 1e-15);
  // |b| > v along or across f: the AUV is outrun.
  EXPECT_FALSE(lgvf::speed_along({0.2, 0.0}, f, v).has_value());
  EXPECT_FALSE(lgvf::speed_along({-0.2, 0.15}, f, v).has_value());
}

TEST(LgvfFieldTest, WrapsAnglesIntoMinusPiPi) {
  EXPECT_NEAR(lgvf::wrap_angle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-12);
  EXPECT_NEAR(lgvf::wrap_angle(-3.0 * kPi / 2.0), kPi / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(lgvf::wrap_angle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(lgvf::wrap_angle(0.25), 0.25);
}

// ---- The policy's pieces -----------------------------------------------------------------

TEST(LgvfPolicyTest, IsRegisteredAsABuiltinPolicy) {
  const std::vector<std::string>& names = builtin_policy_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "lgvf"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "straight"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "random"), names.end());
  const Scenario paper = load_scenario("paper");
  EXPECT_NE(dynamic_cast<LgvfPolicy*>(make_builtin_policy("lgvf", paper).get()), nullptr);
}

TEST(LgvfPolicyTest, RejectsBadGains) {
  const Scenario paper = load_scenario("paper");
  LgvfGains g;
  g.orbit_direction = 0.5;
  EXPECT_THROW(LgvfPolicy(paper, g), std::invalid_argument);
  g = {};
  g.radius_modulation_m = -0.1;
  EXPECT_THROW(LgvfPolicy(paper, g), std::invalid_argument);
  g = {};
  g.approach_widening = 1.0;
  EXPECT_THROW(LgvfPolicy(paper, g), std::invalid_argument);
}

TEST(LgvfPolicyTest, DefaultsFollowTheScenario) {
  const Scenario paper = load_scenario("paper");
  const LgvfPolicy p(paper);
  EXPECT_DOUBLE_EQ(p.heading_gain_per_s(), 1.0);  // 1 / decision_dt_s
  EXPECT_DOUBLE_EQ(p.radius_low_m(), 1.85);       // r0 − Δ
  EXPECT_DOUBLE_EQ(p.radius_high_m(), 2.15);      // r0 + Δ, inside (1.8 + m, 2.2 − m)
  EXPECT_DOUBLE_EQ(LgvfPolicy(load_scenario("paper-literal")).heading_gain_per_s(), 10.0);
}

TEST(LgvfPolicyTest, SpreadsByRadiusModulation) {
  // AUVs on the circle (inside the band: no approach widening) at phases 0, 0.3 and π.
  const std::vector<double> phases{0.0, 0.3, kPi};
  std::vector<Vec2> starts;
  for (double a : phases) starts.push_back({2.0 * std::cos(a), 2.0 * std::sin(a)});
  const Scenario s = still_target(starts, 0.0);
  TrackingEnv env(s);
  env.reset(1);
  LgvfPolicy p(s);
  p.reset(env, 1);
  std::vector<double> w(3);
  p.act(env, w);
  const double k = p.gains().spread_gain_m_per_rad;
  // Counter-clockwise order 0 → 0.3 → π → 0: gaps 0.3, π − 0.3, π.
  EXPECT_DOUBLE_EQ(p.radii_m()[0], p.radius_high_m());  // crowds the AUV ahead: falls back
  EXPECT_DOUBLE_EQ(p.radii_m()[1], p.radius_low_m());   // big gap ahead: catches up
  EXPECT_NEAR(p.radii_m()[2], 2.0 - k * 0.5 * (kPi - (kPi - 0.3)), 1e-12);

  // Equal gaps: every radius is r0; one AUV: r0.
  std::vector<Vec2> even;
  for (int i = 0; i < 3; ++i) {
    even.push_back({2.0 * std::cos(2.0 * kPi * i / 3.0), 2.0 * std::sin(2.0 * kPi * i / 3.0)});
  }
  const Scenario se = still_target(even, 0.0);
  TrackingEnv env_even(se);
  env_even.reset(1);
  LgvfPolicy pe(se);
  pe.reset(env_even, 1);
  pe.act(env_even, w);
  for (double r : pe.radii_m()) EXPECT_NEAR(r, 2.0, 1e-12);

  const Scenario s1 = still_target({{2.0, 0.0}}, 0.0);
  TrackingEnv env1(s1);
  env1.reset(1);
  LgvfPolicy p1(s1);
  p1.reset(env1, 1);
  std::vector<double> w1(1);
  p1.act(env1, w1);
  EXPECT_DOUBLE_EQ(p1.radii_m()[0], 2.0);
}

TEST(LgvfPolicyTest, SwimsAtTheAuvSpeed) {
  const Scenario paper = load_scenario("paper");
  TrackingEnv env(paper);
  env.reset(3);
  LgvfPolicy p(paper);
  p.reset(env, 3);
  std::vector<double> w(env.num_agents());
  for (int k = 0; k < 600 && !env.done(); ++k) {
    p.act(env, w);
    for (int i = 0; i < env.num_agents(); ++i) {
      EXPECT_FALSE(p.outrun()[i]);
      EXPECT_NEAR(norm(p.water_velocities_mps()[i]), paper.auv.speed_mps, 1e-12);
      EXPECT_GE(w[i], paper.auv.yaw_rate_min_radps);
      EXPECT_LE(w[i], paper.auv.yaw_rate_max_radps);
    }
    env.step(std::span<const double>(w));
  }
}

TEST(LgvfPolicyTest, FallsBackAlongTheFieldWhenOutrun) {
  // The target flees at 0.3 m/s, three times the AUV's speed.
  Scenario s = still_target({{-10.0, 0.0}}, 0.0);
  s.target.speed_mps = 0.3;
  s.target.heading_rad = 0.0;
  TrackingEnv env(s);
  env.reset(1);
  LgvfPolicy p(s);
  p.reset(env, 1);
  std::vector<double> w(1);
  p.act(env, w);
  ASSERT_TRUE(p.outrun()[0]);
  const Vec2 rel = env.world().auvs[0].position_m - env.world().target.position_m;
  const Vec2 f = lgvf::guidance_field(rel, 2.0, 1.0);
  EXPECT_NEAR(p.water_velocities_mps()[0].x, 0.1 * f.x, 1e-15);
  EXPECT_NEAR(p.water_velocities_mps()[0].y, 0.1 * f.y, 1e-15);
}

TEST(LgvfPolicyTest, HeadingConvergesWithinOneDecisionWithoutOscillating) {
  // One AUV 10 m from a still target, its heading 0.8 rad off the field (< ω_max·1 s).
  const Vec2 start{10.0, 0.0};
  const Vec2 f = lgvf::guidance_field(start, 2.0, 1.0);
  const double psi0 = std::atan2(f.y, f.x);
  const Scenario s = still_target({start}, psi0 + 0.8);

  // Without the feed-forward the loop is deadbeat: one decision ends exactly on ψ.
  {
    LgvfGains g;
    g.heading_feedforward = 0.0;
    TrackingEnv env(s);
    env.reset(1);
    LgvfPolicy p(s, g);
    p.reset(env, 1);
    std::vector<double> w(1);
    p.act(env, w);
    EXPECT_NEAR(p.desired_headings_rad()[0], psi0, 1e-12);
    EXPECT_NEAR(w[0], -0.8, 1e-12);
    env.step(std::span<const double>(w));
    EXPECT_NEAR(lgvf::wrap_angle(env.world().auvs[0].heading_rad - psi0), 0.0, 1e-9);
  }
  // With the defaults: after the first decision the heading error stays tiny.
  {
    TrackingEnv env(s);
    env.reset(1);
    LgvfPolicy p(s);
    p.reset(env, 1);
    std::vector<double> w(1);
    double worst = 0.0;
    for (int k = 0; k < 400; ++k) {
      p.act(env, w);
      const double error =
          lgvf::wrap_angle(p.desired_headings_rad()[0] - env.world().auvs[0].heading_rad);
      if (k == 0) {
        EXPECT_NEAR(error, -0.8, 1e-12);
      } else {
        worst = std::max(worst, std::abs(error));
      }
      env.step(std::span<const double>(w));
    }
    EXPECT_LT(worst, 0.01);  // measured 0.0041 rad (the field's curvature within a decision)
    const double d = norm(env.world().auvs[0].position_m);
    EXPECT_NEAR(d, 2.0, 1e-3);  // on the circle: measured 2e-5 m off
  }
}

TEST(LgvfPolicyTest, ReversesAtTheArenaEdgeInsteadOfLeaving) {
  // A still target 1 m from the west edge: the circle crosses it, so the AUVs have to turn
  // back and forth on the east arc.
  Scenario s = still_target({{-10.0, 3.0}, {-10.0, -3.0}}, kPi);
  s.target.start_m = {-19.0, 0.0};
  s.time.max_decisions = 1000;
  LgvfPolicy p(s);
  const EvaluationResult r = evaluate_policy(s, p, 3, kSeed);
  for (const EpisodeMetrics& m : r.episodes) {
    EXPECT_FALSE(m.left_arena);
    EXPECT_EQ(m.num_decisions, 1000);
  }
  EXPECT_GT(p.reversals(), 5);
  for (double x : mean_success(r)) EXPECT_GT(x, 0.9);
  EXPECT_EQ(total_collisions(r), 0);
}

// ---- Presets -----------------------------------------------------------------------------

TEST(LgvfPresetTest, PaperTracksEveryAuvOnTheCircle) {
  const Scenario paper = load_scenario("paper");
  LgvfPolicy p(paper);
  const EvaluationResult r = evaluate_policy(paper, p, 20, kSeed);
  for (const EpisodeMetrics& m : r.episodes) {
    for (int c : m.first_contact_step) EXPECT_GT(c, 0);
    // The straight target itself leaves the arena at decision 1961 (x = −20): every paper
    // episode ends there, whatever the AUVs do, so success ≤ ≈ 0.978.
    EXPECT_EQ(m.num_decisions, 1961);
  }
  // Measured (20 episodes, seed 1000): 0.9755, 0.9774, 0.9778.
  for (double x : mean_success(r)) EXPECT_GE(x, 0.95);
  EXPECT_EQ(total_collisions(r), 0);
  // Measured 0.296 m: the spread transient after first contact (≈ 0.7 → 0.11 m within
  // ≈ 300 s), the residual of the phase-dependent relative speed (0.11 m: the target's
  // 0.01 m/s is 10% of the AUV's) and the squeeze along the arena edge at the end.
  EXPECT_LT(mean_formation_error(r), 0.35);
}

TEST(LgvfPresetTest, PaperClockwiseAlsoWorks) {
  const Scenario paper = load_scenario("paper");
  LgvfGains g;
  g.orbit_direction = -1.0;
  LgvfPolicy p(paper, g);
  const EvaluationResult r = evaluate_policy(paper, p, 10, kSeed);
  for (double x : mean_success(r)) EXPECT_GE(x, 0.95);
  EXPECT_EQ(total_collisions(r), 0);
}

TEST(LgvfPresetTest, WorksForOneToFiveAuvs) {
  const std::vector<std::vector<Vec2>> teams = {
      {{-15.0, 10.0}},
      {{16.0, 16.0}, {-16.0, -16.0}},
      {{16.0, 16.0}, {-16.0, 16.0}, {-16.0, -16.0}, {16.0, -16.0}},
      {{16.0, 16.0}, {-16.0, 16.0}, {-16.0, -16.0}, {16.0, -16.0}, {0.0, -17.0}},
      {{16.0, 16.0}, {16.0, 15.0}, {16.0, 14.0}, {15.0, 16.0}, {15.0, 15.0}},  // a tight pack
  };
  for (const std::vector<Vec2>& starts : teams) {
    Scenario s = load_scenario("paper");
    s.auv.starts_m = starts;
    LgvfPolicy p(s);
    const EvaluationResult r = evaluate_policy(s, p, 20, kSeed);
    SCOPED_TRACE("L = " + std::to_string(starts.size()));
    for (const EpisodeMetrics& m : r.episodes) {
      for (int c : m.first_contact_step) EXPECT_GT(c, 0);
    }
    // Measured worst AUV: 0.978 (L = 1), 0.977 (2), 0.955 (4), 0.928 (5), 0.929 (pack).
    for (double x : mean_success(r)) EXPECT_GE(x, 0.9);
    EXPECT_EQ(total_collisions(r), 0);
  }
}

TEST(LgvfPresetTest, PaperLiteralNeverReachesTheCircle) {
  // The time-scale reading (docs/model.md#time-scale): 2000 decisions of 0.1 s = 200 s, in which an
  // AUV covers 20 m of the ≈ 22 m.
  const Scenario literal = load_scenario("paper-literal");
  LgvfPolicy p(literal);
  const EvaluationResult r = evaluate_policy(literal, p, 5, kSeed);
  for (const EpisodeMetrics& m : r.episodes) {
    EXPECT_EQ(m.num_decisions, 2000);
    for (int c : m.first_contact_step) EXPECT_EQ(c, -1);
    for (double x : m.per_auv_success) EXPECT_EQ(x, 0.0);
    EXPECT_EQ(m.system_success, 0.0);
  }
}

TEST(LgvfPresetTest, StrongCurrentsRunWithFiniteMetrics) {
  // The Fig. 2 vortices peak near 0.2 m/s, twice the AUV speed: where the current is
  // stronger than the AUV no heading keeps it on the circle or off the obstacle (the vortex
  // at (10, 5.2) sweeps ≈ 0.2 m/s past the obstacle at (7, 8)). Measured (20 episodes):
  // per-AUV success 0.021, 0.062, 0.060; system 0.078; ≈ 150 obstacle-contact decisions per
  // episode (15 onsets), no AUV–AUV contact, nobody leaves the arena. So only finiteness and
  // the absence of AUV–AUV contact are asserted.
  const Scenario strong = load_scenario("strong-currents");
  LgvfPolicy p(strong);
  const EvaluationResult r = evaluate_policy(strong, p, 5, kSeed);
  for (const EpisodeMetrics& m : r.episodes) {
    for (double x : m.per_auv_success) {
      EXPECT_TRUE(std::isfinite(x));
      EXPECT_GE(x, 0.0);
      EXPECT_LE(x, 1.0);
    }
    EXPECT_TRUE(std::isfinite(m.system_success));
    EXPECT_TRUE(std::isfinite(m.formation_error_m));
  }
  for (double x : r.returns) EXPECT_TRUE(std::isfinite(x));

  TrackingEnv env(strong);
  env.reset(evaluation_episode_seed(kSeed, 0));
  p.reset(env, 0);
  std::vector<double> w(env.num_agents());
  while (!env.done()) {
    p.act(env, w);
    env.step(std::span<const double>(w));
    for (const AuvContacts& c : env.world().contacts) EXPECT_FALSE(c.with_auv);
  }
}

TEST(LgvfPresetTest, IsDeterministic) {
  const Scenario paper = load_scenario("paper");
  LgvfPolicy a(paper), b(paper);
  const EvaluationResult ra = evaluate_policy(paper, a, 3, 7);
  const EvaluationResult rb = evaluate_policy(paper, b, 3, 7);
  const EvaluationResult ra2 = evaluate_policy(paper, a, 3, 7);  // reused: reset clears it
  for (const EvaluationResult* other : {&rb, &ra2}) {
    ASSERT_EQ(ra.episodes.size(), other->episodes.size());
    EXPECT_EQ(ra.returns, other->returns);
    for (std::size_t e = 0; e < ra.episodes.size(); ++e) {
      EXPECT_EQ(ra.episodes[e].per_auv_success, other->episodes[e].per_auv_success);
      EXPECT_EQ(ra.episodes[e].first_contact_step, other->episodes[e].first_contact_step);
      EXPECT_EQ(ra.episodes[e].formation_error_m, other->episodes[e].formation_error_m);
    }
  }
}

// ---- lgvf-current ---------------------------------------------------------------------------

TEST(LgvfCurrentTest, WindTriangleCompensatesACrossCurrentExactly) {
  // d = east, a 0.05 m/s current from the south, v = 0.1: w = (√(0.01 − 0.0025), −0.05),
  // and w + c = (0.0866…, 0) exactly along d.
  const Vec2 w = lgvf::water_velocity_toward({0.0, 0.05}, {1.0, 0.0}, 0.1);
  EXPECT_NEAR(w.x, std::sqrt(0.0075), 1e-15);
  EXPECT_NEAR(w.y, -0.05, 1e-15);
  const std::optional<Vec2> exact = lgvf::exact_water_velocity({0.0, 0.05}, {1.0, 0.0}, 0.1);
  ASSERT_TRUE(exact.has_value());
  EXPECT_NEAR(exact->x, w.x, 1e-15);
  EXPECT_NEAR(exact->y, w.y, 1e-15);
}

TEST(LgvfCurrentTest, ACrossCurrentStrongerThanTheAuvGivesTheSmallestAngle) {
  // e = (0, 0.2) across d = east, v = 0.1: no exact solution. |e| = 0.2, atan2(e⊥, e∥) = π/2,
  // asin(v/|e|) = π/6: the ground velocity at π/3 from d, of length √(0.04 − 0.01) = √0.03;
  // w = that − e = (√0.03/2, √0.03·√3/2 − 0.2) = (0.0866…, −0.05): heading −π/6 (30° into
  // the current), where lgvf swims along d (heading 0).
  EXPECT_FALSE(lgvf::exact_water_velocity({0.0, 0.2}, {1.0, 0.0}, 0.1).has_value());
  const Vec2 w = lgvf::water_velocity_toward({0.0, 0.2}, {1.0, 0.0}, 0.1);
  EXPECT_NEAR(std::atan2(w.y, w.x), -kPi / 6.0, 1e-12);
  EXPECT_NEAR(norm(w), 0.1, 1e-15);
  const Vec2 ground = w + Vec2{0.0, 0.2};
  EXPECT_NEAR(std::atan2(ground.y, ground.x), kPi / 3.0, 1e-12);
  EXPECT_NEAR(dot(w, ground), 0.0, 1e-15);  // the tangent: no heading gives a smaller angle
  for (double psi = -kPi; psi < kPi; psi += 0.001) {
    const Vec2 g = 0.1 * Vec2{std::cos(psi), std::sin(psi)} + Vec2{0.0, 0.2};
    EXPECT_GE(std::atan2(g.y, g.x), kPi / 3.0 - 1e-12);
  }
  // At |c⊥| = v exactly the two branches meet: w = −c⊥ (continuity).
  const Vec2 edge = lgvf::water_velocity_toward({0.01, 0.1}, {1.0, 0.0}, 0.1);
  EXPECT_NEAR(edge.x, 0.0, 1e-9);
  EXPECT_NEAR(edge.y, -0.1, 1e-9);
}

TEST(LgvfCurrentTest, NoHeadwayAlongDSwimsAlongD) {
  // A head current of 0.2 m/s with a cross part: v + e∥ = −0.1 ≤ 0, no heading moves along d:
  // w = v·d, the least ground lost.
  const Vec2 w = lgvf::water_velocity_toward({-0.2, 0.05}, {1.0, 0.0}, 0.1);
  EXPECT_EQ(w.x, 0.1);
  EXPECT_EQ(w.y, 0.0);
  // Behind the AUV but weaker than v + … : the head current 0.06 with a 0.09 cross part:
  // e∥ + √(v² − e⊥²) = −0.06 + 0.0436 < 0, v + e∥ > 0: the smallest angle (atan2 > π/2).
  const Vec2 e{-0.06, 0.09};
  EXPECT_FALSE(lgvf::exact_water_velocity(e, {1.0, 0.0}, 0.1).has_value());
  const Vec2 t = lgvf::water_velocity_toward(e, {1.0, 0.0}, 0.1);
  const Vec2 g = t + e;
  EXPECT_NEAR(norm(t), 0.1, 1e-15);
  EXPECT_NEAR(dot(t, g), 0.0, 1e-15);
  const double expected = std::atan2(0.09, -0.06) - std::asin(0.1 / norm(e));
  EXPECT_NEAR(std::atan2(g.y, g.x), expected, 1e-12);
}

TEST(LgvfCurrentTest, IsRegisteredAndEqualsLgvfWithoutCurrent) {
  const std::vector<std::string>& names = builtin_policy_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "lgvf-current"), names.end());
  Scenario s = load_scenario("paper");
  s.current.vortices.clear();
  ASSERT_NE(dynamic_cast<LgvfPolicy*>(make_builtin_policy("lgvf-current", s).get()), nullptr);
  TrackingEnv a(s), b(s);
  a.reset(7);
  b.reset(7);
  LgvfPolicy plain(s);
  LgvfPolicy aware(s, LgvfGains{.current_aware = true});
  plain.reset(a, 7);
  aware.reset(b, 7);
  std::vector<double> wa(a.num_agents()), wb(b.num_agents());
  for (int k = 0; k < 2000 && !a.done(); ++k) {
    plain.act(a, wa);
    aware.act(b, wb);
    for (int i = 0; i < a.num_agents(); ++i) {
      ASSERT_EQ(wa[i], wb[i]) << k << " " << i;
      ASSERT_EQ(plain.desired_headings_rad()[i], aware.desired_headings_rad()[i]);
    }
    a.step(std::span<const double>(wa));
    b.step(std::span<const double>(wb));
  }
}

// A vortex east of one AUV, far from the still target, sets a cross-current: the ground
// velocity relative to the target, w + c − v_T (c the current lgvf-current compensated), lies
// exactly along the field f, at the AUV's speed.
TEST(LgvfCurrentTest, CompensatesTheMeasuredCurrentAlongTheField) {
  Scenario s = still_target({{-10.0, 0.0}}, 0.0);
  s.current.vortices = {{{-8.5, 0.0}, 1.0, 0.5, {}, 0.0}};  // 0.047 m/s south at the AUV
  TrackingEnv env(s);
  env.reset(1);
  LgvfPolicy p(s, LgvfGains{.current_aware = true});
  p.reset(env, 1);
  std::vector<double> w(1);
  p.act(env, w);
  ASSERT_FALSE(p.outrun()[0]);
  const Vec2 c = p.currents_mps()[0];
  EXPECT_GT(norm(c), 0.03);
  const Vec2 rel = env.world().auvs[0].position_m - env.world().target.position_m;
  const Vec2 f = lgvf::guidance_field(rel, 2.0, 1.0);
  const Vec2 relative = p.water_velocities_mps()[0] + c - env.world().target.ground_velocity_mps;
  EXPECT_NEAR(cross(relative, f), 0.0, 1e-15);
  EXPECT_GT(dot(relative, f), 0.0);
  EXPECT_NEAR(norm(p.water_velocities_mps()[0]), 0.1, 1e-15);
  // The current is the one predicted at the decision's midpoint, not the one at the AUV.
  const Vec2 here = env.model().current.velocity(env.world().auvs[0].position_m, 0.0);
  EXPECT_GT(norm(c - here), 1e-4);
}

// A vortex stronger than the AUV at its position: lgvf swims along f, lgvf-current takes the
// heading of the smallest angle between the resulting velocity and f.
TEST(LgvfCurrentTest, ACurrentStrongerThanTheAuvGivesTheBestEffortHeading) {
  Scenario s = still_target({{-10.0, 0.0}}, 0.0);
  s.current.vortices = {{{-8.9, 0.0}, 1.0, 2.0, {}, 0.0}};  // 0.2 m/s south at the AUV
  TrackingEnv env(s);
  env.reset(1);
  LgvfPolicy plain(s);
  LgvfPolicy aware(s, LgvfGains{.current_aware = true});
  plain.reset(env, 1);
  aware.reset(env, 1);
  std::vector<double> w(1);
  plain.act(env, w);
  aware.act(env, w);
  ASSERT_TRUE(plain.outrun()[0]);
  ASSERT_TRUE(aware.outrun()[0]);
  const Vec2 rel = env.world().auvs[0].position_m - env.world().target.position_m;
  const Vec2 f = lgvf::guidance_field(rel, 2.0, 1.0);
  EXPECT_NEAR(plain.desired_headings_rad()[0], std::atan2(f.y, f.x), 1e-12);
  // e = c − v_T in the target's frame; the tangent condition and the angle by hand.
  const Vec2 e = aware.currents_mps()[0] - env.world().target.ground_velocity_mps;
  const Vec2 water = aware.water_velocities_mps()[0];
  const Vec2 g = water + e;
  EXPECT_NEAR(norm(water), 0.1, 1e-15);
  EXPECT_NEAR(dot(water, g), 0.0, 1e-15);
  const double e_along = dot(e, f);
  const double e_across = std::abs(cross(f, e));
  ASSERT_GT(e_across, 0.1);
  const double angle = std::atan2(e_across, e_along) - std::asin(0.1 / norm(e));
  EXPECT_NEAR(std::abs(std::atan2(cross(f, g), dot(f, g))), angle, 1e-12);
  EXPECT_GT(
      std::abs(lgvf::wrap_angle(aware.desired_headings_rad()[0] - plain.desired_headings_rad()[0])),
      0.3);
}

}  // namespace
}  // namespace auvtrack

namespace auvtrack {
namespace {

TEST(LgvfPolicyTest, ReadsEachEpisodesInstanceAtReset) {
  // A distribution over r0 and the AUV speed: the law follows the instance each reset draws, as
  // a law made from that instance does.
  const Scenario distribution = parse_scenario(
      "[reward]\nstandoff_radius_m = { uniform = [1.8, 2.2] }\n"
      "[auv]\nstarts_m = [[4.0, 4.0], [4.0, 3.0]]\nspeed_mps = { choice = [0.08, 0.12] }\n",
      "test");
  TrackingEnv env(distribution, InstanceSplit::kTest);
  LgvfPolicy policy(distribution);
  std::vector<double> radii;
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    env.reset(seed);
    policy.reset(env, seed);
    LgvfPolicy fresh(env.scenario());
    fresh.reset(env, seed);
    EXPECT_EQ(policy.radius_low_m(), fresh.radius_low_m()) << seed;
    EXPECT_EQ(policy.radius_high_m(), fresh.radius_high_m()) << seed;
    EXPECT_EQ(policy.heading_gain_per_s(), fresh.heading_gain_per_s()) << seed;
    std::vector<double> a(static_cast<std::size_t>(env.num_agents()));
    std::vector<double> b(a.size());
    policy.act(env, a);
    fresh.act(env, b);
    EXPECT_EQ(a, b) << seed;
    radii.push_back(env.scenario().reward.standoff_radius_m);
  }
  EXPECT_NE(radii.front(), radii.back());  // the instances differ
}

}  // namespace
}  // namespace auvtrack
