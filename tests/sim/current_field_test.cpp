#include "sim/current_field.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/rng.h"

namespace auvtrack {
namespace {

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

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

// Eq. 3–4 as a plain scalar loop with the exponential everywhere but at the very centre: the
// formula the fast evaluation must reproduce bit for bit.
Vec2 reference_velocity(const CurrentConfig& c, Vec2 p, double t) {
  Vec2 u = c.background_mps;
  for (const Vortex& v : c.vortices) {
    const Vec2 centre = v.centre_m + t * v.drift_mps;
    const double rv2 = v.core_radius_m * v.core_radius_m + 4.0 * v.viscosity_m2ps * t;
    const double inverse = 1.0 / rv2;
    const double dx = p.x - centre.x;
    const double dy = p.y - centre.y;
    const double r2 = dx * dx + dy * dy;
    const double ratio = r2 * inverse;
    const double factor = ratio > 1e-12 ? -std::expm1(-ratio) / r2 : inverse;
    const double k = v.strength_m2ps / (2.0 * kPi) * factor;
    u.x -= k * dy;
    u.y += k * dx;
  }
  return u;
}

TEST(CurrentFieldTest, FarFieldShortcutIsTheFullFormulaBitForBit) {
  // Beyond ratio 40, 1 − e^{−x} is exactly 1 in double precision (e^{−40} < 2^−57, below the
  // half ulp 2^−54 of numbers just under 1), so (1 − e^{−x})/ρ² is 1/ρ² for every ρ².
  for (double x = 40.0; x < 2000.0; x = x < 41.0 ? std::nextafter(x, 50.0) + 1e-5 : x * 1.0001) {
    ASSERT_EQ(-std::expm1(-x), 1.0) << "x = " << x;
  }
  // Hence core_factor() equals the full formula over a sweep of radii, inside and outside.
  for (double rv : {0.05, 0.4, 1.0, 10.0}) {
    const double inverse = 1.0 / (rv * rv);
    for (double r = 0.0; r < 40.0 * rv; r += rv * 1.7e-4) {
      const double r2 = r * r;
      const double ratio = r2 * inverse;
      const double full = ratio > 1e-12 ? -std::expm1(-ratio) / r2 : inverse;
      ASSERT_TRUE(same_bits(CurrentField::core_factor(r2, ratio, inverse), full))
          << "r_v = " << rv << ", r = " << r;
    }
  }
}

TEST(CurrentFieldTest, VelocityIsTheScalarFormulaBitForBit) {
  CurrentConfig c = three_vortices();
  c.vortices[1].drift_mps = {0.004, -0.001};
  c.vortices[2].viscosity_m2ps = 0.003;
  const CurrentField field(c);
  Rng rng(11);
  CurrentField::Snapshot snapshot;
  for (double t : {0.0, 7.5, 400.0}) {
    field.update(snapshot, t);
    // Points anywhere, near the cores and exactly at the centres, in every lane combination.
    std::vector<Vec2> points;
    for (const Vortex& v : c.vortices) {
      const Vec2 centre = v.centre_m + t * v.drift_mps;
      points.push_back(centre);
      for (int k = 0; k < 300; ++k) {
        const double r = v.core_radius_m * 8.0 * rng.uniform(0.0, 1.0) * rng.uniform(0.0, 1.0);
        const double a = rng.uniform(0.0, 2.0 * kPi);
        points.push_back(centre + r * Vec2{std::cos(a), std::sin(a)});
      }
    }
    for (int k = 0; k < 1000; ++k) points.push_back({rng.uniform(-20, 20), rng.uniform(-20, 20)});
    for (std::size_t k = 0; k < points.size(); ++k) {
      const Vec2 expected = reference_velocity(c, points[k], t);
      const Vec2 single = snapshot.velocity(points[k]);
      ASSERT_TRUE(same_bits(single.x, expected.x) && same_bits(single.y, expected.y)) << k;
      const Vec2 other = points[(k * 7919) % points.size()];
      Vec2 a, b;
      snapshot.velocity_pair(points[k], other, a, b);
      const Vec2 expected_other = reference_velocity(c, other, t);
      ASSERT_TRUE(same_bits(a.x, expected.x) && same_bits(a.y, expected.y)) << k;
      ASSERT_TRUE(same_bits(b.x, expected_other.x) && same_bits(b.y, expected_other.y)) << k;
    }
  }
}

TEST(CurrentFieldTest, MaxDriftBoundsTheField) {
  for (CurrentCoupling coupling : {CurrentCoupling::kAdvection, CurrentCoupling::kDrag}) {
    CurrentConfig c = three_vortices();
    c.coupling = coupling;
    c.drag.gain_mps_per_n = 30.0;
    c.vortices.push_back({{1.0, 1.0}, 2.0, -3.0, {0.01, 0.0}, 0.01});
    const CurrentField field(c);
    double largest = 0.0;
    for (double t : {0.0, 50.0}) {
      for (double x = -8.0; x <= 17.0; x += 0.011) {
        for (double y = -7.0; y <= 7.0; y += 0.23) {
          largest = std::max(largest, norm(field.drift(field.velocity({x, y}, t))));
        }
      }
    }
    EXPECT_LE(largest, field.max_drift_mps());
    EXPECT_GT(largest, 0.2 * field.max_drift_mps());  // and is not absurdly loose
  }
  CurrentConfig shrinking = single_vortex(1.0, 1.0);
  shrinking.vortices[0].viscosity_m2ps = -1e-3;
  EXPECT_TRUE(std::isinf(CurrentField(shrinking).max_drift_mps()));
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
