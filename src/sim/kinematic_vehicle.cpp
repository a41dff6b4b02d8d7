#include "sim/kinematic_vehicle.h"

#include <bit>
#include <cstdint>

namespace auvtrack {

ArcStepper::ArcStepper(double heading_rad, double speed, double yaw, double dt_s)
    : yaw_rate_radps(yaw), speed_mps(speed) {
  const double half_turn = 0.5 * yaw * dt_s;
  const double sinc = std::abs(half_turn) > 1e-6 ? std::sin(half_turn) / half_turn
                                                 : 1.0 - half_turn * half_turn / 6.0;
  chord_m = speed * dt_s * sinc;
  turn_rad = 2.0 * half_turn;
  turn = {std::cos(turn_rad), std::sin(turn_rad)};
  restart(heading_rad, dt_s);
}

void ArcStepper::restart(double heading_rad, double dt_s) {
  const double half_turn = 0.5 * yaw_rate_radps * dt_s;
  mid_direction = {std::cos(heading_rad + half_turn), std::sin(heading_rad + half_turn)};
  start_heading_rad = heading_rad;
  start_mid_direction = mid_direction;
}

namespace {

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace

void ArcStepper::start(double heading_rad, double speed, double yaw, double dt_s, bool started) {
  if (!started || !same_bits(yaw_rate_radps, yaw) || !same_bits(speed_mps, speed)) {
    *this = ArcStepper(heading_rad, speed, yaw, dt_s);
  } else if (!same_bits(start_heading_rad, heading_rad)) {
    restart(heading_rad, dt_s);
  } else {
    mid_direction = start_mid_direction;
  }
}

}  // namespace auvtrack
