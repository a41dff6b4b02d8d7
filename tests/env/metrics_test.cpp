#include "env/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace auvtrack {
namespace {

Scenario two_auvs(int horizon) {
  Scenario s;
  s.auv.starts_m = {{5.0, 5.0}, {5.0, 4.0}};
  s.time.max_decisions = horizon;
  return s;
}

// Feeds hand-built distances: d[k][i] for step k, contact[k][i].
EpisodeMetrics run(const Scenario& s, const std::vector<std::vector<double>>& d,
                   const std::vector<std::vector<unsigned char>>& contact, double pair_distance,
                   bool left_arena) {
  MetricsAccumulator m;
  m.reset(s);
  for (std::size_t k = 0; k < d.size(); ++k) {
    const double pair = pair_distance;
    m.record({d[k].data(), &pair, contact[k].data()});
  }
  return m.finish(left_arena);
}

TEST(MetricsTest, NeverContactScoresZero) {
  const Scenario s = two_auvs(4);
  const std::vector<std::vector<double>> d(4, {5.0, 3.0});
  const std::vector<std::vector<unsigned char>> c(4, {0, 0});
  const EpisodeMetrics m = run(s, d, c, 1.0, false);
  EXPECT_EQ(m.per_auv_success, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(m.system_success, 0.0);
  EXPECT_EQ(m.first_contact_step, (std::vector<int>{-1, -1}));
  EXPECT_TRUE(std::isnan(m.formation_error_m));
}

TEST(MetricsTest, SuccessCountsFromFirstContactToTheHorizon) {
  const Scenario s = two_auvs(5);
  // AUV 0 enters the band at step 2 and leaves it at step 4; AUV 1 enters at step 3.
  const std::vector<std::vector<double>> d = {
      {3.0, 3.0}, {2.1, 3.0}, {1.9, 2.0}, {2.5, 2.05}, {2.0, 1.0}};
  const std::vector<std::vector<unsigned char>> c(5, {0, 0});
  const EpisodeMetrics m = run(s, d, c, 2.0 * std::sqrt(3.0) * 0 + 2.0, false);
  EXPECT_EQ(m.first_contact_step, (std::vector<int>{2, 3}));
  EXPECT_DOUBLE_EQ(m.per_auv_success[0], 3.0 / 4.0);  // steps 2,3,5 of 2..5
  EXPECT_DOUBLE_EQ(m.per_auv_success[1], 2.0 / 3.0);  // steps 3,4 of 3..5
  EXPECT_DOUBLE_EQ(m.system_success, 1.0);            // every step from 2 has one AUV
  // d0 = 2·r0·sin(π/2) = 4 for L = 2: |2 − 4| = 2 over the 4 post-contact steps.
  EXPECT_DOUBLE_EQ(m.formation_error_m, 2.0);
}

TEST(MetricsTest, BandIsOpen) {
  const Scenario s = two_auvs(2);
  const std::vector<std::vector<double>> d = {{1.8, 2.2}, {1.8000001, 2.1999999}};
  const std::vector<std::vector<unsigned char>> c(2, {0, 0});
  const EpisodeMetrics m = run(s, d, c, 3.0, false);
  EXPECT_EQ(m.first_contact_step, (std::vector<int>{2, 2}));
}

TEST(MetricsTest, NoSuccessAfterACollision) {
  const Scenario s = two_auvs(6);
  const std::vector<std::vector<double>> d(6, {2.0, 2.0});
  std::vector<std::vector<unsigned char>> c(6, {0, 0});
  c[2][0] = 1;  // AUV 0 collides at step 3 and stays failed afterwards
  c[3][0] = 1;
  c[5][0] = 1;  // a second collision event
  const EpisodeMetrics m = run(s, d, c, 3.0, false);
  EXPECT_DOUBLE_EQ(m.per_auv_success[0], 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.per_auv_success[1], 1.0);
  EXPECT_EQ(m.collisions, (std::vector<int>{2, 0}));
  EXPECT_EQ(m.collision_steps, (std::vector<int>{3, 0}));
  EXPECT_DOUBLE_EQ(m.system_success, 1.0);
}

TEST(MetricsTest, ArenaExitCountsRemainingStepsAsFailures) {
  const Scenario s = two_auvs(10);
  const std::vector<std::vector<double>> d(4, {2.0, 9.0});  // episode ends after 4 of 10
  const std::vector<std::vector<unsigned char>> c(4, {0, 0});
  const EpisodeMetrics m = run(s, d, c, 3.0, true);
  EXPECT_EQ(m.num_decisions, 4);
  EXPECT_TRUE(m.left_arena);
  EXPECT_DOUBLE_EQ(m.per_auv_success[0], 4.0 / 10.0);
  EXPECT_DOUBLE_EQ(m.system_success, 4.0 / 10.0);
}

TEST(MetricsTest, SingleAuvHasNoFormationError) {
  Scenario s;
  s.auv.starts_m = {{5.0, 5.0}};
  s.time.max_decisions = 2;
  MetricsAccumulator acc;
  acc.reset(s);
  const double d = 2.0;
  const unsigned char c = 0;
  acc.record({&d, nullptr, &c});
  acc.record({&d, nullptr, &c});
  const EpisodeMetrics m = acc.finish(false);
  EXPECT_DOUBLE_EQ(m.per_auv_success[0], 1.0);
  EXPECT_TRUE(std::isnan(m.formation_error_m));
}

}  // namespace
}  // namespace auvtrack
