#include "sim/current_field.h"

#include <cmath>
#include <stdexcept>

namespace auvtrack {

namespace {
// Beyond r² = 40·r_v² the core factor 1 − e^{−r²/r_v²} equals 1 in double precision,
// so the exponential is skipped: most of the arena is far from every core.
constexpr double kFarFieldRatio = 40.0;
constexpr double kTwoPi = 2.0 * kPi;
}  // namespace

CurrentField::CurrentField(const CurrentConfig& config) : config_(config) {
  const DragCouplingConfig& d = config.drag;
  const double area_m2 = kPi * d.reference_radius_m * d.reference_radius_m;
  drag_gain_ = d.gain_mps_per_n * 0.5 * d.water_density_kgpm3 * area_m2 * d.drag_coefficient;
  for (const Vortex& v : config.vortices) {
    if (v.drift_mps.x != 0.0 || v.drift_mps.y != 0.0 || v.viscosity_m2ps != 0.0) steady_ = false;
  }
}

CurrentField::Snapshot CurrentField::at(double time_s) const {
  Snapshot snapshot;
  update(snapshot, time_s);
  return snapshot;
}

void CurrentField::update(Snapshot& snapshot, double time_s) const {
  snapshot.background_mps_ = config_.background_mps;
  snapshot.vortices_.resize(config_.vortices.size());
  for (std::size_t k = 0; k < config_.vortices.size(); ++k) {
    const Vortex& v = config_.vortices[k];
    const double rv2 = v.core_radius_m * v.core_radius_m + 4.0 * v.viscosity_m2ps * time_s;
    snapshot.vortices_[k] = {v.centre_m + time_s * v.drift_mps, rv2, 1.0 / rv2, v.strength_m2ps,
                             v.strength_m2ps / kTwoPi};
  }
}

Vec2 CurrentField::Snapshot::velocity(Vec2 p) const {
  Vec2 u = background_mps_;
  for (const VortexAt& v : vortices_) {
    const double dx = p.x - v.centre_m.x;
    const double dy = p.y - v.centre_m.y;
    const double r2 = dx * dx + dy * dy;
    const double ratio = r2 * v.inverse_core_radius_squared;
    // (1 − e^{−r²/r_v²}) / r², with its finite limit 1/r_v² at the centre.
    double core_over_r2;
    if (ratio > kFarFieldRatio) {
      core_over_r2 = 1.0 / r2;
    } else if (ratio > 1e-12) {
      core_over_r2 = -std::expm1(-ratio) / r2;
    } else {
      core_over_r2 = v.inverse_core_radius_squared;
    }
    const double k = v.strength_over_2pi * core_over_r2;
    u.x -= k * dy;  // Eq. 3
    u.y += k * dx;  // Eq. 4
  }
  return u;
}

double CurrentField::Snapshot::vorticity(Vec2 p) const {
  double w = 0.0;
  for (const VortexAt& v : vortices_) {
    const double r2 = norm_squared(p - v.centre_m);
    w += v.strength_m2ps / (kPi * v.core_radius_squared_m2) *
         std::exp(-r2 / v.core_radius_squared_m2);  // Eq. 5
  }
  return w;
}

void CurrentField::sample(std::span<const Vec2> positions, double time_s,
                          std::span<Vec2> velocities, std::span<double> vorticities) const {
  if (velocities.size() != positions.size() ||
      (!vorticities.empty() && vorticities.size() != positions.size())) {
    throw std::invalid_argument("CurrentField::sample: output spans must match positions");
  }
  const Snapshot snapshot = at(time_s);
  for (std::size_t k = 0; k < positions.size(); ++k) {
    velocities[k] = snapshot.velocity(positions[k]);
    if (!vorticities.empty()) vorticities[k] = snapshot.vorticity(positions[k]);
  }
}

}  // namespace auvtrack
