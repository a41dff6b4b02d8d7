#include "control/policy.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "control/lgvf.h"

namespace auvtrack {

void StraightPolicy::act(const TrackingEnv&, std::span<double> yaw_rates_radps) {
  std::fill(yaw_rates_radps.begin(), yaw_rates_radps.end(), 0.0);
}

void RandomPolicy::reset(const TrackingEnv&, std::uint64_t seed) {
  rng_.reseed(derive_seed(seed, 0x706f6c696379ULL));  // apart from the world's stream
}

void RandomPolicy::act(const TrackingEnv& env, std::span<double> yaw_rates_radps) {
  for (double& w : yaw_rates_radps) w = rng_.uniform(env.action_low(), env.action_high());
}

const std::vector<std::string>& builtin_policy_names() {
  static const std::vector<std::string> names = {"straight", "random", "lgvf", "lgvf-current"};
  return names;
}

std::unique_ptr<Policy> make_builtin_policy(const std::string& name, const Scenario& scenario) {
  if (name == "straight") return std::make_unique<StraightPolicy>();
  if (name == "random") return std::make_unique<RandomPolicy>();
  if (name == "lgvf") return std::make_unique<LgvfPolicy>(scenario);
  if (name == "lgvf-current") {
    return std::make_unique<LgvfPolicy>(scenario, LgvfGains{.current_aware = true});
  }
  throw std::invalid_argument(fmt::format("unknown policy '{}' (choose one of: {})", name,
                                          fmt::join(builtin_policy_names(), ", ")));
}

}  // namespace auvtrack
