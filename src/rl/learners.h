// The learners' factories: one line per learner of config/learners.h (kLearners), the only
// place the training loop learns which class implements which algorithm.
#pragma once

#include <cstdint>
#include <memory>

#include "config/train_config.h"
#include "rl/agent.h"

namespace auvtrack::rl {

// What every learner is built from.
struct AgentShape {
  int num_agents = 0;
  int observation_size = 0;
  int state_size = 0;  // the centralised value's input (on-policy learners)
  int reward_heads = 1;
  std::uint64_t seed = 0;
  int action_size = 1;  // per agent: 1 (the yaw rate), 2 with commanded surge
};

// The agent of config.algorithm; std::invalid_argument when it is of the other family.
std::unique_ptr<OffPolicyAgent> make_off_policy_agent(const TrainConfig& config,
                                                      const AgentShape& shape);
std::unique_ptr<OnPolicyAgent> make_on_policy_agent(const TrainConfig& config,
                                                    const AgentShape& shape);

// Whether every kLearners row has a factory of its family (tests/rl checks it).
bool every_learner_has_a_factory();

}  // namespace auvtrack::rl
