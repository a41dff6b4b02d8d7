#include "env/guidance_field.h"

#include <gtest/gtest.h>

#include <vector>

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

}  // namespace
}  // namespace auvtrack
