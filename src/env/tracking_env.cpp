#include "env/tracking_env.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "env/guidance_field.h"

namespace auvtrack {

namespace {
// Elements before the per-other-AUV and per-obstacle blocks (see observation_labels()),
// without and with the two guidance elements.
constexpr int kOwnObservationSize = 13;
constexpr int kGuidanceSize = 2;
constexpr int kArenaEdgeSize = 3;
constexpr int kPerOtherAuv = 3;
constexpr int kPerObstacle = 3;
}  // namespace

float tanh_as_float(double x) {
  // y = 1 − 2/(e^{2|x|} + 1) is within 2^−50 of tanh|x| (exp within 1 ulp, three more
  // roundings), and std::tanh is within a few ulps (≤ 2^−51) of it: std::tanh(x) lies within
  // 2^−49 of ±y. The margin below is 32 times that. Rounding to float is monotonic, so when
  // both ends of y ± margin round to the same float, std::tanh(x) rounds to it too; otherwise
  // (rarely: a float rounding boundary is that close, or |x| is tiny and y has too few
  // significant bits) the library tanh decides.
  constexpr double kMargin = 0x1p-44;
  const double y = 1.0 - 2.0 / (std::exp(2.0 * std::abs(x)) + 1.0);
  const float lo = static_cast<float>(y - kMargin);
  if (lo == static_cast<float>(y + kMargin)) return x < 0.0 ? -lo : lo;
  return static_cast<float>(std::tanh(x));
}

TrackingEnv::TrackingEnv(Scenario scenario) : model_(std::move(scenario)) {
  const Scenario& s = model_.scenario;
  num_auvs_ = s.num_auvs();
  if (num_auvs_ < 1) throw std::invalid_argument("TrackingEnv: the scenario has no AUV");
  initial_guidance_direction_ = s.observation.guidance == GuidanceObservation::kOff         ? 0.0
                                : s.observation.guidance == GuidanceObservation::kClockwise ? -1.0
                                                                                            : 1.0;
  guidance_avoids_ = s.observation.guidance == GuidanceObservation::kReversingAvoiding;
  guidance_reverses_ =
      s.observation.guidance == GuidanceObservation::kReversing || guidance_avoids_;
  guidance_direction_ = initial_guidance_direction_;
  own_observation_size_ = kOwnObservationSize + (guidance_direction_ != 0.0 ? kGuidanceSize : 0) +
                          (s.observation.arena_edge ? kArenaEdgeSize : 0);
  observation_size_ = own_observation_size_ + kPerOtherAuv * (num_auvs_ - 1) +
                      kPerObstacle * static_cast<int>(s.obstacles.size());
  state_size_ = 4 + 4 * num_auvs_ + 1;
  formation_distance_ = s.formation_distance();
  yaw_rates_.assign(num_auvs_, 0.0);
  distance_.assign(num_auvs_, 0.0);
  pair_distance_.assign(num_auvs_ * (num_auvs_ - 1) / 2, 0.0);
  heading_.assign(num_auvs_, Vec2{});
  rewards_.assign(num_auvs_, 0.0);
  in_contact_.assign(num_auvs_, 0);
  formation_of_auv_.assign(num_auvs_, 0.0);
  reward_shares_.assign(num_auvs_, 0.0);
  collision_terms_.assign(num_auvs_, 0.0);
  reset(0);
}

std::vector<std::string> TrackingEnv::observation_labels() const {
  std::vector<std::string> labels = {
      "target_rel_x", "target_rel_y", "target_bearing_x", "target_bearing_y", "standoff_error",
      "target_vel_x", "target_vel_y", "heading_cos",      "heading_sin",      "own_vel_x",
      "own_vel_y",    "current_x",    "current_y"};
  if (guidance_direction_ != 0.0) {
    labels.push_back("guidance_x");
    labels.push_back("guidance_y");
  }
  if (model_.scenario.observation.arena_edge) {
    labels.push_back("edge_normal_x");
    labels.push_back("edge_normal_y");
    labels.push_back("edge_clearance");
  }
  for (int k = 1; k < num_auvs_; ++k) {
    labels.push_back(fmt::format("auv+{}_rel_x", k));
    labels.push_back(fmt::format("auv+{}_rel_y", k));
    labels.push_back(fmt::format("auv+{}_clearance", k));
  }
  for (std::size_t b = 0; b < model_.scenario.obstacles.size(); ++b) {
    labels.push_back(fmt::format("obstacle{}_rel_x", b));
    labels.push_back(fmt::format("obstacle{}_rel_y", b));
    labels.push_back(fmt::format("obstacle{}_clearance", b));
  }
  return labels;
}

void TrackingEnv::reset(std::uint64_t seed) {
  reset_world(model_, seed, world_);
  guidance_direction_ = initial_guidance_direction_;
  terminated_ = false;
  truncated_ = false;
  std::fill(rewards_.begin(), rewards_.end(), 0.0);
  std::fill(reward_shares_.begin(), reward_shares_.end(), 0.0);
  std::fill(collision_terms_.begin(), collision_terms_.end(), 0.0);
  terms_ = {};
  metrics_.reset(model_.scenario);
  compute_geometry();
}

void TrackingEnv::step(std::span<const float> yaw_rates_radps) {
  if (yaw_rates_radps.size() != static_cast<std::size_t>(num_auvs_)) {
    throw std::invalid_argument(fmt::format("TrackingEnv::step: expected {} actions, got {}",
                                            num_auvs_, yaw_rates_radps.size()));
  }
  for (int i = 0; i < num_auvs_; ++i) yaw_rates_[i] = yaw_rates_radps[i];
  step_clipped();
}

void TrackingEnv::step(std::span<const double> yaw_rates_radps) {
  if (yaw_rates_radps.size() != static_cast<std::size_t>(num_auvs_)) {
    throw std::invalid_argument(fmt::format("TrackingEnv::step: expected {} actions, got {}",
                                            num_auvs_, yaw_rates_radps.size()));
  }
  std::copy(yaw_rates_radps.begin(), yaw_rates_radps.end(), yaw_rates_.begin());
  step_clipped();
}

void TrackingEnv::step_clipped() {
  if (done()) {
    throw std::logic_error("TrackingEnv::step: the episode is over; call reset() first");
  }
  const AuvConfig& auv = model_.scenario.auv;
  for (int i = 0; i < num_auvs_; ++i) {
    if (!std::isfinite(yaw_rates_[i])) {
      throw std::invalid_argument(fmt::format(
          "TrackingEnv::step: action of agent {} is not finite ({})", i, yaw_rates_[i]));
    }
    yaw_rates_[i] = std::clamp(yaw_rates_[i], auv.yaw_rate_min_radps, auv.yaw_rate_max_radps);
  }
  step_world(model_, world_, yaw_rates_);
  if (guidance_reverses_) {
    guidance_direction_ = orbit_direction_at_edge(
        world_.auvs, world_.target.position_m, model_.scenario.arena_half_width_m,
        model_.scenario.reward.standoff_radius_m, kDefaultReverseDistanceM, guidance_direction_);
  }
  compute_geometry();
  compute_rewards();

  for (int i = 0; i < num_auvs_; ++i) in_contact_[i] = world_.contacts[i].any() ? 1 : 0;
  metrics_.record({distance_.data(), pair_distance_.data(), in_contact_.data()});

  bool collided = false;
  for (const AuvContacts& c : world_.contacts) collided = collided || c.any();
  terminated_ = world_.left_arena || (model_.scenario.terminate_on_collision && collided);
  truncated_ = !terminated_ && world_.decision_step >= model_.scenario.time.max_decisions;
}

void TrackingEnv::compute_geometry() {
  const Vec2 target = world_.target.position_m;
  int pair = 0;
  for (int i = 0; i < num_auvs_; ++i) {
    distance_[i] = norm(target - world_.auvs[i].position_m);
    const double heading = world_.auvs[i].heading_rad;
    heading_[i] = {std::cos(heading), std::sin(heading)};
    for (int j = i + 1; j < num_auvs_; ++j) {
      pair_distance_[pair++] = norm(world_.auvs[j].position_m - world_.auvs[i].position_m);
    }
  }
}

void TrackingEnv::compute_rewards() {
  const RewardConfig& r = model_.scenario.reward;
  const double r0 = r.standoff_radius_m;
  terms_ = {};
  std::vector<double>& formation_of = formation_of_auv_;
  std::fill(formation_of.begin(), formation_of.end(), 0.0);
  int pair = 0;
  for (int i = 0; i < num_auvs_; ++i) {
    for (int j = i + 1; j < num_auvs_; ++j) {
      // Eq. 14 as a penalty (NOTES §2): −e^{μ|d_ij − d0| − 1}.
      const double r4 =
          -std::exp(r.formation_mu * std::abs(pair_distance_[pair++] - formation_distance_) - 1.0);
      terms_.formation += r4;
      formation_of[i] += r4;
      formation_of[j] += r4;
    }
  }
  for (int i = 0; i < num_auvs_; ++i) {
    const double d = distance_[i];
    // Eq. 12 with a = +6 (NOTES §2): −a·d² + 2a·r0·d + c inside the circle, 0 outside.
    const double r2 = d < r0 ? -r.follow_a * d * d + 2.0 * r.follow_a * r0 * d + r.follow_c : 0.0;
    const AuvContacts& c = world_.contacts[i];
    const double r3 = (c.with_auv ? r.collision_auv : 0.0) +
                      (c.with_obstacle ? r.collision_obstacle : 0.0) +
                      (c.with_target ? r.collision_target : 0.0);  // Eq. 13
    terms_.approach -= d;                                          // Eq. 11
    terms_.follow += r2;
    terms_.collision += r3;
    // Agent i's share: its own terms and half of each pair it belongs to, so that the
    // shares add up to Eq. 15 exactly.
    reward_shares_[i] = -r.weight_approach * d + r.weight_follow * r2 + r.weight_collision * r3 +
                        0.5 * r.weight_formation * formation_of[i];
    collision_terms_[i] = r3;
  }
  if (r.mode == RewardMode::kIndividual) {
    std::copy(reward_shares_.begin(), reward_shares_.end(), rewards_.begin());
  } else {
    // Eq. 15: one team reward for every agent.
    const double team = r.weight_approach * terms_.approach + r.weight_follow * terms_.follow +
                        r.weight_collision * terms_.collision +
                        r.weight_formation * terms_.formation;
    std::fill(rewards_.begin(), rewards_.end(), team);
  }
}

void TrackingEnv::write_observations(float* out) const {
  const Scenario& s = model_.scenario;
  const double inv_scale = 1.0 / s.observation.position_scale_m;
  const double inv_speed = 1.0 / s.auv.speed_mps;
  const double r0 = s.reward.standoff_radius_m;
  const bool body = s.observation.frame == ObservationFrame::kBody;
  const VehicleState& target = world_.target;
  const std::ptrdiff_t stride = observation_size_;
  for (int i = 0; i < num_auvs_; ++i) {
    const VehicleState& me = world_.auvs[i];
    const double c = heading_[i].x;
    const double sn = heading_[i].y;
    // World vectors into the AUV's heading frame (rotation by −φ_i) when frame = body.
    auto frame = [&](Vec2 v) { return body ? rotate(v, c, -sn) : v; };
    float* o = out + i * stride;
    auto put = [&o](Vec2 v) {
      *o++ = static_cast<float>(v.x);
      *o++ = static_cast<float>(v.y);
    };
    const Vec2 to_target = frame(target.position_m - me.position_m);
    put(inv_scale * to_target);
    // Unit bearing: the steering quantity, order 1 at every range (at the standoff circle
    // the relative position is only r0/s = 0.1).
    put(distance_[i] > 1e-9 ? (1.0 / distance_[i]) * to_target : Vec2{1.0, 0.0});
    *o++ = tanh_as_float((distance_[i] - r0) / r0);
    put(inv_speed * frame(target.ground_velocity_mps));
    put({c, sn});
    put(inv_speed * frame(me.ground_velocity_mps));
    put(inv_speed * frame(me.current_mps));
    if (guidance_direction_ != 0.0) {
      Vec2 d = lyapunov_guidance_field(me.position_m - target.position_m, r0, guidance_direction_);
      if (guidance_avoids_) {
        bend_around_obstacles_and_edges(SurfaceAvoidance{}, s.obstacles, s.auv.safety_radius_m,
                                        s.arena_half_width_m, me.position_m, guidance_direction_,
                                        d);
        repel_from_auvs(world_.auvs, i, 2.0 * s.auv.safety_radius_m, kAuvRepulsionDistanceM,
                        kAuvRepulsionGain, d);
      }
      put(frame(d));
    }
    if (s.observation.arena_edge) {
      // The nearest edge of the square |x|, |y| <= H: the larger coordinate's.
      const Vec2 q = me.position_m;
      const bool x_edge = std::abs(q.x) >= std::abs(q.y);
      const double clearance = s.arena_half_width_m - (x_edge ? std::abs(q.x) : std::abs(q.y));
      const Vec2 normal =
          x_edge ? Vec2{q.x < 0.0 ? -1.0 : 1.0, 0.0} : Vec2{0.0, q.y < 0.0 ? -1.0 : 1.0};
      put(frame(normal));
      *o++ = tanh_as_float(clearance / r0);
    }
    for (int k = 1; k < num_auvs_; ++k) {
      const int j = (i + k) % num_auvs_;
      const Vec2 rel = world_.auvs[j].position_m - me.position_m;
      put(inv_scale * frame(rel));
      // Clearance squashed on the standoff scale: resolves the 0.1 m contact distance that
      // position_scale alone would flatten to 0.005. It is symmetric (|q_j − q_i| is computed
      // from the negated difference, the same number), so for j < i it is copied from AUV j's
      // block, where i is the (i − j)-th next AUV.
      if (j < i) {
        *o++ = out[j * stride + own_observation_size_ + kPerOtherAuv * (i - j - 1) + 2];
      } else {
        *o++ = tanh_as_float((norm(rel) - 2.0 * s.auv.safety_radius_m) / r0);
      }
    }
    for (const Obstacle& b : s.obstacles) {
      const Vec2 rel = b.centre_m - me.position_m;
      put(inv_scale * frame(rel));
      *o++ = tanh_as_float((norm(rel) - b.radius_m - s.auv.safety_radius_m) / r0);
    }
  }
}

void TrackingEnv::write_state(float* out) const {
  const Scenario& s = model_.scenario;
  const double inv_scale = 1.0 / s.observation.position_scale_m;
  const double inv_speed = 1.0 / s.auv.speed_mps;
  float* o = out;
  auto put = [&o](Vec2 v) {
    *o++ = static_cast<float>(v.x);
    *o++ = static_cast<float>(v.y);
  };
  put(inv_scale * world_.target.position_m);
  put(inv_speed * world_.target.ground_velocity_mps);
  for (int i = 0; i < num_auvs_; ++i) {
    put(inv_scale * world_.auvs[i].position_m);
    put(heading_[i]);
  }
  *o++ = static_cast<float>(static_cast<double>(world_.decision_step) / s.time.max_decisions);
}

}  // namespace auvtrack
