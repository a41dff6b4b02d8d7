#include "env/target_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/world.h"

namespace auvtrack {

namespace {

// A numerical floor of the measurement variances [m², rad²]: with zero configured noise the
// filters stay solvable (several exact contacts of one time make S singular) and the estimate
// still equals the truth to about 1e-6 m.
constexpr double kVarianceFloor = 1e-12;

using Mat4 = std::array<double, 16>;
using Vec4 = std::array<double, 4>;

double wrap_bearing(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// F P Fᵀ + Q of the constant-velocity model over dt (per axis F = [1 dt; 0 1],
// Q = q [dt³/3 dt²/2; dt²/2 dt]).
void predict(Vec4& x, Mat4& p, double dt, double q) {
  if (dt <= 0.0) return;
  x[0] += dt * x[2];
  x[1] += dt * x[3];
  // P ← F P: rows 0, 1 get dt × rows 2, 3; then P ← P Fᵀ: columns likewise.
  for (int c = 0; c < 4; ++c) {
    p[0 * 4 + c] += dt * p[2 * 4 + c];
    p[1 * 4 + c] += dt * p[3 * 4 + c];
  }
  for (int r = 0; r < 4; ++r) {
    p[r * 4 + 0] += dt * p[r * 4 + 2];
    p[r * 4 + 1] += dt * p[r * 4 + 3];
  }
  const double qpp = q * dt * dt * dt / 3.0, qpv = q * dt * dt / 2.0, qvv = q * dt;
  for (int a = 0; a < 2; ++a) {
    p[a * 4 + a] += qpp;
    p[a * 4 + a + 2] += qpv;
    p[(a + 2) * 4 + a] += qpv;
    p[(a + 2) * 4 + a + 2] += qvv;
  }
}

// In-place Cholesky factor (lower) of the m × m SPD matrix a; false if not positive definite.
bool cholesky(std::vector<double>& a, int m) {
  for (int j = 0; j < m; ++j) {
    double d = a[j * m + j];
    for (int k = 0; k < j; ++k) d -= a[j * m + k] * a[j * m + k];
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    a[j * m + j] = d;
    for (int i = j + 1; i < m; ++i) {
      double s = a[i * m + j];
      for (int k = 0; k < j; ++k) s -= a[i * m + k] * a[j * m + k];
      a[i * m + j] = s / d;
    }
    for (int k = j + 1; k < m; ++k) a[j * m + k] = 0.0;
  }
  return true;
}

// Solves L Lᵀ x = b in place (L from cholesky()).
void cholesky_solve(const std::vector<double>& l, int m, double* b) {
  for (int i = 0; i < m; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i * m + k] * b[k];
    b[i] = s / l[i * m + i];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < m; ++k) s -= l[k * m + i] * b[k];
    b[i] = s / l[i * m + i];
  }
}

// The Kalman update of (x, P) with m linear(ised) rows H (m × 4), innovation ν and noise R
// (m × m): K = P Hᵀ S⁻¹, x += K ν, P = (I − K H) P (I − K H)ᵀ + K R Kᵀ (Joseph form).
// Returns K (4 × m) in `gain`; false (nothing changed) if S is not positive definite.
bool kalman_update(Vec4& x, Mat4& p, int m, const std::vector<double>& h,
                   const std::vector<double>& innovation, const std::vector<double>& r,
                   std::vector<double>* gain_out = nullptr) {
  std::vector<double> ph(4 * m, 0.0);  // P Hᵀ, 4 × m
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < m; ++j) {
      double s = 0.0;
      for (int k = 0; k < 4; ++k) s += p[i * 4 + k] * h[j * 4 + k];
      ph[i * m + j] = s;
    }
  }
  std::vector<double> s(m * m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      double v = r[i * m + j];
      for (int k = 0; k < 4; ++k) v += h[i * 4 + k] * ph[k * m + j];
      s[i * m + j] = v;
    }
  }
  if (!cholesky(s, m)) return false;
  // K = P Hᵀ S⁻¹: each row of K solves S kᵀ = (P Hᵀ)ᵀ's column (S symmetric).
  std::vector<double> gain(ph);
  for (int i = 0; i < 4; ++i) cholesky_solve(s, m, &gain[i * m]);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < m; ++j) x[i] += gain[i * m + j] * innovation[j];
  }
  // A = I − K H.
  Mat4 a{};
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) {
      double v = i == k ? 1.0 : 0.0;
      for (int j = 0; j < m; ++j) v -= gain[i * m + j] * h[j * 4 + k];
      a[i * 4 + k] = v;
    }
  }
  Mat4 ap{};
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) {
      double v = 0.0;
      for (int l = 0; l < 4; ++l) v += a[i * 4 + l] * p[l * 4 + k];
      ap[i * 4 + k] = v;
    }
  }
  std::vector<double> kr(4 * m, 0.0);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < m; ++j) {
      double v = 0.0;
      for (int l = 0; l < m; ++l) v += gain[i * m + l] * r[l * m + j];
      kr[i * m + j] = v;
    }
  }
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) {
      double v = 0.0;
      for (int l = 0; l < 4; ++l) v += ap[i * 4 + l] * a[k * 4 + l];
      for (int j = 0; j < m; ++j) v += kr[i * m + j] * gain[k * m + j];
      p[i * 4 + k] = v;
    }
  }
  // Exact symmetry.
  for (int i = 0; i < 4; ++i) {
    for (int k = i + 1; k < 4; ++k) {
      const double v = 0.5 * (p[i * 4 + k] + p[k * 4 + i]);
      p[i * 4 + k] = v;
      p[k * 4 + i] = v;
    }
  }
  if (gain_out) *gain_out = std::move(gain);
  return true;
}

// Two independent standard normals from one Box–Muller pair (the particle filter draws millions;
// Rng::normal() discards the twin).
std::array<double, 2> normal_pair(Rng& rng) {
  const double u1 = 1.0 - rng.uniform();  // (0, 1]
  const double u2 = rng.uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  return {r * std::cos(angle), r * std::sin(angle)};
}

// Lower Cholesky factor of a 4 × 4 covariance, with a small diagonal floor so that a degenerate
// (e.g. exactly known) component does not fail.
Mat4 cholesky4(const Mat4& c) {
  std::vector<double> a(c.begin(), c.end());
  double trace = 0.0;
  for (int i = 0; i < 4; ++i) trace += c[i * 4 + i];
  const double floor = 1e-12 * std::max(trace, 1e-12);
  for (int i = 0; i < 4; ++i) a[i * 4 + i] += floor;
  if (!cholesky(a, 4)) {
    // Not positive semi-definite from rounding: the diagonal alone.
    Mat4 d{};
    for (int i = 0; i < 4; ++i) d[i * 4 + i] = std::sqrt(std::max(c[i * 4 + i], 0.0) + floor);
    return d;
  }
  Mat4 out{};
  std::copy(a.begin(), a.end(), out.begin());
  return out;
}

}  // namespace

TargetEstimate::Ellipse TargetEstimate::position_ellipse() const {
  const double a = covariance[0], b = covariance[1], d = covariance[5];
  const double mean = 0.5 * (a + d);
  const double half_diff = 0.5 * (a - d);
  const double radius = std::hypot(half_diff, b);
  Ellipse e;
  e.major_sigma_m = std::sqrt(std::max(mean + radius, 0.0));
  e.minor_sigma_m = std::sqrt(std::max(mean - radius, 0.0));
  if (radius > 0.0) {
    // Eigenvector of λ_max: angle θ with tan 2θ = 2b/(a − d).
    const double theta = 0.5 * std::atan2(b, half_diff);
    e.major_axis = {std::cos(theta), std::sin(theta)};
  }
  return e;
}

// ---------------------------------------------------------------------------------------------
// SonarSensor

SonarSensor::SonarSensor(const SensingConfig& config) : config_(config) {}

void SonarSensor::measure(double time_s, Vec2 target_m, std::span<const Vec2> auv_positions_m,
                          std::vector<SonarMeasurement>& out) {
  const bool bearing = config_.mode == SensingMode::kRangeBearing;
  for (const Vec2 q : auv_positions_m) {
    const double detect = rng_.uniform();
    const double range_noise = rng_.normal();
    const double bearing_noise = rng_.normal();
    const Vec2 rel = target_m - q;
    const double range = norm(rel);
    if (range > config_.max_range_m || !(detect < config_.detection_probability)) continue;
    SonarMeasurement m;
    m.time_s = time_s;
    m.sensor_m = q;
    m.range_m = range + config_.range_sigma_m * range_noise;
    if (bearing) {
      m.bearing_rad =
          wrap_bearing(std::atan2(rel.y, rel.x) + config_.bearing_sigma_rad * bearing_noise);
    }
    out.push_back(m);
  }
}

// ---------------------------------------------------------------------------------------------
// TargetEstimator

TargetEstimator::TargetEstimator(const SensingConfig& config) : config_(config) { reset(0); }

void TargetEstimator::reset(std::uint64_t stream_seed) {
  time_s_ = 0.0;
  const double sp = config_.prior_position_sigma_m;
  const double sv = config_.prior_velocity_sigma_mps;
  mean_ = {config_.prior_mean_m.x, config_.prior_mean_m.y, 0.0, 0.0};
  cov_ = {};
  cov_[0] = cov_[5] = sp * sp;
  cov_[10] = cov_[15] = sv * sv;
  if (config_.estimator != TargetEstimatorKind::kParticle) return;
  rng_.reseed(stream_seed);
  const std::size_t n = static_cast<std::size_t>(config_.particles);
  particles_.resize(n);
  for (Vec4& x : particles_) {
    x[0] = config_.prior_mean_m.x + sp * rng_.normal();
    x[1] = config_.prior_mean_m.y + sp * rng_.normal();
    x[2] = sv * rng_.normal();
    x[3] = sv * rng_.normal();
  }
  weights_.assign(n, 1.0 / static_cast<double>(n));
  particle_moments();
}

void TargetEstimator::predict_moments(double dt) {
  predict(mean_, cov_, dt, config_.process_noise_m2ps3);
}

void TargetEstimator::process(double time_s, std::span<const SonarMeasurement> batch) {
  if (time_s < time_s_) {
    throw std::logic_error("TargetEstimator::process: measurements out of time order");
  }
  if (config_.estimator == TargetEstimatorKind::kParticle) {
    process_particles(time_s, batch);
    return;
  }
  predict_moments(time_s - time_s_);
  time_s_ = time_s;
  if (batch.empty()) return;
  if (config_.mode == SensingMode::kRangeBearing) {
    for (const SonarMeasurement& m : batch) update_range_bearing(m);
  } else {
    update_range_only(batch);
  }
}

// Converted measurement: z = q + ρ(cos β, sin β), R = J diag(σ_r², σ_b²) Jᵀ with J the
// Jacobian of the conversion at (ρ, β).
void TargetEstimator::update_range_bearing(const SonarMeasurement& m) {
  const double c = std::cos(m.bearing_rad), s = std::sin(m.bearing_rad);
  const double rho = m.range_m;
  const Vec2 z = m.sensor_m + rho * Vec2{c, s};
  const double vr = std::max(config_.range_sigma_m * config_.range_sigma_m, kVarianceFloor);
  const double vb = std::max(config_.bearing_sigma_rad * config_.bearing_sigma_rad, kVarianceFloor);
  // J = [c −ρs; s ρc].
  const double j00 = c, j01 = -rho * s, j10 = s, j11 = rho * c;
  std::vector<double> r{j00 * j00 * vr + j01 * j01 * vb, j00 * j10 * vr + j01 * j11 * vb,
                        j10 * j00 * vr + j11 * j01 * vb, j10 * j10 * vr + j11 * j11 * vb};
  // A floor on both axes keeps R positive definite at ρ = 0.
  r[0] += kVarianceFloor;
  r[3] += kVarianceFloor;
  const std::vector<double> h{1, 0, 0, 0, 0, 1, 0, 0};
  const std::vector<double> innovation{z.x - mean_[0], z.y - mean_[1]};
  kalman_update(mean_, cov_, 2, h, innovation, r);
}

// Iterated EKF over the batch: x_{k+1} = x̄ + K_k (z − h(x_k) − H_k (x̄ − x_k)), K_k and H_k at
// x_k, until the step is below 1 µm (at most 20 iterations); P from the last linearisation.
void TargetEstimator::update_range_only(std::span<const SonarMeasurement> batch) {
  const Vec4 prior_mean = mean_;
  const Mat4 prior_cov = cov_;
  const double vr = std::max(config_.range_sigma_m * config_.range_sigma_m, kVarianceFloor);
  Vec4 iterate = prior_mean;
  Vec4 next_mean = prior_mean;
  Mat4 next_cov = prior_cov;
  constexpr int kMaxIterations = 20;
  for (int it = 0; it < kMaxIterations; ++it) {
    std::vector<double> h, innovation, r;
    int m = 0;
    for (const SonarMeasurement& z : batch) {
      const Vec2 rel = Vec2{iterate[0], iterate[1]} - z.sensor_m;
      const double range = norm(rel);
      if (range < 1e-9) continue;  // no direction to linearise along: skip this contact
      const double hx = rel.x / range, hy = rel.y / range;
      h.insert(h.end(), {hx, hy, 0.0, 0.0});
      innovation.push_back(z.range_m - range -
                           (hx * (prior_mean[0] - iterate[0]) + hy * (prior_mean[1] - iterate[1])));
      ++m;
    }
    if (m == 0) return;
    r.assign(m * m, 0.0);
    for (int i = 0; i < m; ++i) r[i * m + i] = vr;
    Vec4 x = prior_mean;
    Mat4 p = prior_cov;
    if (!kalman_update(x, p, m, h, innovation, r)) break;
    double step = 0.0;
    for (int i = 0; i < 2; ++i) step = std::max(step, std::abs(x[i] - iterate[i]));
    next_mean = x;
    next_cov = p;
    iterate = x;
    if (step < 1e-6) break;
  }
  mean_ = next_mean;
  cov_ = next_cov;
}

void TargetEstimator::process_particles(double time_s, std::span<const SonarMeasurement> batch) {
  const double dt = time_s - time_s_;
  time_s_ = time_s;
  const double q = config_.process_noise_m2ps3;
  // Exact sampling of the discrete white-acceleration noise per axis: (Δp, Δv) = L (n1, n2),
  // L the Cholesky factor of q [dt³/3 dt²/2; dt²/2 dt].
  const bool noisy = dt > 0.0 && q > 0.0;
  const double l11 = noisy ? std::sqrt(q * dt * dt * dt / 3.0) : 0.0;
  const double l21 = noisy ? 0.5 * std::sqrt(3.0 * q * dt) : 0.0;
  const double l22 = noisy ? 0.5 * std::sqrt(q * dt) : 0.0;
  for (Vec4& x : particles_) {
    x[0] += dt * x[2];
    x[1] += dt * x[3];
    if (noisy) {
      for (int a = 0; a < 2; ++a) {
        const auto [n1, n2] = normal_pair(rng_);
        x[a] += l11 * n1;
        x[a + 2] += l21 * n1 + l22 * n2;
      }
    }
  }
  if (batch.empty()) {
    particle_moments();
    return;
  }
  const bool bearing = config_.mode == SensingMode::kRangeBearing;
  const double inv_vr = 1.0 / (config_.range_sigma_m * config_.range_sigma_m);
  const double inv_vb =
      bearing ? 1.0 / (config_.bearing_sigma_rad * config_.bearing_sigma_rad) : 0.0;
  const std::size_t n = particles_.size();
  scratch_.resize(n);
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec4& x = particles_[k];
    double log_likelihood = std::log(weights_[k]);
    for (const SonarMeasurement& z : batch) {
      const Vec2 rel = Vec2{x[0], x[1]} - z.sensor_m;
      const double e = z.range_m - norm(rel);
      log_likelihood -= 0.5 * e * e * inv_vr;
      if (bearing) {
        const double eb = wrap_bearing(z.bearing_rad - std::atan2(rel.y, rel.x));
        log_likelihood -= 0.5 * eb * eb * inv_vb;
      }
    }
    scratch_[k] = log_likelihood;
    best = std::max(best, log_likelihood);
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    weights_[k] = std::exp(scratch_[k] - best);
    sum += weights_[k];
  }
  double sum_squares = 0.0;
  for (double& w : weights_) {
    w /= sum;
    sum_squares += w * w;
  }
  particle_moments();
  if (1.0 / sum_squares >= 0.5 * static_cast<double>(n)) return;

  // Systematic resampling: one uniform offset, n evenly spaced pointers into the cumulative
  // weights.
  const double inv_n = 1.0 / static_cast<double>(n);
  const double u0 = rng_.uniform() * inv_n;
  resampled_.resize(n);
  double cumulative = weights_[0];
  std::size_t source = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double pointer = u0 + static_cast<double>(k) * inv_n;
    while (pointer > cumulative && source + 1 < n) cumulative += weights_[++source];
    resampled_[k] = particles_[source];
  }
  // Regularisation: a Gaussian kernel with the particles' covariance and the optimal bandwidth
  // h = (4 / ((d + 2) N))^{1/(d+4)}, d = 4 (Musso, Oudjane & Le Gland 2001, Eq. 2.5), around the
  // particles shrunk toward their mean by a = √(1 − h²) so that the jitter keeps the mean and
  // covariance (Liu & West 2001, §3.3): without the shrinkage every resampling would inflate the
  // covariance by 1 + h², and the weakly observed velocity would random-walk.
  const double bandwidth = std::pow(4.0 / (6.0 * static_cast<double>(n)), 1.0 / 8.0);
  const double shrink = std::sqrt(1.0 - bandwidth * bandwidth);
  const Mat4 l = cholesky4(cov_);
  for (std::size_t k = 0; k < n; ++k) {
    const auto [e0, e1] = normal_pair(rng_);
    const auto [e2, e3] = normal_pair(rng_);
    const Vec4 e{e0, e1, e2, e3};
    Vec4& x = resampled_[k];
    for (int i = 0; i < 4; ++i) {
      double v = 0.0;
      for (int j = 0; j <= i; ++j) v += l[i * 4 + j] * e[j];
      x[i] = shrink * x[i] + (1.0 - shrink) * mean_[i] + bandwidth * v;
    }
  }
  particles_.swap(resampled_);
  std::fill(weights_.begin(), weights_.end(), inv_n);
  particle_moments();
}

void TargetEstimator::particle_moments() {
  Vec4 mean{};
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    for (int i = 0; i < 4; ++i) mean[i] += weights_[k] * particles_[k][i];
  }
  Mat4 cov{};
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    Vec4 d;
    for (int i = 0; i < 4; ++i) d[i] = particles_[k][i] - mean[i];
    for (int i = 0; i < 4; ++i) {
      for (int j = i; j < 4; ++j) cov[i * 4 + j] += weights_[k] * d[i] * d[j];
    }
  }
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < i; ++j) cov[i * 4 + j] = cov[j * 4 + i];
  }
  mean_ = mean;
  cov_ = cov;
}

TargetEstimate TargetEstimator::estimate_at(double time_s) const {
  Vec4 x = mean_;
  Mat4 p = cov_;
  predict(x, p, time_s - time_s_, config_.process_noise_m2ps3);
  TargetEstimate e;
  e.position_m = {x[0], x[1]};
  e.velocity_mps = {x[2], x[3]};
  e.covariance = p;
  return e;
}

// ---------------------------------------------------------------------------------------------
// TargetSensing

TargetSensing::TargetSensing(const Scenario& scenario)
    : sensor_(scenario.sensing), estimator_(scenario.sensing) {
  const double decision = scenario.decision_dt_s();
  decisions_per_measurement_ =
      std::max(1, static_cast<int>(std::lround(scenario.sensing.measurement_period_s / decision)));
  delay_decisions_ = static_cast<int>(std::lround(scenario.sensing.sharing_delay_s / decision));
}

void TargetSensing::reset(std::uint64_t seed, const WorldState& world) {
  sensor_.reset(derive_seed(seed, kSonarStream));
  estimator_.reset(derive_seed(seed, kParticleStream));
  in_transit_.clear();
  contacts_fused_ = 0;
  measure_and_fuse(world);
}

void TargetSensing::update(const WorldState& world) { measure_and_fuse(world); }

void TargetSensing::measure_and_fuse(const WorldState& world) {
  last_contacts_.clear();
  if (world.decision_step % decisions_per_measurement_ == 0) {
    auv_positions_.clear();
    for (const VehicleState& auv : world.auvs) auv_positions_.push_back(auv.position_m);
    sensor_.measure(world.time_s, world.target.position_m, auv_positions_, last_contacts_);
    in_transit_.push_back({world.decision_step, world.time_s, last_contacts_});
  }
  while (!in_transit_.empty() &&
         in_transit_.front().decision + delay_decisions_ <= world.decision_step) {
    const Batch& batch = in_transit_.front();
    estimator_.process(batch.time_s, batch.contacts);
    contacts_fused_ += static_cast<int>(batch.contacts.size());
    in_transit_.pop_front();
  }
  estimate_ = estimator_.estimate_at(world.time_s);
}

}  // namespace auvtrack
