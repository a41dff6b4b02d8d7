#include "env/tracking_env.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "env/guidance_field.h"
#include "sim/instance_feasibility.h"

namespace auvtrack {

TrackingEnv::TrackingEnv(Scenario scenario, InstanceSplit split)
    : source_(std::move(scenario)),
      split_(split),
      model_(draw_checked_instance(source_, split, 0).scenario),
      observation_layout_(model_.scenario) {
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
  state_size_ = 4 + 4 * num_auvs_ + 1;
  formation_distance_ = s.formation_distance();
  action_size_ = s.auv.action_size();
  yaw_rates_.assign(num_auvs_, 0.0);
  surge_.assign(num_auvs_, s.auv.speed_mps);
  distance_.assign(num_auvs_, 0.0);
  estimated_distance_.assign(num_auvs_, 0.0);
  if (s.sensing.mode != SensingMode::kPerfect) sensing_.emplace(s);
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
  return observation_layout_.labels();
}

void TrackingEnv::load_instance(Scenario instance) {
  ObservationLayout layout(instance);
  if (instance.auv.action_size() != action_size_) {
    throw std::invalid_argument(fmt::format(
        "TrackingEnv: an instance of '{}' takes {} numbers per action, the first took {} "
        "(auv.surge must not vary between instances)",
        source_.name, instance.auv.action_size(), action_size_));
  }
  if (instance.num_auvs() != num_auvs_ || layout.size() != observation_layout_.size()) {
    throw std::invalid_argument(fmt::format(
        "TrackingEnv: an instance of '{}' has {} AUVs and {} observation elements, the first had "
        "{} and {} (set observation.nearest_obstacles when the number of obstacles varies)",
        source_.name, instance.num_auvs(), layout.size(), num_auvs_, observation_layout_.size()));
  }
  model_ = WorldModel(std::move(instance));
  observation_layout_ = std::move(layout);
  formation_distance_ = model_.scenario.formation_distance();
  if (sensing_) sensing_.emplace(model_.scenario);
}

void TrackingEnv::reset(std::uint64_t seed) {
  if (is_distribution(source_)) {
    InstanceDraw draw = draw_checked_instance(source_, split_, seed);
    instance_attempts_ = draw.attempts;
    load_instance(std::move(draw.scenario));
  }
  reset_world(model_, seed, world_);
  std::fill(surge_.begin(), surge_.end(), model_.scenario.auv.speed_mps);
  guidance_direction_ = initial_guidance_direction_;
  terminated_ = false;
  truncated_ = false;
  std::fill(rewards_.begin(), rewards_.end(), 0.0);
  std::fill(reward_shares_.begin(), reward_shares_.end(), 0.0);
  std::fill(collision_terms_.begin(), collision_terms_.end(), 0.0);
  terms_ = {};
  metrics_.reset(model_.scenario);
  update_estimate(true, seed);
  compute_geometry();
}

void TrackingEnv::update_estimate(bool reset, std::uint64_t seed) {
  if (!sensing_) {
    target_estimate_.position_m = world_.target.position_m;
    target_estimate_.velocity_mps = world_.target.ground_velocity_mps;
    return;
  }
  if (reset) {
    sensing_->reset(seed, world_);
  } else {
    sensing_->update(world_);
  }
  target_estimate_ = sensing_->estimate();
}

template <class T>
void TrackingEnv::step_actions(std::span<const T> actions) {
  const std::size_t expected = static_cast<std::size_t>(num_auvs_) * action_size_;
  if (actions.size() != expected) {
    throw std::invalid_argument(
        action_size_ == 1
            ? fmt::format("TrackingEnv::step: expected {} actions, got {}", num_auvs_,
                          actions.size())
            : fmt::format("TrackingEnv::step: expected {} actions ({} agents x [yaw rate, surge "
                          "speed]), got {}",
                          expected, num_auvs_, actions.size()));
  }
  for (int i = 0; i < num_auvs_; ++i) {
    yaw_rates_[i] = actions[static_cast<std::size_t>(i) * action_size_];
    if (action_size_ == 2) surge_[i] = actions[static_cast<std::size_t>(i) * 2 + 1];
  }
  step_clipped();
}

void TrackingEnv::step(std::span<const float> actions) { step_actions(actions); }

void TrackingEnv::step(std::span<const double> actions) { step_actions(actions); }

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
    if (action_size_ == 2) {
      if (!std::isfinite(surge_[i])) {
        throw std::invalid_argument(fmt::format(
            "TrackingEnv::step: surge speed of agent {} is not finite ({})", i, surge_[i]));
      }
      surge_[i] = std::clamp(surge_[i], auv.surge_min_mps, auv.surge_max_mps);
    }
  }
  step_world(model_, world_, yaw_rates_,
             action_size_ == 2 ? std::span<const double>(surge_) : std::span<const double>());
  update_estimate(false, 0);
  if (guidance_reverses_) {
    guidance_direction_ = orbit_direction_at_edge(
        world_.auvs, target_estimate_.position_m, model_.scenario.arena_half_width_m,
        model_.scenario.reward.standoff_radius_m, kDefaultReverseDistanceM, guidance_direction_);
  }
  compute_geometry();
  compute_rewards();

  for (int i = 0; i < num_auvs_; ++i) in_contact_[i] = world_.contacts[i].any() ? 1 : 0;
  metrics_.record({distance_.data(), pair_distance_.data(), in_contact_.data(),
                   norm_squared(target_estimate_.position_m - world_.target.position_m)});

  bool collided = false;
  for (const AuvContacts& c : world_.contacts) collided = collided || c.any();
  terminated_ = world_.left_arena || (model_.scenario.terminate_on_collision && collided);
  truncated_ = !terminated_ && world_.decision_step >= model_.scenario.time.max_decisions;
}

void TrackingEnv::compute_geometry() {
  const double bias = model_.scenario.auv.heading_bias_rad;
  if (bias != 0.0) {
    sensed_world_ = world_;
    for (VehicleState& auv : sensed_world_.auvs)
      auv.heading_rad = wrap_angle(auv.heading_rad + bias);
  }
  const Vec2 target = world_.target.position_m;
  int pair = 0;
  for (int i = 0; i < num_auvs_; ++i) {
    distance_[i] = norm(target - world_.auvs[i].position_m);
    estimated_distance_[i] =
        sensing_ ? norm(target_estimate_.position_m - world_.auvs[i].position_m) : distance_[i];
    const double heading = world_.auvs[i].heading_rad + bias;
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
      // Eq. 14 as a penalty (docs/model.md#reward-signs): −e^{μ|d_ij − d0| − 1}.
      const double r4 =
          -std::exp(r.formation_mu * std::abs(pair_distance_[pair++] - formation_distance_) - 1.0);
      terms_.formation += r4;
      formation_of[i] += r4;
      formation_of[j] += r4;
    }
  }
  for (int i = 0; i < num_auvs_; ++i) {
    const double d = distance_[i];
    // Eq. 12 with a = +6 (docs/model.md#reward-signs): −a·d² + 2a·r0·d + c inside the circle, 0
    // outside.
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
  observation_layout_.write({model_.scenario, world_, model_.current.grid(), target_estimate_,
                             estimated_distance_, heading_, guidance_direction_, guidance_avoids_},
                            out);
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
