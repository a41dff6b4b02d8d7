#include "env/tracking_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "control/policy.h"
#include "env/guidance_field.h"
#include "env_fixtures.h"

namespace auvtrack {
namespace {

Scenario three_auvs() {
  Scenario s = test::three_auvs_near_the_obstacle();
  s.current.vortices.push_back({{15.7, 1.0}, 0.4, 0.02, {}, 0.0});
  s.current.vortices.push_back({{-5.9, -5.3}, 1.0, 0.05, {}, 0.0});
  s.current.vortices.push_back({{10.0, 5.2}, 0.4, 0.02, {}, 0.0});
  return s;
}

// A scenario with the target fixed at the origin and AUVs placed by hand.
Scenario placed(std::vector<Vec2> starts) {
  Scenario s;
  s.auv.starts_m = std::move(starts);
  s.auv.speed_mps = 1e-9;  // effectively frozen for one decision
  s.target.speed_mps = 0.0;
  return s;
}

double reward_with_auvs_at(std::vector<Vec2> starts, RewardTerms* terms = nullptr) {
  TrackingEnv env(placed(std::move(starts)));
  env.reset(1);
  std::vector<double> a(env.num_agents(), 0.0);
  env.step(std::span<const double>(a));
  if (terms) *terms = env.reward_terms();
  return env.rewards()[0];
}

TEST(TrackingEnvTest, SizesFollowTheScenario) {
  TrackingEnv env(three_auvs());
  EXPECT_EQ(env.num_agents(), 3);
  EXPECT_EQ(env.observation_size(), 13 + 3 * 2 + 3);
  EXPECT_EQ(static_cast<int>(env.observation_labels().size()), env.observation_size());
  EXPECT_EQ(env.state_size(), 4 + 4 * 3 + 1);
}

TEST(TrackingEnvTest, FollowRewardPeaksAtTheStandoffRadius) {
  double best_d = 0.0, best = -std::numeric_limits<double>::infinity();
  for (double d = 0.05; d < 1.999; d += 0.01) {
    RewardTerms t;
    reward_with_auvs_at({{d, 0.0}}, &t);
    EXPECT_LE(t.follow, -1.0 + 1e-6);
    if (t.follow > best) {
      best = t.follow;
      best_d = d;
    }
  }
  EXPECT_NEAR(best_d, 2.0, 0.011);
  EXPECT_NEAR(best, -1.0, 1e-3);  // −a·r0² + 2a·r0² + c = 24 − 25
  RewardTerms at_target;
  reward_with_auvs_at({{0.1, 0.0}}, &at_target);
  EXPECT_NEAR(at_target.follow, -6 * 0.01 + 24 * 0.1 - 25, 1e-6);
  RewardTerms outside;
  reward_with_auvs_at({{2.5, 0.0}}, &outside);
  EXPECT_EQ(outside.follow, 0.0);
}

TEST(TrackingEnvTest, FormationRewardPeaksAtD0) {
  const double d0 = 2.0 * 2.0 * std::sin(kPi / 2.0);  // L = 2: d0 = 2·r0
  double best_d = 0.0, best = -std::numeric_limits<double>::infinity();
  for (double d = 0.5; d < 8.0; d += 0.01) {
    RewardTerms t;
    reward_with_auvs_at({{5.0, 0.0}, {5.0, d}}, &t);
    if (t.formation > best) {
      best = t.formation;
      best_d = d;
    }
  }
  EXPECT_NEAR(best_d, d0, 0.011);
  EXPECT_NEAR(best, -std::exp(-1.0), 1e-3);
}

TEST(TrackingEnvTest, TeamRewardIsEquation15) {
  RewardTerms t;
  const double r = reward_with_auvs_at({{1.0, 0.0}, {0.0, 3.0}}, &t);
  EXPECT_NEAR(t.approach, -4.0, 1e-6);
  EXPECT_NEAR(r, t.approach + t.follow + t.collision + t.formation, 1e-12);
}

TEST(TrackingEnvTest, CollisionPenaltiesAreEquation13) {
  Scenario s = placed({{5.0, 0.0}, {5.05, 0.0}, {-5.0, 0.0}});
  s.obstacles.push_back({{-6.0, 0.0}, 1.0});
  TrackingEnv env(s);
  env.reset(1);
  std::vector<double> a(3, 0.0);
  env.step(std::span<const double>(a));
  EXPECT_DOUBLE_EQ(env.reward_terms().collision, -5.0 - 5.0 - 9.0);
  const EpisodeMetrics m = env.metrics();
  EXPECT_EQ(m.collisions, (std::vector<int>{1, 1, 1}));
}

TEST(TrackingEnvTest, IndividualRewardsSplitTheTerms) {
  Scenario s = placed({{1.0, 0.0}, {0.0, 3.0}});
  s.reward.mode = RewardMode::kIndividual;
  TrackingEnv env(s);
  env.reset(1);
  std::vector<double> a(2, 0.0);
  env.step(std::span<const double>(a));
  const RewardTerms& t = env.reward_terms();
  const double r2_0 = -6.0 * 1.0 + 24.0 * 1.0 - 25.0;
  EXPECT_NEAR(env.rewards()[0], -1.0 + r2_0 + 0.5 * t.formation, 1e-6);
  EXPECT_NEAR(env.rewards()[1], -3.0 + 0.5 * t.formation, 1e-6);
  // The shares add up to the team reward of Eq. 15.
  EXPECT_NEAR(env.rewards()[0] + env.rewards()[1],
              t.approach + t.follow + t.collision + t.formation, 1e-9);
}

TEST(TrackingEnvTest, ObservationIsScaledAndInTheBodyFrame) {
  Scenario s = placed({{4.0, 0.0}});
  s.auv.heading_min_rad = s.auv.heading_max_rad = kPi / 2;  // facing +y
  TrackingEnv env(s);
  env.reset(1);
  std::vector<float> obs(env.observation_size());
  env.write_observations(obs.data());
  // Target at world (−4, 0) relative; facing +y, world −x is the body frame's left (+y).
  EXPECT_NEAR(obs[0], 0.0, 1e-6);
  EXPECT_NEAR(obs[1], 4.0 / 20.0, 1e-6);
  EXPECT_NEAR(obs[2], 0.0, 1e-6);  // unit bearing: to port
  EXPECT_NEAR(obs[3], 1.0, 1e-6);
  EXPECT_NEAR(obs[4], std::tanh(1.0), 1e-6);  // (d − r0)/r0 = 1
  EXPECT_NEAR(obs[7], 0.0, 1e-6);             // cos φ
  EXPECT_NEAR(obs[8], 1.0, 1e-6);             // sin φ
  for (float v : obs) EXPECT_LE(std::abs(v), 2.0f);

  s.observation.frame = ObservationFrame::kWorld;
  TrackingEnv world_env(s);
  world_env.reset(1);
  world_env.write_observations(obs.data());
  EXPECT_NEAR(obs[0], -4.0 / 20.0, 1e-6);
  EXPECT_NEAR(obs[1], 0.0, 1e-6);
}

TEST(TrackingEnvTest, GuidanceObservationIsTheFieldDirectionInTheBodyFrame) {
  // AUV at (2, 0) on the standoff circle facing +y, plus one far away at (0, 10) facing −x.
  Scenario s = placed({{2.0, 0.0}, {0.0, 10.0}});
  s.auv.heading_min_rad = s.auv.heading_max_rad = kPi / 2;
  s.observation.guidance = GuidanceObservation::kCounterClockwise;
  TrackingEnv env(s);
  EXPECT_EQ(env.observation_size(), 13 + 2 + 3);
  const std::vector<std::string> labels = env.observation_labels();
  ASSERT_EQ(static_cast<int>(labels.size()), env.observation_size());
  EXPECT_EQ(labels[13], "guidance_x");
  EXPECT_EQ(labels[14], "guidance_y");
  EXPECT_EQ(labels[15], "auv+1_rel_x");
  env.reset(1);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  env.write_observations(obs.data());
  // On the circle the counter-clockwise field is the tangent +y: straight ahead.
  EXPECT_NEAR(obs[13], 1.0, 1e-6);
  EXPECT_NEAR(obs[14], 0.0, 1e-6);
  // Polar form: f = −(r² − r0²)/(r² + r0²)·e_r + s·2 r r0/(r² + r0²)·e_θ. At (0, 10), facing
  // +y: e_r = +y (ahead), e_θ = −x (port).
  const int o = env.observation_size();
  const double radial = -(100.0 - 4.0) / (100.0 + 4.0), tangential = 2.0 * 10.0 * 2.0 / 104.0;
  EXPECT_NEAR(obs[o + 13], radial, 1e-6);
  EXPECT_NEAR(obs[o + 14], tangential, 1e-6);
  // The other AUVs' blocks moved by two: AUV 0 sees AUV 1 at (−2, 10) world = (10, 2) body.
  EXPECT_NEAR(obs[15], 10.0 / 20.0, 1e-6);
  EXPECT_NEAR(obs[16], 2.0 / 20.0, 1e-6);
  // Clockwise: the tangent points backwards on the circle.
  s.observation.guidance = GuidanceObservation::kClockwise;
  TrackingEnv cw(s);
  cw.reset(1);
  cw.write_observations(obs.data());
  EXPECT_NEAR(obs[13], -1.0, 1e-6);
  EXPECT_NEAR(obs[14], 0.0, 1e-6);
  EXPECT_NEAR(obs[o + 13], radial, 1e-6);
  EXPECT_NEAR(obs[o + 14], -tangential, 1e-6);
}

TEST(TrackingEnvTest, ReversingGuidanceFlipsAtTheArenaEdgeAndResets) {
  // The still target 0.5 m inside the west edge; AUV 0 north of it on the circle, so the
  // counter-clockwise orbit heads into the edge (orbit_direction_at_edge); AUV 1 far east.
  Scenario s = placed({{-19.5, 2.0}, {10.0, 0.0}});
  s.target.start_m = {-19.5, 0.0};
  s.auv.heading_min_rad = s.auv.heading_max_rad = kPi;
  s.observation.guidance = GuidanceObservation::kReversing;
  TrackingEnv env(s);
  EXPECT_EQ(env.observation_size(), 13 + 2 + 3);
  env.reset(1);
  EXPECT_EQ(env.guidance_direction(), 1.0);  // before any decision: counter-clockwise
  std::vector<float> obs(env.num_agents() * env.observation_size());
  env.write_observations(obs.data());
  // Facing −x on the circle, the counter-clockwise tangent −x is straight ahead.
  EXPECT_NEAR(obs[13], 1.0, 1e-6);
  EXPECT_NEAR(obs[14], 0.0, 1e-6);
  std::vector<double> a(env.num_agents(), 0.0);
  env.step(std::span<const double>(a));
  EXPECT_EQ(env.guidance_direction(), -1.0);
  env.write_observations(obs.data());
  EXPECT_NEAR(obs[13], -1.0, 1e-6);  // the clockwise tangent +x: astern
  EXPECT_NEAR(obs[14], 0.0, 1e-6);
  // The far AUV's field is the clockwise one too (one direction for the team).
  const int o = env.observation_size();
  const WorldState& w = env.world();
  const Vec2 far = lyapunov_guidance_field(w.auvs[1].position_m - w.target.position_m, 2.0, -1.0);
  EXPECT_NEAR(obs[o + 13], far.x * -1.0, 1e-6);  // facing −x: body = (−x, −y) of world
  EXPECT_NEAR(obs[o + 14], far.y * -1.0, 1e-6);
  // Clockwise is not blocked, so it holds; a reset starts counter-clockwise again.
  env.step(std::span<const double>(a));
  EXPECT_EQ(env.guidance_direction(), -1.0);
  env.reset(2);
  EXPECT_EQ(env.guidance_direction(), 1.0);

  // The fixed choices never change; without the feature the direction reads 0.
  s.observation.guidance = GuidanceObservation::kCounterClockwise;
  TrackingEnv fixed(s);
  fixed.reset(1);
  fixed.step(std::span<const double>(a));
  EXPECT_EQ(fixed.guidance_direction(), 1.0);
  s.observation.guidance = GuidanceObservation::kOff;
  TrackingEnv off(s);
  EXPECT_EQ(off.guidance_direction(), 0.0);
  EXPECT_EQ(off.observation_size(), 13 + 3);
}

// A moving obstacle is observed where it is at the current time: q_b + velocity·t.
TEST(TrackingEnvTest, ObservesAMovingObstacleWhereItIsNow) {
  Scenario s = placed({{-5.0, -5.0}});
  s.current.vortices.clear();
  s.obstacles = {Obstacle{.centre_m = {5.0, 5.0}, .radius_m = 1.0, .velocity_mps = {0.1, -0.05}}};
  s.observation.frame = ObservationFrame::kWorld;
  TrackingEnv env(s);
  env.reset(1);
  const std::vector<std::string> labels = env.observation_labels();
  const auto at = [&](const std::string& label) {
    return static_cast<std::size_t>(std::find(labels.begin(), labels.end(), label) -
                                    labels.begin());
  };
  const std::size_t x = at("obstacle0_rel_x"), y = at("obstacle0_rel_y");
  ASSERT_LT(y, labels.size());
  std::vector<float> obs(env.observation_size());
  const std::vector<double> a{0.0};
  for (int k = 0; k < 10; ++k) env.step(std::span<const double>(a));
  env.write_observations(obs.data());
  const double t = env.world().time_s;
  EXPECT_DOUBLE_EQ(t, 10.0);
  const Vec2 q = env.world().auvs[0].position_m;
  const double scale = s.observation.position_scale_m;
  EXPECT_NEAR(obs[x], (5.0 + 0.1 * t - q.x) / scale, 1e-6);  // 6 − q.x, not 5 − q.x
  EXPECT_NEAR(obs[y], (5.0 - 0.05 * t - q.y) / scale, 1e-6);
}

TEST(TrackingEnvTest, AvoidingGuidanceBendsAroundTheObstacle) {
  // The target far east, an obstacle between it and AUV 0: the field points at the obstacle.
  Scenario s = placed({{-1.6, 0.0}, {-10.0, 10.0}});
  s.target.start_m = {15.0, 0.0};
  s.obstacles = {Obstacle{.centre_m = {0.0, 0.0}, .radius_m = 1.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.0;  // facing +x: body = world
  s.observation.guidance = GuidanceObservation::kReversingAvoiding;
  TrackingEnv env(s);
  env.reset(1);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  env.write_observations(obs.data());
  const WorldState& w = env.world();
  const Vec2 plain = lyapunov_guidance_field(w.auvs[0].position_m - w.target.position_m, 2.0, 1.0);
  Vec2 bent = plain;
  ASSERT_TRUE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, s.obstacles, w.time_s, nullptr,
                                              s.auv.safety_radius_m, s.arena_half_width_m,
                                              w.auvs[0].position_m, 1.0, bent));
  EXPECT_NEAR(obs[13], bent.x, 1e-6);
  EXPECT_NEAR(obs[14], bent.y, 1e-6);
  EXPECT_LT(bent.x, plain.x - 0.5);  // turned well away from the obstacle
  // AUV 1, far from everything, sees the plain field; "reversing" alone never bends.
  const int o = env.observation_size();
  const Vec2 far = lyapunov_guidance_field(w.auvs[1].position_m - w.target.position_m, 2.0, 1.0);
  EXPECT_NEAR(obs[o + 13], far.x, 1e-6);
  EXPECT_NEAR(obs[o + 14], far.y, 1e-6);
  s.observation.guidance = GuidanceObservation::kReversing;
  TrackingEnv plain_env(s);
  plain_env.reset(1);
  plain_env.write_observations(obs.data());
  EXPECT_NEAR(obs[13], plain.x, 1e-6);
  EXPECT_NEAR(obs[14], plain.y, 1e-6);
}

TEST(TrackingEnvTest, ArenaEdgeObservationIsTheNearestEdge) {
  // Arena half width 20: AUV 0 at (17, 3) facing +y (east edge 3 m away, to starboard),
  // AUV 1 at (−2, −19.5) facing +y (south edge 0.5 m away, behind it).
  Scenario s = placed({{17.0, 3.0}, {-2.0, -19.5}});
  s.auv.heading_min_rad = s.auv.heading_max_rad = kPi / 2;
  s.observation.arena_edge = true;
  s.observation.guidance = GuidanceObservation::kCounterClockwise;
  TrackingEnv env(s);
  EXPECT_EQ(env.observation_size(), 13 + 2 + 3 + 3);
  const std::vector<std::string> labels = env.observation_labels();
  EXPECT_EQ(labels[15], "edge_normal_x");
  EXPECT_EQ(labels[16], "edge_normal_y");
  EXPECT_EQ(labels[17], "edge_clearance");
  EXPECT_EQ(labels[18], "auv+1_rel_x");
  env.reset(1);
  std::vector<float> obs(env.num_agents() * env.observation_size());
  env.write_observations(obs.data());
  EXPECT_NEAR(obs[15], 0.0, 1e-6);  // east = world +x = body −y (starboard) facing +y
  EXPECT_NEAR(obs[16], -1.0, 1e-6);
  EXPECT_NEAR(obs[17], std::tanh(3.0 / 2.0), 1e-6);
  const int o = env.observation_size();
  EXPECT_NEAR(obs[o + 15], -1.0, 1e-6);  // south = world −y = body −x (astern) facing +y
  EXPECT_NEAR(obs[o + 16], 0.0, 1e-6);
  EXPECT_NEAR(obs[o + 17], std::tanh(0.5 / 2.0), 1e-6);
}

TEST(TrackingEnvTest, TanhAsFloatIsTheLibraryTanhBitForBit) {
  auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> xs = {0.0, -0.0, 1e-310, -1e-310, inf, -inf, 22.0, 1e300};
  for (double x = -25.0; x <= 25.0; x += 2.1e-5) xs.push_back(x);
  for (double x = 1e-300; x < 1e3; x *= 1.0001) xs.insert(xs.end(), {x, -x});
  for (double x : xs) {
    ASSERT_EQ(bits(tanh_as_float(x)), bits(static_cast<float>(std::tanh(x)))) << x;
  }
  EXPECT_TRUE(std::isnan(tanh_as_float(std::numeric_limits<double>::quiet_NaN())));
}

// The observation and state written out directly from the world, as first implemented,
// without the shared heading and clearance values or the fast tanh.
std::vector<float> reference_observation(const TrackingEnv& env) {
  const Scenario& s = env.scenario();
  const WorldState& w = env.world();
  const int n = env.num_agents();
  const double r0 = s.reward.standoff_radius_m;
  const double inv_scale = 1.0 / s.observation.position_scale_m;
  const double inv_speed = 1.0 / s.auv.speed_mps;
  const bool body = s.observation.frame == ObservationFrame::kBody;
  std::vector<float> out;
  auto put = [&out](Vec2 v) {
    out.push_back(static_cast<float>(v.x));
    out.push_back(static_cast<float>(v.y));
  };
  for (int i = 0; i < n; ++i) {
    const VehicleState& me = w.auvs[i];
    const double c = std::cos(me.heading_rad), sn = std::sin(me.heading_rad);
    auto frame = [&](Vec2 v) { return body ? rotate(v, c, -sn) : v; };
    const Vec2 to_target = frame(w.target.position_m - me.position_m);
    const double d = norm(w.target.position_m - me.position_m);
    put(inv_scale * to_target);
    put(d > 1e-9 ? (1.0 / d) * to_target : Vec2{1.0, 0.0});
    out.push_back(static_cast<float>(std::tanh((d - r0) / r0)));
    put(inv_speed * frame(w.target.ground_velocity_mps));
    put({c, sn});
    put(inv_speed * frame(me.ground_velocity_mps));
    put(inv_speed * frame(me.current_mps));
    if (s.observation.guidance != GuidanceObservation::kOff) {
      const double dir = s.observation.guidance == GuidanceObservation::kClockwise ? -1.0 : 1.0;
      put(frame(lyapunov_guidance_field(me.position_m - w.target.position_m, r0, dir)));
    }
    if (s.observation.arena_edge) {
      // Clearances to the four edges; the smallest one's outward normal.
      const double h = s.arena_half_width_m;
      const double east = h - me.position_m.x, west = h + me.position_m.x;
      const double north = h - me.position_m.y, south = h + me.position_m.y;
      const double c_x = std::min(east, west), c_y = std::min(north, south);
      const Vec2 normal = c_x <= c_y ? Vec2{east <= west ? 1.0 : -1.0, 0.0}
                                     : Vec2{0.0, north <= south ? 1.0 : -1.0};
      put(frame(normal));
      out.push_back(static_cast<float>(std::tanh(std::min(c_x, c_y) / r0)));
    }
    for (int k = 1; k < n; ++k) {
      const Vec2 rel = w.auvs[(i + k) % n].position_m - me.position_m;
      put(inv_scale * frame(rel));
      out.push_back(static_cast<float>(std::tanh((norm(rel) - 2.0 * s.auv.safety_radius_m) / r0)));
    }
    for (const Obstacle& b : s.obstacles) {
      const Vec2 rel = b.centre_m - me.position_m;
      put(inv_scale * frame(rel));
      out.push_back(
          static_cast<float>(std::tanh((norm(rel) - b.radius_m - s.auv.safety_radius_m) / r0)));
    }
  }
  put(inv_scale * w.target.position_m);
  put(inv_speed * w.target.ground_velocity_mps);
  for (const VehicleState& auv : w.auvs) {
    put(inv_scale * auv.position_m);
    put({std::cos(auv.heading_rad), std::sin(auv.heading_rad)});
  }
  out.push_back(static_cast<float>(static_cast<double>(w.decision_step) / s.time.max_decisions));
  return out;
}

TEST(TrackingEnvTest, ObservationAndStateMatchTheirDefinitionBitForBit) {
  for (const auto& [frame, guidance] :
       {std::pair{ObservationFrame::kBody, GuidanceObservation::kOff},
        std::pair{ObservationFrame::kWorld, GuidanceObservation::kOff},
        std::pair{ObservationFrame::kBody, GuidanceObservation::kCounterClockwise},
        std::pair{ObservationFrame::kWorld, GuidanceObservation::kClockwise}}) {
    Scenario s = three_auvs();
    s.observation.guidance = guidance;
    s.observation.arena_edge = guidance != GuidanceObservation::kOff;
    s.auv.starts_m = {{3.0, 3.0}, {3.0, 2.0}, {2.0, 3.0}, {1.0, 1.0}, {2.5, 0.5}};
    s.obstacles.push_back({{1.0, 3.0}, 0.5});
    s.observation.frame = frame;
    TrackingEnv env(s);
    env.reset(3);
    std::vector<float> obs(env.num_agents() * env.observation_size());
    std::vector<float> state(env.state_size());
    Rng rng(2);
    std::vector<double> a(env.num_agents());
    for (int t = 0; t < 300 && !env.done(); ++t) {
      env.write_observations(obs.data());
      env.write_state(state.data());
      obs.insert(obs.end(), state.begin(), state.end());
      const std::vector<float> expected = reference_observation(env);
      ASSERT_EQ(obs.size(), expected.size());
      for (std::size_t k = 0; k < obs.size(); ++k) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(obs[k]), std::bit_cast<std::uint32_t>(expected[k]))
            << "step " << t << ", element " << k;
      }
      obs.resize(env.num_agents() * env.observation_size());
      for (double& x : a) x = rng.uniform(-1.0, 1.0);
      env.step(std::span<const double>(a));
    }
  }
}

TEST(TrackingEnvTest, RejectsBadActions) {
  TrackingEnv env(three_auvs());
  env.reset(1);
  std::vector<float> two(2, 0.0f);
  EXPECT_THROW(env.step(std::span<const float>(two)), std::invalid_argument);
  std::vector<float> nan_action = {0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f};
  EXPECT_THROW(env.step(std::span<const float>(nan_action)), std::invalid_argument);
}

TEST(TrackingEnvTest, ClipsToTheYawRateLimits) {
  Scenario s = three_auvs();
  TrackingEnv a(s), b(s);
  a.reset(5);
  b.reset(5);
  std::vector<double> big = {10.0, -10.0, 0.0};
  std::vector<double> limit = {kPi / 3, -kPi / 3, 0.0};
  a.step(std::span<const double>(big));
  b.step(std::span<const double>(limit));
  EXPECT_EQ(a.world().auvs[0].heading_rad, b.world().auvs[0].heading_rad);
  EXPECT_EQ(a.world().auvs[1].position_m.x, b.world().auvs[1].position_m.x);
}

TEST(TrackingEnvTest, TruncatesAtMaxDecisionsAndRefusesFurtherSteps) {
  Scenario s = three_auvs();
  s.time.max_decisions = 5;
  TrackingEnv env(s);
  env.reset(2);
  std::vector<double> a(3, 0.0);
  for (int k = 0; k < 5; ++k) {
    EXPECT_FALSE(env.done());
    env.step(std::span<const double>(a));
  }
  EXPECT_TRUE(env.truncated());
  EXPECT_FALSE(env.terminated());
  EXPECT_THROW(env.step(std::span<const double>(a)), std::logic_error);
}

TEST(TrackingEnvTest, LeavingTheArenaTerminates) {
  Scenario s;
  s.auv.starts_m = {{19.5, 0.0}};
  s.auv.heading_min_rad = s.auv.heading_max_rad = 0.0;
  TrackingEnv env(s);
  env.reset(1);
  std::vector<double> a = {0.0};
  int steps = 0;
  while (!env.done()) {
    env.step(std::span<const double>(a));
    ++steps;
  }
  EXPECT_TRUE(env.terminated());
  EXPECT_EQ(steps, 5);  // 0.5 m at 0.1 m/s, one decision per second
  EXPECT_TRUE(env.metrics().left_arena);
}

std::vector<double> trajectory(const Scenario& s, std::uint64_t seed) {
  TrackingEnv env(s);
  RandomPolicy policy;
  env.reset(seed);
  policy.reset(env, seed);
  std::vector<double> out;
  std::vector<double> a(env.num_agents());
  while (!env.done()) {
    policy.act(env, a);
    env.step(std::span<const double>(a));
    for (const VehicleState& v : env.world().auvs) {
      out.push_back(v.position_m.x);
      out.push_back(v.position_m.y);
    }
    out.push_back(env.rewards()[0]);
  }
  return out;
}

TEST(TrackingEnvTest, SameSeedSameTrajectory) {
  Scenario s = three_auvs();
  s.time.max_decisions = 300;
  s.target.motion = TargetMotion::kRandomTurn;
  EXPECT_EQ(trajectory(s, 11), trajectory(s, 11));
  EXPECT_NE(trajectory(s, 11), trajectory(s, 12));
}

}  // namespace
}  // namespace auvtrack
