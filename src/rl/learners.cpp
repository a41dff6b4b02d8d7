#include "rl/learners.h"

#include <fmt/format.h>

#include <stdexcept>

#include "rl/maddpg.h"
#include "rl/mappo.h"
#include "rl/masac.h"
#include "rl/matd3.h"

namespace auvtrack::rl {
namespace {

template <class A>
std::unique_ptr<OffPolicyAgent> off_policy(const TrainConfig& c, const AgentShape& s) {
  return std::make_unique<A>(c, s.num_agents, s.observation_size, s.reward_heads, s.seed,
                             s.action_size);
}

template <class A>
std::unique_ptr<OnPolicyAgent> on_policy(const TrainConfig& c, const AgentShape& s) {
  return std::make_unique<A>(c, s.num_agents, s.observation_size, s.state_size, s.reward_heads,
                             s.seed, s.action_size);
}

struct LearnerFactory {
  Algorithm algorithm;
  std::unique_ptr<OffPolicyAgent> (*off)(const TrainConfig&, const AgentShape&) = nullptr;
  std::unique_ptr<OnPolicyAgent> (*on)(const TrainConfig&, const AgentShape&) = nullptr;
};

// One line per learner.
constexpr LearnerFactory kFactories[] = {
    {Algorithm::kMasac, &off_policy<Masac>, nullptr},
    {Algorithm::kMaddpg, &off_policy<Maddpg>, nullptr},
    {Algorithm::kMatd3, &off_policy<Matd3>, nullptr},
    {Algorithm::kMappo, nullptr, &on_policy<Mappo>},
};

const LearnerFactory* factory_of(Algorithm algorithm) {
  for (const LearnerFactory& f : kFactories) {
    if (f.algorithm == algorithm) return &f;
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<OffPolicyAgent> make_off_policy_agent(const TrainConfig& config,
                                                      const AgentShape& shape) {
  const LearnerFactory* f = factory_of(config.algorithm);
  if (f == nullptr || f->off == nullptr) {
    throw std::invalid_argument(
        fmt::format("algorithm '{}' is not off-policy", algorithm_name(config.algorithm)));
  }
  return f->off(config, shape);
}

std::unique_ptr<OnPolicyAgent> make_on_policy_agent(const TrainConfig& config,
                                                    const AgentShape& shape) {
  const LearnerFactory* f = factory_of(config.algorithm);
  if (f == nullptr || f->on == nullptr) {
    throw std::invalid_argument(
        fmt::format("algorithm '{}' is not on-policy", algorithm_name(config.algorithm)));
  }
  return f->on(config, shape);
}

bool every_learner_has_a_factory() {
  for (const LearnerSpec& spec : kLearners) {
    const LearnerFactory* f = factory_of(spec.algorithm);
    if (f == nullptr) return false;
    const bool off = spec.family == LearnerFamily::kOffPolicy;
    if ((off && f->off == nullptr) || (!off && f->on == nullptr)) return false;
  }
  return true;
}

}  // namespace auvtrack::rl
