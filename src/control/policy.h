// Built-in (non-learned) policies: they see the environment and choose every AUV's yaw rate.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "env/tracking_env.h"

namespace auvtrack {

class Policy {
 public:
  virtual ~Policy() = default;
  // Called after every env.reset(seed) with that seed.
  virtual void reset(const TrackingEnv& env, std::uint64_t seed) = 0;
  // Writes one yaw rate [rad/s] per AUV.
  virtual void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) = 0;
  // With auv.surge = "commanded", called after act() for the same decision: writes one surge
  // speed [m/s] per AUV. By default every AUV is asked for auv.speed_mps, the speed the
  // built-in controllers and planners steer for.
  virtual void act_surge(const TrackingEnv& env, std::span<double> surge_mps);
  // Named figures of what the policy did since it was made (a planner's choices, control/mpc.h),
  // for evaluation reports; none by default.
  virtual std::vector<std::pair<std::string, double>> diagnostics() const { return {}; }
};

// ω = 0: every AUV keeps its initial heading.
class StraightPolicy final : public Policy {
 public:
  void reset(const TrackingEnv&, std::uint64_t) override {}
  void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) override;
};

// The whole action of one decision in TrackingEnv::step's layout: the policy's yaw rates and,
// with commanded surge, its surge speeds, agent by agent.
class PolicyActions {
 public:
  std::span<const double> operator()(Policy& policy, const TrackingEnv& env);

 private:
  std::vector<double> yaw_rates_, surge_, actions_;
};

// ω uniform in [ω_min, ω_max] at every decision (and with commanded surge, u uniform in
// [surge_min, surge_max]), from its own stream of the seed.
class RandomPolicy final : public Policy {
 public:
  void reset(const TrackingEnv& env, std::uint64_t seed) override;
  void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) override;
  void act_surge(const TrackingEnv& env, std::span<double> surge_mps) override;

 private:
  Rng rng_;
};

// The built-in policies, each declared once (control/policy.cpp: kPolicies): its name, a
// one-line help, whether experiments evaluate it beside the learners, and its factory. The
// CLI's --policy choices and help, the experiments' baseline lists and
// docs/reference/registry.md derive from it. A policy is one file in control/ and one row of
// kPolicies (docs/development.md#adding-a-learner-a-policy-or-a-task).
struct PolicySpec {
  std::string_view name;
  std::string_view help;
  // A classical controller that reproduce, suite and sweep evaluate beside the learners.
  bool baseline = false;
  std::unique_ptr<Policy> (*make)(const Scenario& scenario) = nullptr;
};
std::span<const PolicySpec> builtin_policies();

// Names accepted by make_builtin_policy, in kPolicies order.
const std::vector<std::string>& builtin_policy_names();
// The baselines (PolicySpec::baseline), in kPolicies order.
const std::vector<std::string>& classical_baseline_names();
// "name: help" per policy, for --policy's help.
std::string builtin_policy_help();
// Throws std::invalid_argument naming the allowed policies for an unknown name.
std::unique_ptr<Policy> make_builtin_policy(const std::string& name, const Scenario& scenario);

}  // namespace auvtrack
