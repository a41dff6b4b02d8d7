// The checkpoint header that checkpoint_header_fuzz checks its inputs against, and the text form
// of a header that its structured inputs use; make_corpus writes seeds that match it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "config/scenario_loader.h"
#include "rl/checkpoint.h"

namespace auvtrack::fuzz {

// A plausible header (the paper scenario, three shared-actor agents); its exact values only
// decide which of check_header's comparisons an input gets past.
inline rl::CheckpointHeader expected_checkpoint_header(std::string_view kind) {
  static const std::string scenario_toml = scenario_to_toml(load_scenario("paper"));
  rl::CheckpointHeader h;
  h.kind = std::string(kind);
  h.algorithm = "masac";
  h.scenario_toml = scenario_toml;
  h.num_agents = 3;
  h.observation_size = 20;
  h.hidden_sizes = {64, 64};
  h.shared_actor = true;
  h.actor_agent_index = true;
  h.critic_view = "joint";
  return h;
}

// First byte of an input: the rest is a file's raw bytes, or header entries as text lines
// "key=T:value" written into a fresh archive under "header/key", T one of
//   i (int64), b (bool: 0/1), d (double), s (string; "\n" inside written as "\\n"),
//   l (int64 list "1,2,3"), t (a float tensor of that many elements).
inline constexpr char kRawCheckpointInput = 'R';
inline constexpr char kStructuredCheckpointInput = 'S';

}  // namespace auvtrack::fuzz
