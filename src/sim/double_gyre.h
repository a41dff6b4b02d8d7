// The time-periodic double gyre of Shadden, Lekien & Marsden (2005, Physica D 212, Eq. 7–9),
// ψ̂ = sin(π f(ξ, t)) sin(π η), f = ε sin(ωt) ξ² + (1 − 2ε sin(ωt)) ξ on [0, 2] × [0, 1],
// stretched onto the arena |x|, |y| <= h: ξ = (x + h)/h, η = (y + h)/(2h), with the stream
// function Ψ = (A·h/π)·ψ̂ [m²/s], so that u = −∂Ψ/∂y, v = ∂Ψ/∂x and A is the peak speed of the
// steady gyres (ε = 0) [m/s]; outside the arena the flow is that of the nearest arena point
// (docs/currents.md#double-gyre).
#pragma once

#include <algorithm>
#include <cmath>

#include "config/scenario.h"
#include "core/vec2.h"

namespace auvtrack {

class DoubleGyre {
 public:
  DoubleGyre(const DoubleGyreConfig& config, double arena_half_width_m)
      : config_(config), h_(arena_half_width_m) {}

  // The field frozen at time t: a(t) = ε sin(ωt), b(t) = 1 − 2a.
  struct At {
    double a = 0.0;
    double b = 1.0;
  };
  At at(double time_s) const {
    const double a = config_.epsilon * std::sin(config_.angular_frequency_radps * time_s);
    return {a, 1.0 - 2.0 * a};
  }

  double stream_function(Vec2 p, At t) const {
    const auto [xi, eta] = domain(p);
    const double f = t.a * xi * xi + t.b * xi;
    return config_.amplitude_mps * h_ / kPi * std::sin(kPi * f) * std::sin(kPi * eta);
  }

  // u = −∂Ψ/∂y = −(A/2) sin(πf) cos(πη), v = ∂Ψ/∂x = A cos(πf) sin(πη) ∂f/∂ξ.
  Vec2 velocity(Vec2 p, At t) const {
    const auto [xi, eta] = domain(p);
    const double f = t.a * xi * xi + t.b * xi;
    const double df = 2.0 * t.a * xi + t.b;
    const double amplitude = config_.amplitude_mps;
    return {-0.5 * amplitude * std::sin(kPi * f) * std::cos(kPi * eta),
            amplitude * std::cos(kPi * f) * std::sin(kPi * eta) * df};
  }

  // ∇²Ψ = (A h/π)(ψ̂_ξξ/h² + ψ̂_ηη/(4h²)) [1/s].
  double vorticity(Vec2 p, At t) const {
    const auto [xi, eta] = domain(p);
    const double f = t.a * xi * xi + t.b * xi;
    const double df = 2.0 * t.a * xi + t.b;
    const double sin_f = std::sin(kPi * f), sin_eta = std::sin(kPi * eta);
    const double psi_xixi =
        (-kPi * kPi * sin_f * df * df + kPi * std::cos(kPi * f) * 2.0 * t.a) * sin_eta;
    const double psi_etaeta = -kPi * kPi * sin_f * sin_eta;
    return config_.amplitude_mps / (kPi * h_) * (psi_xixi + 0.25 * psi_etaeta);
  }

  // |u| <= A/2 and |v| <= A·max|∂f/∂ξ| <= A(1 + 2|ε|) (∂f/∂ξ = 2aξ + 1 − 2a is linear in
  // ξ ∈ [0, 2], between 1 − 2a and 1 + 2a).
  double max_speed_mps() const {
    const double amplitude = std::abs(config_.amplitude_mps);
    return std::hypot(0.5 * amplitude, amplitude * (1.0 + 2.0 * std::abs(config_.epsilon)));
  }

 private:
  // (ξ, η) of p, with points outside the arena taken at the nearest arena point (the flow is
  // tangent to the arena's edges there, so it stays continuous and bounded).
  Vec2 domain(Vec2 p) const {
    return {(std::clamp(p.x, -h_, h_) + h_) / h_, (std::clamp(p.y, -h_, h_) + h_) / (2.0 * h_)};
  }

  DoubleGyreConfig config_;
  double h_;
};

}  // namespace auvtrack
