// Physical bounds shared by the layers that check input against them.
#pragma once

namespace auvtrack {

// The largest speed a scenario or data file may give anything: a vehicle, a vortex drift, the
// background current and every node of a gridded current (|u|, |v| <= this) [m/s].
inline constexpr double kMaxSpeedMps = 100.0;

}  // namespace auvtrack
