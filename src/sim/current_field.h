// Ocean current: superposed Lamb–Oseen vortices (Eq. 3–5) plus a uniform background,
// with the vortex extensions of docs/model.md (centre drift, viscous core growth).
#pragma once

#include <span>
#include <vector>

#include "config/scenario.h"

namespace auvtrack {

class CurrentField {
 public:
  explicit CurrentField(const CurrentConfig& config);

  // One vortex frozen at a time t: where its centre is and how wide its core is.
  struct VortexAt {
    Vec2 centre_m;
    double core_radius_squared_m2;       // r_v(t)² = r_v² + 4νt
    double inverse_core_radius_squared;  // 1/r_v(t)² [1/m²]
    double strength_m2ps;
    double strength_over_2pi;  // Ω/2π [m²/s]
  };

  // The field frozen at time t; the fast path for evaluating many points at one instant.
  class Snapshot {
   public:
    Vec2 velocity(Vec2 p) const;     // Eq. 3–4 summed, plus background [m/s]
    double vorticity(Vec2 p) const;  // Eq. 5 summed [1/s]

   private:
    friend class CurrentField;
    Vec2 background_mps_{};
    std::vector<VortexAt> vortices_;
  };

  Snapshot at(double time_s) const;
  // Refreshes `snapshot` for time t without allocating (used every physics step).
  void update(Snapshot& snapshot, double time_s) const;

  Vec2 velocity(Vec2 p, double time_s) const { return at(time_s).velocity(p); }
  double vorticity(Vec2 p, double time_s) const { return at(time_s).vorticity(p); }

  // Batched form: velocities[k], vorticities[k] at positions[k] (spans of equal size;
  // vorticities may be empty to skip them).
  void sample(std::span<const Vec2> positions, double time_s, std::span<Vec2> velocities,
              std::span<double> vorticities) const;

  // Extra ground velocity a vehicle receives from the current u at its position (NOTES §3):
  // u itself for advection, σ0·½ρAC_d‖u‖²·û for the Eq. 6–7 drag coupling.
  Vec2 drift(Vec2 current_mps) const {
    if (config_.coupling == CurrentCoupling::kAdvection) return current_mps;
    return (drag_gain_ * norm(current_mps)) * current_mps;  // Eq. 6–7
  }

  // True when no vortex drifts or diffuses: one snapshot serves every time.
  bool is_steady() const { return steady_; }

  const CurrentConfig& config() const { return config_; }

 private:
  CurrentConfig config_;
  double drag_gain_ = 0.0;  // σ0·½ρAC_d [s/m]: drift = gain·‖u‖·u
  bool steady_ = true;
};

}  // namespace auvtrack
