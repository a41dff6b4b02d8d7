// Scenarios shared by the env tests.
#pragma once

#include "config/scenario.h"

namespace auvtrack::test {

// Three AUVs started in a column near the arena corner, with the paper's obstacle in their way.
inline Scenario three_auvs_near_the_obstacle() {
  Scenario s;
  s.auv.starts_m = {{16.0, 16.0}, {16.0, 15.0}, {16.0, 14.0}};
  s.obstacles.push_back({{7.0, 8.0}, 1.85});
  return s;
}

}  // namespace auvtrack::test
