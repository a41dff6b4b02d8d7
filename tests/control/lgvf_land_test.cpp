// The lgvf controller avoids the land of a gridded current (docs/currents.md, land).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../sim/netcdf_fixtures.h"
#include "control/lgvf.h"
#include "control/policy.h"
#include "env/tracking_env.h"
#include "sim/gridded_current.h"

namespace auvtrack {
namespace {

// Still water on x, y = −20 … 20 m every metre (land disks of radius 0.5 m) with a land patch
// of 2 × 3 nodes, x ∈ {5, 6}, y ∈ {−1, 0, 1}: 3 m across the line y = 0.
std::string patch_cdl() {
  std::string axis, u;
  for (int k = -20; k <= 20; ++k) axis += (k > -20 ? ", " : "") + std::to_string(k);
  for (int j = -20; j <= 20; ++j) {
    for (int i = -20; i <= 20; ++i) {
      const bool land = (i == 5 || i == 6) && std::abs(j) <= 1;
      u += std::string(i > -20 || j > -20 ? ", " : "") + (land ? "-999" : "0");
    }
  }
  return "netcdf patch {\ndimensions:\n x = 41 ;\n y = 41 ;\nvariables:\n"
         " double x(x) ;\n  x:units = \"m\" ;\n double y(y) ;\n  y:units = \"m\" ;\n"
         " double u(y, x) ;\n  u:units = \"m/s\" ;\n  u:_FillValue = -999. ;\n"
         " double v(y, x) ;\n  v:units = \"m/s\" ;\n"
         "data:\n x = " +
         axis + " ;\n y = " + axis + " ;\n u = " + u + " ;\n v = " + u + " ;\n}\n";
}

class LgvfLandTest : public test::NetcdfFiles {
 protected:
  // One AUV at the origin heading east (+x) straight at the patch; a still target at
  // (12, 0) behind it.
  Scenario scenario() {
    ncgen("patch", patch_cdl());
    return load(R"([time]
max_decisions = 600
[auv]
starts_m = [[0.0, 0.0]]
heading_min_rad = 0.0
heading_max_rad = 0.0
[target]
start_m = [12.0, 0.0]
speed_mps = 0.0
[current]
source = "netcdf"
file = "patch.nc"
)");
  }

  struct Run {
    int contact_decisions = 0;
    double final_distance_m = 0.0;
  };
  static Run run(const Scenario& s, Policy& policy) {
    TrackingEnv env(s);
    env.reset(1);
    policy.reset(env, 1);
    std::vector<double> yaw(1);
    Run r;
    while (!env.done()) {
      policy.act(env, yaw);
      env.step(std::span<const double>(yaw));
      if (env.world().contacts[0].with_obstacle) ++r.contact_decisions;
    }
    r.final_distance_m = norm(env.world().target.position_m - env.world().auvs[0].position_m);
    return r;
  }
};

TEST_F(LgvfLandTest, GoesAroundALandPatchThatStraightRunsInto) {
  const Scenario s = scenario();
  ASSERT_EQ(CurrentField(s).grid()->land_nodes().size(), 6u);
  StraightPolicy straight;
  EXPECT_GT(run(s, straight).contact_decisions, 0);
  LgvfPolicy lgvf(s);
  const Run avoided = run(s, lgvf);
  EXPECT_EQ(avoided.contact_decisions, 0);
  // Past the patch and on the standoff circle (r0 = 2 m) around the target.
  EXPECT_NEAR(avoided.final_distance_m, s.reward.standoff_radius_m, 0.3);
}

}  // namespace
}  // namespace auvtrack
