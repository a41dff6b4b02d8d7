#include "env/guidance_field.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "sim/gridded_current.h"

namespace auvtrack {
namespace {

// Arena |x|, |y| <= 20, r0 = 2; the target 0.5 m from the west edge.
constexpr double kHalfWidth = 20.0;
constexpr double kStandoff = 2.0;
const Vec2 kTarget{-19.5, 0.0};

std::vector<VehicleState> auvs_at(std::vector<Vec2> offsets_from_target) {
  std::vector<VehicleState> auvs;
  for (Vec2 o : offsets_from_target) auvs.push_back(VehicleState{.position_m = kTarget + o});
  return auvs;
}

TEST(ArenaEdgesTest, InwardNormalsAndClearances) {
  const std::array<ArenaEdge, 4> e = arena_edges(20.0, {3.0, -5.0});
  const std::array<Vec2, 4> inward{{{-1.0, 0.0}, {1.0, 0.0}, {0.0, -1.0}, {0.0, 1.0}}};
  const std::array<double, 4> clearance{17.0, 23.0, 25.0, 15.0};  // east, west, north, south
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(e[k].inward.x, inward[k].x) << k;
    EXPECT_EQ(e[k].inward.y, inward[k].y) << k;
    EXPECT_EQ(e[k].clearance_m, clearance[k]) << k;
  }
  EXPECT_EQ(arena_edges(20.0, {21.0, 0.0})[0].clearance_m, -1.0);  // outside: negative
}

TEST(OrbitEdgeTest, CounterClockwiseOrbitNorthOfTheTargetHeadsIntoTheWestEdge) {
  // North of the target the counter-clockwise tangent is −x, 0.5 m from the west edge.
  const std::vector<VehicleState> north = auvs_at({{0.0, 2.0}});
  EXPECT_TRUE(orbit_heads_into_edge(north, kTarget, kHalfWidth, kStandoff, 0.8, 1.0));
  EXPECT_FALSE(orbit_heads_into_edge(north, kTarget, kHalfWidth, kStandoff, 0.8, -1.0));
  EXPECT_EQ(orbit_direction_at_edge(north, kTarget, kHalfWidth, kStandoff, 0.8, 1.0), -1.0);
  EXPECT_EQ(orbit_direction_at_edge(north, kTarget, kHalfWidth, kStandoff, 0.8, -1.0), -1.0);
  // 0.5 m clearance is not below a reverse distance of 0.5 m; and 0 disables the rule.
  EXPECT_FALSE(orbit_heads_into_edge(north, kTarget, kHalfWidth, kStandoff, 0.5, 1.0));
  EXPECT_FALSE(orbit_heads_into_edge(north, kTarget, kHalfWidth, kStandoff, 0.0, 1.0));
}

TEST(OrbitEdgeTest, OnlyAuvsNearTheCircleCount) {
  // 3.5 m north (beyond r0 + 1 m): approaching, not orbiting.
  const std::vector<VehicleState> far = auvs_at({{0.0, 3.5}});
  EXPECT_FALSE(orbit_heads_into_edge(far, kTarget, kHalfWidth, kStandoff, 0.8, 1.0));
  // 2.9 m north still counts.
  const std::vector<VehicleState> near = auvs_at({{0.0, 2.9}});
  EXPECT_TRUE(orbit_heads_into_edge(near, kTarget, kHalfWidth, kStandoff, 0.8, 1.0));
}

TEST(OrbitEdgeTest, ATangentAlongTheEdgeDoesNotCount) {
  // A 4.6 m arena around a target at the origin; the AUV at (1.96, 0.4), 0.34 m from the
  // east edge. Its counter-clockwise tangent (−0.2, 0.98) leaves the edge behind, the
  // clockwise one (0.2, −0.98) has only 0.2 < kTowardEdgeCos toward it.
  const std::vector<VehicleState> along{VehicleState{.position_m = {1.96, 0.4}}};
  EXPECT_FALSE(orbit_heads_into_edge(along, {0.0, 0.0}, 2.3, kStandoff, 0.8, 1.0));
  EXPECT_FALSE(orbit_heads_into_edge(along, {0.0, 0.0}, 2.3, kStandoff, 0.8, -1.0));
  // Further round, at (1.2, 1.6) (0.7 m below the north edge), the counter-clockwise
  // tangent (−0.8, 0.6) heads into the north edge with 0.6.
  const std::vector<VehicleState> round{VehicleState{.position_m = {1.2, 1.6}}};
  EXPECT_TRUE(orbit_heads_into_edge(round, {0.0, 0.0}, 2.3, kStandoff, 0.8, 1.0));
}

TEST(OrbitEdgeTest, KeepsTheDirectionWhenBothAreBlocked) {
  // North AUV blocks counter-clockwise, south AUV (clockwise tangent −x) blocks clockwise.
  const std::vector<VehicleState> both = auvs_at({{0.0, 2.0}, {0.0, -2.0}});
  EXPECT_TRUE(orbit_heads_into_edge(both, kTarget, kHalfWidth, kStandoff, 0.8, 1.0));
  EXPECT_TRUE(orbit_heads_into_edge(both, kTarget, kHalfWidth, kStandoff, 0.8, -1.0));
  EXPECT_EQ(orbit_direction_at_edge(both, kTarget, kHalfWidth, kStandoff, 0.8, 1.0), 1.0);
  EXPECT_EQ(orbit_direction_at_edge(both, kTarget, kHalfWidth, kStandoff, 0.8, -1.0), -1.0);
}

TEST(OrbitEdgeTest, EveryEdgeCounts) {
  // The target 0.5 m inside each edge in turn, the AUV placed where the counter-clockwise
  // tangent points straight out of it.
  struct Case {
    Vec2 target, offset;
  };
  for (const Case& c : {Case{{19.5, 0.0}, {0.0, -2.0}}, Case{{-19.5, 0.0}, {0.0, 2.0}},
                        Case{{0.0, 19.5}, {2.0, 0.0}}, Case{{0.0, -19.5}, {-2.0, 0.0}}}) {
    const std::vector<VehicleState> auv{VehicleState{.position_m = c.target + c.offset}};
    EXPECT_TRUE(orbit_heads_into_edge(auv, c.target, kHalfWidth, kStandoff, 0.8, 1.0))
        << c.target.x << ", " << c.target.y;
    EXPECT_FALSE(orbit_heads_into_edge(auv, c.target, kHalfWidth, kStandoff, 0.8, -1.0))
        << c.target.x << ", " << c.target.y;
  }
}

TEST(BendAroundSurfaceTest, TurnsTowardTheTangentInsideTheInfluenceAndPushesInsideTheMargin) {
  const Vec2 out{1.0, 0.0};  // the free side is +x
  // Beyond the influence distance: untouched.
  Vec2 d{-1.0, 0.0};
  EXPECT_FALSE(bend_around_surface(out, 1.5, 1.5, 0.4, 1.0, 1.0, d));
  EXPECT_EQ(d.x, -1.0);
  EXPECT_EQ(d.y, 0.0);
  // At the margin, head-on: the full tangent, on the tie sign's side.
  d = {-1.0, 0.0};
  EXPECT_TRUE(bend_around_surface(out, 0.4, 1.5, 0.4, 1.0, 1.0, d));
  EXPECT_NEAR(d.x, 0.0, 1e-15);
  EXPECT_NEAR(d.y, 1.0, 1e-15);
  d = {-1.0, 0.0};
  bend_around_surface(out, 0.4, 1.5, 0.4, 1.0, -1.0, d);
  EXPECT_NEAR(d.y, -1.0, 1e-15);
  // Halfway between margin and influence: weight 1/2 of the tangent.
  d = {-1.0, 0.0};
  bend_around_surface(out, 0.95, 1.5, 0.4, 1.0, 1.0, d);
  EXPECT_NEAR(d.x, -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(d.y, std::sqrt(0.5), 1e-12);
  // Pointing away: untouched above the margin; below it pushed out by push·lack.
  d = {0.0, 1.0};
  EXPECT_FALSE(bend_around_surface(out, 0.5, 1.5, 0.4, 1.0, 1.0, d));
  EXPECT_TRUE(bend_around_surface(out, 0.2, 1.5, 0.4, 1.0, 1.0, d));  // lack 1/2
  EXPECT_NEAR(d.x, 0.5 / std::sqrt(1.25), 1e-12);
  EXPECT_NEAR(d.y, 1.0 / std::sqrt(1.25), 1e-12);
}

TEST(BendAroundSurfaceTest, ObstaclesThenEdges) {
  // An obstacle of radius 1 at the origin, the AUV (safety radius 0.05) at (−1.6, 0) with a
  // direction straight at the obstacle: clearance 0.55 m, weight (1.5 − 0.55)/1.1.
  const std::vector<Obstacle> obstacles{Obstacle{.centre_m = {0.0, 0.0}, .radius_m = 1.0}};
  Vec2 d{1.0, 0.0};
  EXPECT_TRUE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, obstacles, 0.0, nullptr, 0.05,
                                              20.0, {-1.6, 0.0}, 1.0, d));
  const double w = (1.5 - 0.55) / 1.1;
  const Vec2 expected = normalized_or(Vec2{1.0 - w, -w}, {0.0, 1.0});  // tangent (0, −1)
  EXPECT_NEAR(d.x, expected.x, 1e-12);
  EXPECT_NEAR(d.y, expected.y, 1e-12);
  // 0.1 m from the west edge heading west, far from the obstacle: the edge's margin 0.15 m
  // gives the full tangent plus a push of 1/3 back inside.
  d = {-1.0, 0.0};
  EXPECT_TRUE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, obstacles, 0.0, nullptr, 0.05,
                                              20.0, {-19.9, 5.0}, 1.0, d));
  const Vec2 edge = normalized_or(Vec2{1.0 / 3.0, 1.0}, {0.0, 1.0});  // tangent (0, 1)
  EXPECT_NEAR(d.x, edge.x, 1e-12);
  EXPECT_NEAR(d.y, edge.y, 1e-12);
  // Nothing near: untouched.
  d = {-1.0, 0.0};
  EXPECT_FALSE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, obstacles, 0.0, nullptr, 0.05,
                                               20.0, {5.0, 5.0}, 1.0, d));
}

// A steady still grid on |x|, |y| <= 20 m every metre (land disks of radius 0.5 m) with land
// at the given nodes (metres).
GriddedCurrent land_grid(const std::vector<Vec2>& land) {
  std::vector<double> axis;
  for (int k = -20; k <= 20; ++k) axis.push_back(k);
  std::vector<double> u(axis.size() * axis.size(), 0.0);
  for (const Vec2 node : land) {
    u[static_cast<std::size_t>(node.y + 20.0) * axis.size() +
      static_cast<std::size_t>(node.x + 20.0)] = std::nan("");
  }
  return GriddedCurrent(axis, axis, {}, u, u, "land");
}

TEST(BendAroundSurfaceTest, ALandDiskBendsLikeAnObstacle) {
  const GriddedCurrent grid = land_grid({{0.0, 0.0}});
  const std::vector<Obstacle> disk{Obstacle{.centre_m = {0.0, 0.0}, .radius_m = 0.5}};
  for (const Vec2 q : {Vec2{-1.1, 0.0}, Vec2{-0.7, 0.3}, Vec2{0.2, -1.5}, Vec2{3.0, 3.0}}) {
    Vec2 as_land{1.0, 0.0}, as_obstacle{1.0, 0.0};
    EXPECT_EQ(bend_around_obstacles_and_edges(SurfaceAvoidance{}, {}, 0.0, &grid, 0.05, 20.0, q,
                                              1.0, as_land),
              bend_around_obstacles_and_edges(SurfaceAvoidance{}, disk, 0.0, nullptr, 0.05, 20.0, q,
                                              1.0, as_obstacle));
    // (The blended normal is the disk's unit offset, renormalised.)
    EXPECT_NEAR(as_land.x, as_obstacle.x, 1e-15) << q.x << ", " << q.y;
    EXPECT_NEAR(as_land.y, as_obstacle.y, 1e-15) << q.x << ", " << q.y;
  }
}

TEST(BendAroundSurfaceTest, NearbyLandDisksActAsOneSurface) {
  // Land at (0, 0) and (0, 1), the AUV midway in front at (−1, 0.5) heading +x: the blended
  // normal is (−1, 0), the clearance √1.25 − 0.5 − 0.05, the tangent (0, −1) (the tie's side).
  const GriddedCurrent grid = land_grid({{0.0, 0.0}, {0.0, 1.0}});
  Vec2 d{1.0, 0.0};
  EXPECT_TRUE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, {}, 0.0, &grid, 0.05, 20.0,
                                              {-1.0, 0.5}, 1.0, d));
  const double w = (1.5 - (std::sqrt(1.25) - 0.55)) / 1.1;
  const Vec2 expected = normalized_or(Vec2{1.0 - w, -w}, {0.0, 1.0});
  EXPECT_NEAR(d.x, expected.x, 1e-12);
  EXPECT_NEAR(d.y, expected.y, 1e-12);
  // Beyond the influence (1.5 m of clearance): untouched; no grid: untouched.
  d = {1.0, 0.0};
  EXPECT_FALSE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, {}, 0.0, &grid, 0.05, 20.0,
                                               {-2.1, 0.5}, 1.0, d));
  EXPECT_FALSE(bend_around_obstacles_and_edges(SurfaceAvoidance{}, {}, 0.0, nullptr, 0.05, 20.0,
                                               {-1.0, 0.5}, 1.0, d));
}

TEST(RepelFromAuvsTest, PushesAwayFromCloseAuvsOnly) {
  // AUV 1 0.25 m east of AUV 0: weight (0.4 − 0.25)/(0.4 − 0.1) = 1/2 along −x, times gain 2.
  std::vector<VehicleState> auvs{VehicleState{.position_m = {0.0, 0.0}},
                                 VehicleState{.position_m = {0.25, 0.0}},
                                 VehicleState{.position_m = {5.0, 5.0}}};
  Vec2 d{0.0, 1.0};
  EXPECT_TRUE(repel_from_auvs(auvs, 0, 0.1, 0.4, 2.0, d));
  EXPECT_NEAR(d.x, -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(d.y, std::sqrt(0.5), 1e-12);
  // AUV 1 is pushed the other way; AUV 2 has nobody within 0.4 m.
  d = {0.0, 1.0};
  repel_from_auvs(auvs, 1, 0.1, 0.4, 2.0, d);
  EXPECT_NEAR(d.x, std::sqrt(0.5), 1e-12);
  d = {0.0, 1.0};
  EXPECT_FALSE(repel_from_auvs(auvs, 2, 0.1, 0.4, 2.0, d));
  EXPECT_EQ(d.y, 1.0);
  // At or inside contact the weight is 1; coincident AUVs split by index.
  auvs[1].position_m = {0.0, 0.0};
  d = {0.0, 1.0};
  repel_from_auvs(auvs, 0, 0.1, 0.4, 2.0, d);
  EXPECT_NEAR(d.x, 2.0 / std::sqrt(5.0), 1e-12);  // offset fallback +x for i < j
}

}  // namespace
}  // namespace auvtrack
