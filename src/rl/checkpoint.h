// Checkpoint files: torch archives written atomically (temporary file + rename), with a
// header that ties them to one scenario and one network shape so that a mismatched or
// damaged file is refused with a clear message instead of crashing.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <vector>

namespace auvtrack::rl {

inline constexpr std::int64_t kCheckpointFormatVersion = 1;

struct CheckpointHeader {
  std::string kind;           // "training" (everything) or "policy" (the actor only)
  std::string algorithm;      // "masac", "maddpg", "mappo"
  std::string scenario_toml;  // the full resolved scenario
  std::int64_t num_agents = 0;
  std::int64_t observation_size = 0;
  std::vector<std::int64_t> hidden_sizes;
  bool shared_actor = false;
  bool actor_agent_index = true;      // files written before this key existed had the index
  std::string critic_view = "joint";  // training checkpoints; older files: "joint"
};

void write_header(torch::serialize::OutputArchive& archive, const CheckpointHeader& header);
// Reads the header and checks it against `expected`; throws std::runtime_error saying what
// differs (scenario, algorithm, shape) and naming `path`.
void check_header(torch::serialize::InputArchive& archive, const CheckpointHeader& expected,
                  const std::filesystem::path& path);

void save_archive_atomically(torch::serialize::OutputArchive& archive,
                             const std::filesystem::path& path);
// Throws std::runtime_error("checkpoint 'path' is missing/corrupt or truncated: ...").
void load_archive(torch::serialize::InputArchive& archive, const std::filesystem::path& path);

}  // namespace auvtrack::rl
