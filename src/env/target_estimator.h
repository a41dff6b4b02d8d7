// Noisy sonar sensing of the target and the team's target estimator (docs/model.md#sensing).
// Physics-free: SonarSensor turns the true target position into measurements, TargetEstimator
// fuses measurements into an estimate of the target's state (x, y, vx, vy) under a
// constant-velocity model, and TargetSensing runs both for TrackingEnv (measurement schedule,
// sharing delay). Nothing here is used in SensingMode::kPerfect.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "config/scenario.h"
#include "core/rng.h"
#include "core/vec2.h"

namespace auvtrack {

struct WorldState;

// One sonar contact of one AUV.
struct SonarMeasurement {
  double time_s = 0.0;       // when it was taken [s]
  Vec2 sensor_m{};           // the measuring AUV's position then [m]
  double range_m = 0.0;      // |p_T − q_i| + noise [m]
  double bearing_rad = 0.0;  // world-frame direction of p_T − q_i + noise, in (−π, π] [rad];
                             // 0 and unused in range-only mode
};

// The state estimate (x, y, vx, vy) and its covariance, row-major 4 × 4 [m², m²/s, m²/s²].
struct TargetEstimate {
  Vec2 position_m{};
  Vec2 velocity_mps{};
  std::array<double, 16> covariance{};

  // Principal axes of the position covariance: standard deviations (major ≥ minor) [m] and the
  // major axis as a unit vector (defined up to sign; (1, 0) when the axes are equal).
  struct Ellipse {
    double major_sigma_m = 0.0;
    double minor_sigma_m = 0.0;
    Vec2 major_axis{1.0, 0.0};
  };
  Ellipse position_ellipse() const;
};

// Measures the target from every AUV: a contact needs the true range ≤ max_range_m and a
// detection draw below detection_probability; range (and bearing) get independent Gaussian
// noise. Each AUV draws three numbers per measurement time whether or not it detects, so the
// stream never depends on the geometry.
class SonarSensor {
 public:
  explicit SonarSensor(const SensingConfig& config);
  void reset(std::uint64_t stream_seed) { rng_.reseed(stream_seed); }
  // Appends the contacts of this measurement time to `out`.
  void measure(double time_s, Vec2 target_m, std::span<const Vec2> auv_positions_m,
               std::vector<SonarMeasurement>& out);

 private:
  SensingConfig config_;
  Rng rng_;
};

// The team's estimator: a constant-velocity model (white acceleration of spectral density q per
// axis; Bar-Shalom, Li & Kirubarajan 2001, §6.2.2) with
//  - range-bearing, EKF: each contact converted to a Cartesian position with its linearised
//    covariance (the converted-measurement Kalman filter, ibid. §10.4), a linear update;
//  - range-only, EKF: the contacts of one time fused together by an iterated EKF (Gauss–Newton
//    on the linearised ranges, Bell & Cathey 1993);
//  - particle: a bootstrap particle filter, weights from the Gaussian likelihood, systematic
//    resampling when the effective sample size drops below half (Arulampalam et al. 2002) and a
//    Gaussian jitter after each resampling (the regularised PF of Musso, Oudjane & Le Gland
//    2001, with the mean- and covariance-preserving shrinkage of Liu & West 2001) so that the
//    particles do not collapse.
// The prior at t = 0: position N(prior_mean_m, σ_p² I), velocity N(0, σ_v² I).
class TargetEstimator {
 public:
  explicit TargetEstimator(const SensingConfig& config);
  // Back to the prior at t = 0; the particle filter draws from Rng(stream_seed).
  void reset(std::uint64_t stream_seed);
  // Fuses the contacts taken at time_s (≥ the time of the previous call); an empty batch only
  // predicts.
  void process(double time_s, std::span<const SonarMeasurement> batch);
  // The estimate predicted from the last fused time to time_s (≥ it), without changing the
  // filter.
  TargetEstimate estimate_at(double time_s) const;
  double filter_time_s() const { return time_s_; }

 private:
  void predict_moments(double dt);
  void update_range_bearing(const SonarMeasurement& m);
  void update_range_only(std::span<const SonarMeasurement> batch);
  void process_particles(double time_s, std::span<const SonarMeasurement> batch);
  void particle_moments();

  SensingConfig config_;
  double time_s_ = 0.0;
  std::array<double, 4> mean_{};  // EKF state, or the particles' weighted mean
  std::array<double, 16> cov_{};  // its covariance
  std::vector<std::array<double, 4>> particles_;
  std::vector<double> weights_;  // normalised
  std::vector<double> scratch_;  // log-likelihoods, cumulative weights
  std::vector<std::array<double, 4>> resampled_;
  Rng rng_;
};

// Sensor, sharing delay and estimator of one env. Measurements are taken at decisions
// 0, k, 2k, … (k = measurement_period_s / decision interval) and reach the estimator
// sharing_delay_s later; all of them share that delay, so they arrive in time order and the
// estimator fuses each batch at its own timestamp, then predicts to the present.
class TargetSensing {
 public:
  explicit TargetSensing(const Scenario& scenario);
  // Seeds the sonar and the particle filter from their own streams of the episode seed, measures
  // at t = 0.
  void reset(std::uint64_t seed, const WorldState& world);
  // After each decision.
  void update(const WorldState& world);
  const TargetEstimate& estimate() const { return estimate_; }
  // Contacts taken at the last decision (empty if it was not a measurement time or nothing was
  // detected), and the number fused so far in the episode.
  std::span<const SonarMeasurement> last_contacts() const { return last_contacts_; }
  int contacts_fused() const { return contacts_fused_; }

 private:
  void measure_and_fuse(const WorldState& world);

  struct Batch {
    int decision = 0;  // when it was taken
    double time_s = 0.0;
    std::vector<SonarMeasurement> contacts;
  };
  int decisions_per_measurement_ = 1;
  int delay_decisions_ = 0;
  SonarSensor sensor_;
  TargetEstimator estimator_;
  std::deque<Batch> in_transit_;
  std::vector<Vec2> auv_positions_;
  std::vector<SonarMeasurement> last_contacts_;
  int contacts_fused_ = 0;
  TargetEstimate estimate_;
};

// The stream indices (core/rng.h derive_seed) of the sonar noise and the particle filter: away
// from the small indices the vector env uses for its copies.
inline constexpr std::uint64_t kSonarStream = 0x50A4'0001;
inline constexpr std::uint64_t kParticleStream = 0x50A4'0002;

}  // namespace auvtrack
