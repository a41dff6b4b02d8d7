// The double gyre (Shadden, Lekien & Marsden 2005) stretched onto the arena.
#include "sim/double_gyre.h"

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>
#include <functional>
#include <string>

#include "config/scenario_loader.h"
#include "netcdf_fixtures.h"
#include "sim/current_field.h"

namespace auvtrack {
namespace {

DoubleGyreConfig gyre_config() {
  DoubleGyreConfig c;
  c.amplitude_mps = 0.07;
  c.epsilon = 0.2;
  c.angular_frequency_radps = 0.03;
  return c;
}

TEST(DoubleGyreTest, VelocityIsTheCurlOfTheStreamFunction) {
  const double h = 20.0;
  const DoubleGyre gyre(gyre_config(), h);
  const double step = 1e-4;
  for (double t : {0.0, 13.0, 52.0, 140.0}) {
    const DoubleGyre::At at = gyre.at(t);
    auto psi = [&](double x, double y) { return gyre.stream_function({x, y}, at); };
    for (const Vec2 p : {Vec2{-15.0, -12.0}, Vec2{0.3, 0.0}, Vec2{7.5, 18.0}, Vec2{19.0, -3.0}}) {
      const double dpsi_dx = (psi(p.x + step, p.y) - psi(p.x - step, p.y)) / (2 * step);
      const double dpsi_dy = (psi(p.x, p.y + step) - psi(p.x, p.y - step)) / (2 * step);
      const Vec2 u = gyre.velocity(p, at);
      EXPECT_NEAR(u.x, -dpsi_dy, 1e-9) << t << " " << p.x << " " << p.y;
      EXPECT_NEAR(u.y, dpsi_dx, 1e-9) << t << " " << p.x << " " << p.y;
      // Vorticity = ∇²Ψ by the five-point stencil.
      const double big = 1e-3;
      const double laplacian = (psi(p.x + big, p.y) + psi(p.x - big, p.y) + psi(p.x, p.y + big) +
                                psi(p.x, p.y - big) - 4 * psi(p.x, p.y)) /
                               (big * big);
      EXPECT_NEAR(gyre.vorticity(p, at), laplacian, 1e-6) << t << " " << p.x << " " << p.y;
    }
  }
}

TEST(DoubleGyreTest, MapsTheArenaOntoTheUnitGyres) {
  const double h = 20.0;
  DoubleGyreConfig steady = gyre_config();
  steady.epsilon = 0.0;
  const DoubleGyre gyre(steady, h);
  const DoubleGyre::At at = gyre.at(0.0);
  // Ψ = (A·h/π) sin(πξ) sin(πη): the western gyre's centre ξ = η = 1/2 is (−h/2, 0).
  EXPECT_NEAR(gyre.stream_function({-10.0, 0.0}, at), 0.07 * h / kPi, 1e-15);
  EXPECT_NEAR(norm(gyre.velocity({-10.0, 0.0}, at)), 0.0, 1e-15);
  // On the dividing line x = 0 the flow runs south at the peak speed A.
  EXPECT_NEAR(gyre.velocity({0.0, 0.0}, at).y, -0.07, 1e-15);
  // Tangent to the arena's edges; outside, the nearest edge point's flow.
  EXPECT_NEAR(gyre.velocity({5.0, 20.0}, at).y, 0.0, 1e-15);
  EXPECT_NEAR(gyre.velocity({-20.0, 3.0}, at).x, 0.0, 1e-15);
  EXPECT_EQ(gyre.velocity({5.0, 25.0}, at).x, gyre.velocity({5.0, 20.0}, at).x);
}

TEST(DoubleGyreTest, TheSpeedBoundHolds) {
  const DoubleGyre gyre(gyre_config(), 20.0);
  double largest = 0.0;
  for (double t = 0.0; t < 220.0; t += 7.0) {
    for (double x = -22.0; x <= 22.0; x += 0.5) {
      for (double y = -22.0; y <= 22.0; y += 0.5) {
        largest = std::max(largest, norm(gyre.velocity({x, y}, gyre.at(t))));
      }
    }
  }
  EXPECT_LE(largest, gyre.max_speed_mps());
  EXPECT_GT(largest, 0.9 * 0.07 * (1.0 + 2.0 * 0.2));  // and is not loose
}

TEST(DoubleGyreTest, TheCurrentFieldAddsItToTheVortices) {
  Scenario s;
  s.current.model = CurrentModel::kDoubleGyre;
  s.current.double_gyre = gyre_config();
  s.current.vortices.push_back({{3.0, 4.0}, 1.0, 0.2});
  const CurrentField field(s);
  EXPECT_FALSE(field.is_steady());
  Scenario vortex_only = s;
  vortex_only.current.model = CurrentModel::kLambOseen;
  const DoubleGyre gyre(s.current.double_gyre, s.arena_half_width_m);
  const Vec2 p{2.0, 5.0};
  const double t = 31.0;
  const Vec2 want = CurrentField(vortex_only).velocity(p, t) + gyre.velocity(p, gyre.at(t));
  EXPECT_NEAR(field.velocity(p, t).x, want.x, 1e-15);
  EXPECT_NEAR(field.velocity(p, t).y, want.y, 1e-15);
  EXPECT_NEAR(field.vorticity(p, t),
              CurrentField(vortex_only).vorticity(p, t) + gyre.vorticity(p, gyre.at(t)), 1e-15);
  EXPECT_DOUBLE_EQ(field.max_drift_mps(),
                   CurrentField(vortex_only).max_drift_mps() + gyre.max_speed_mps());
  // Without the arena the gyre cannot be placed.
  EXPECT_THROW(CurrentField{s.current}, std::invalid_argument);
  // ε = 0: a steady field.
  s.current.double_gyre.epsilon = 0.0;
  EXPECT_TRUE(CurrentField(s).is_steady());
}

// scenarios/double-gyre.toml (the paper's preset plus its differences) loads with the file
// loader; it sets every key of the double gyre itself and drops the paper's vortices.
TEST(DoubleGyreTest, TheSuiteScenarioFileLoadsAndSetsTheGyre) {
  const std::filesystem::path root = test::repository_root();
  ASSERT_FALSE(root.empty()) << "set AUVTRACK_SOURCE_DIR to the checkout";
  const std::filesystem::path path = root / "scenarios" / "double-gyre.toml";
  const Scenario s = load_scenario(path.string());
  EXPECT_EQ(s.name, "double-gyre");
  EXPECT_EQ(s.current.model, CurrentModel::kDoubleGyre);
  EXPECT_TRUE(s.current.vortices.empty());
  EXPECT_FALSE(CurrentField(s).is_steady());
  const toml::table file = toml::parse_file(path.string());
  const toml::table* gyre = file["current"]["double_gyre"].as_table();
  ASSERT_NE(gyre, nullptr);
  const toml::table resolved = scenario_to_table(s);
  for (const auto& [key, value] : *resolved["current"]["double_gyre"].as_table()) {
    EXPECT_TRUE(gyre->contains(key.str())) << "current.double_gyre." << key.str() << " is not set";
  }
}

}  // namespace
}  // namespace auvtrack
