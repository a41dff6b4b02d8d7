#include "sim/current_field.h"

#include <gtest/gtest.h>

#include <cmath>

namespace auvtrack {
namespace {

CurrentConfig single_vortex(double core_radius, double strength) {
  CurrentConfig c;
  c.vortices.push_back({{1.5, -2.0}, core_radius, strength, {}, 0.0});
  return c;
}

CurrentConfig three_vortices() {
  CurrentConfig c;
  c.vortices.push_back({{15.7, 1.0}, 0.4, 0.02, {}, 0.0});
  c.vortices.push_back({{-5.9, -5.3}, 1.0, 0.05, {}, 0.0});
  c.vortices.push_back({{10.0, 5.2}, 0.4, 0.02, {}, 0.0});
  c.background_mps = {0.003, -0.001};
  return c;
}

TEST(CurrentFieldTest, VelocityIsDivergenceFree) {
  const CurrentField field(three_vortices());
  const double h = 1e-5;
  for (double x = -8.0; x <= 16.5; x += 0.37) {
    for (double y = -7.0; y <= 7.0; y += 0.41) {
      const double dudx =
          (field.velocity({x + h, y}, 0).x - field.velocity({x - h, y}, 0).x) / (2 * h);
      const double dvdy =
          (field.velocity({x, y + h}, 0).y - field.velocity({x, y - h}, 0).y) / (2 * h);
      ASSERT_NEAR(dudx + dvdy, 0.0, 1e-8) << "at (" << x << ", " << y << ")";
    }
  }
}

TEST(CurrentFieldTest, VorticityEqualsNumericalCurl) {
  const CurrentField field(three_vortices());
  const double h = 1e-5;
  double largest = 0.0;
  for (double x = -7.5; x <= 16.5; x += 0.13) {
    for (double y = -6.5; y <= 6.5; y += 0.17) {
      const double dvdx =
          (field.velocity({x + h, y}, 0).y - field.velocity({x - h, y}, 0).y) / (2 * h);
      const double dudy =
          (field.velocity({x, y + h}, 0).x - field.velocity({x, y - h}, 0).x) / (2 * h);
      const double w = field.vorticity({x, y}, 0);
      largest = std::max(largest, std::abs(w));
      ASSERT_NEAR(dvdx - dudy, w, 1e-6 + 1e-5 * std::abs(w)) << "at (" << x << ", " << y << ")";
    }
  }
  EXPECT_GT(largest, 0.01);  // the grid did pass through a core
}

double circulation(const CurrentField& field, Vec2 centre, double radius, double t) {
  const int n = 4000;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * kPi * (k + 0.5) / n;
    const Vec2 tangent{-std::sin(a), std::cos(a)};
    const Vec2 p = centre + radius * Vec2{std::cos(a), std::sin(a)};
    sum += dot(field.velocity(p, t), tangent) * radius * (2.0 * kPi / n);
  }
  return sum;
}

TEST(CurrentFieldTest, CirculationMatchesLambOseen) {
  const double rv = 0.8, omega = 0.05;
  const CurrentField field(single_vortex(rv, omega));
  for (double r : {0.1, 0.5, 0.8, 1.3, 2.5, 6.0}) {
    const double expected = omega * (1.0 - std::exp(-r * r / (rv * rv)));
    EXPECT_NEAR(circulation(field, {1.5, -2.0}, r, 0.0), expected, 1e-9) << "R = " << r;
  }
}

TEST(CurrentFieldTest, PeakTangentialSpeedAt1_1209CoreRadii) {
  const double rv = 2.0;
  const CurrentField field(single_vortex(rv, 8.0));
  double best_r = 0.0, best_speed = 0.0;
  for (double r = 0.01; r < 10.0; r += 0.0005) {
    const double speed = norm(field.velocity(Vec2{1.5 + r, -2.0}, 0.0));
    if (speed > best_speed) {
      best_speed = speed;
      best_r = r;
    }
  }
  EXPECT_NEAR(best_r / rv, 1.1209, 5e-4);
}

TEST(CurrentFieldTest, CentreVelocityIsFiniteAndZero) {
  const CurrentField field(single_vortex(0.4, 0.02));
  const Vec2 u = field.velocity({1.5, -2.0}, 0.0);
  EXPECT_EQ(u.x, 0.0);
  EXPECT_EQ(u.y, 0.0);
  EXPECT_NEAR(field.vorticity({1.5, -2.0}, 0.0), 0.02 / (kPi * 0.16), 1e-15);
}

TEST(CurrentFieldTest, CounterClockwiseForPositiveStrength) {
  const CurrentField field(single_vortex(0.4, 0.02));
  const Vec2 east_of_centre = field.velocity({2.5, -2.0}, 0.0);
  EXPECT_NEAR(east_of_centre.x, 0.0, 1e-15);
  EXPECT_GT(east_of_centre.y, 0.0);
}

TEST(CurrentFieldTest, DriftingVortexMovesItsCentre) {
  CurrentConfig c = single_vortex(0.5, 0.05);
  c.vortices[0].drift_mps = {0.01, -0.02};
  const CurrentField field(c);
  const double t = 100.0;
  const Vec2 moved{1.5 + 1.0, -2.0 - 2.0};
  EXPECT_NEAR(norm(field.velocity(moved, t)), 0.0, 1e-15);
  EXPECT_NEAR(field.vorticity(moved, t), 0.05 / (kPi * 0.25), 1e-12);
}

TEST(CurrentFieldTest, ViscousCoreGrowsAndConservesCirculation) {
  CurrentConfig c = single_vortex(0.5, 0.05);
  c.vortices[0].viscosity_m2ps = 1e-3;
  const CurrentField field(c);
  const double t = 500.0;
  const double rv2 = 0.25 + 4.0 * 1e-3 * t;  // r_v(t)² = r_v² + 4νt
  EXPECT_NEAR(field.vorticity({1.5, -2.0}, t), 0.05 / (kPi * rv2), 1e-12);
  for (double r : {0.5, 1.5, 3.0}) {
    EXPECT_NEAR(circulation(field, {1.5, -2.0}, r, t), 0.05 * (1.0 - std::exp(-r * r / rv2)), 1e-9);
  }
  EXPECT_NEAR(circulation(field, {1.5, -2.0}, 30.0, t), 0.05, 1e-9);  // Ω conserved
}

TEST(CurrentFieldTest, BackgroundAddsUniformly) {
  CurrentConfig c;
  c.background_mps = {0.02, -0.01};
  const CurrentField field(c);
  const Vec2 u = field.velocity({3.0, 7.0}, 12.0);
  EXPECT_DOUBLE_EQ(u.x, 0.02);
  EXPECT_DOUBLE_EQ(u.y, -0.01);
}

TEST(CurrentFieldTest, BatchedSampleMatchesPointwise) {
  const CurrentField field(three_vortices());
  std::vector<Vec2> points = {{0, 0}, {15.5, 1.2}, {-5.0, -5.0}, {10.1, 5.0}};
  std::vector<Vec2> u(points.size());
  std::vector<double> w(points.size());
  field.sample(points, 3.0, u, w);
  for (std::size_t k = 0; k < points.size(); ++k) {
    EXPECT_EQ(u[k].x, field.velocity(points[k], 3.0).x);
    EXPECT_EQ(u[k].y, field.velocity(points[k], 3.0).y);
    EXPECT_EQ(w[k], field.vorticity(points[k], 3.0));
  }
  std::vector<Vec2> short_out(2);
  EXPECT_THROW(field.sample(points, 0.0, short_out, {}), std::invalid_argument);
}

TEST(CurrentFieldTest, AdvectionDriftIsTheCurrent) {
  const CurrentField field(CurrentConfig{});
  const Vec2 d = field.drift({0.01, -0.02});
  EXPECT_EQ(d.x, 0.01);
  EXPECT_EQ(d.y, -0.02);
}

TEST(CurrentFieldTest, DragDriftScalesWithSpeedSquaredAlongTheCurrent) {
  CurrentConfig c;
  c.coupling = CurrentCoupling::kDrag;
  c.drag = {1025.0, 0.8, 0.05, 0.5};
  const CurrentField field(c);
  const double gain = 0.5 * 0.5 * 1025.0 * kPi * 0.05 * 0.05 * 0.8;  // σ0·½ρAC_d
  const Vec2 u{0.03, 0.04};                                          // |u| = 0.05
  const Vec2 d = field.drift(u);
  EXPECT_NEAR(norm(d), gain * 0.05 * 0.05, 1e-15);
  EXPECT_NEAR(d.x * u.y - d.y * u.x, 0.0, 1e-18);  // parallel to u
  EXPECT_GT(dot(d, u), 0.0);
  const Vec2 d3 = field.drift(3.0 * u);
  EXPECT_NEAR(norm(d3) / norm(d), 9.0, 1e-12);  // quadratic in |u|
}

}  // namespace
}  // namespace auvtrack
