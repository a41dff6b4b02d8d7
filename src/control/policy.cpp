#include "control/policy.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "control/lgvf.h"
#include "control/mpc.h"
#include "control/pursuit.h"

namespace auvtrack {

void Policy::act_surge(const TrackingEnv& env, std::span<double> surge_mps) {
  std::fill(surge_mps.begin(), surge_mps.end(), env.scenario().auv.speed_mps);
}

std::span<const double> PolicyActions::operator()(Policy& policy, const TrackingEnv& env) {
  const auto n = static_cast<std::size_t>(env.num_agents());
  yaw_rates_.resize(n);
  policy.act(env, yaw_rates_);
  if (env.action_size() == 1) return yaw_rates_;
  surge_.resize(n);
  policy.act_surge(env, surge_);
  actions_.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    actions_[2 * i] = yaw_rates_[i];
    actions_[2 * i + 1] = surge_[i];
  }
  return actions_;
}

void StraightPolicy::act(const TrackingEnv&, std::span<double> yaw_rates_radps) {
  std::fill(yaw_rates_radps.begin(), yaw_rates_radps.end(), 0.0);
}

void RandomPolicy::reset(const TrackingEnv&, std::uint64_t seed) {
  rng_.reseed(derive_seed(seed, 0x706f6c696379ULL));  // apart from the world's stream
}

void RandomPolicy::act(const TrackingEnv& env, std::span<double> yaw_rates_radps) {
  for (double& w : yaw_rates_radps) w = rng_.uniform(env.action_low(), env.action_high());
}

void RandomPolicy::act_surge(const TrackingEnv& env, std::span<double> surge_mps) {
  for (double& u : surge_mps) u = rng_.uniform(env.action_low(1), env.action_high(1));
}

namespace {

template <class P>
std::unique_ptr<Policy> make(const Scenario&) {
  return std::make_unique<P>();
}
std::unique_ptr<Policy> make_lgvf(const Scenario& s) { return std::make_unique<LgvfPolicy>(s); }
std::unique_ptr<Policy> make_lgvf_current(const Scenario& s) {
  return std::make_unique<LgvfPolicy>(s, LgvfGains{.current_aware = true});
}
std::unique_ptr<Policy> make_mpc(const Scenario& s) {
  return std::make_unique<MpcPolicy>(s, PlannerKnowledge::kMeasured);
}
std::unique_ptr<Policy> make_mpc_oracle(const Scenario& s) {
  return std::make_unique<MpcPolicy>(s, PlannerKnowledge::kOracle);
}

// One row per policy; the baselines in the order of the reports' columns.
constexpr PolicySpec kPolicies[] = {
    {"straight",
     "omega = 0: every AUV keeps its initial heading (the floor of the suite's normalised "
     "success)",
     true, &make<StraightPolicy>},
    {"random", "omega uniform in [omega_min, omega_max] at every decision", false,
     &make<RandomPolicy>},
    {"lgvf",
     "Lyapunov guidance vector field around the target, with spacing, avoidance and arena-edge "
     "reversal (control/lgvf.h)",
     true, &make_lgvf},
    {"lgvf-current", "lgvf, its heading corrected for the current measured at each AUV", true,
     &make_lgvf_current},
    {"mpc",
     "receding-horizon sampling planner of the team's yaw rates on what a team measures: own "
     "kinematics, the current at each AUV, the target estimate; the [mpc] table (control/mpc.h)",
     true, &make_mpc},
    {"mpc-oracle",
     "the mpc planner given the truth (the world itself as its model: the whole current field, "
     "the target's true motion): what is achievable on a task",
     true, &make_mpc_oracle},
    {"pursuit", "every AUV turns at once toward the nearest point of the standoff circle", false,
     &make<PursuitPolicy>},
};

std::vector<std::string> names_where(bool baselines_only) {
  std::vector<std::string> names;
  for (const PolicySpec& p : kPolicies) {
    if (!baselines_only || p.baseline) names.emplace_back(p.name);
  }
  return names;
}

}  // namespace

std::span<const PolicySpec> builtin_policies() { return kPolicies; }

const std::vector<std::string>& builtin_policy_names() {
  static const std::vector<std::string> names = names_where(false);
  return names;
}

const std::vector<std::string>& classical_baseline_names() {
  static const std::vector<std::string> names = names_where(true);
  return names;
}

std::string builtin_policy_help() {
  std::string help;
  for (const PolicySpec& p : kPolicies) {
    help += fmt::format("{}{}: {}", help.empty() ? "" : "; ", p.name, p.help);
  }
  return help;
}

std::unique_ptr<Policy> make_builtin_policy(const std::string& name, const Scenario& scenario) {
  for (const PolicySpec& p : kPolicies) {
    if (p.name == name) return p.make(scenario);
  }
  throw std::invalid_argument(fmt::format("unknown policy '{}' (choose one of: {})", name,
                                          fmt::join(builtin_policy_names(), ", ")));
}

}  // namespace auvtrack
