// Checkpoint files: torch archives written atomically (temporary file + rename), with a
// header that ties them to one scenario and one network shape so that a mismatched or
// damaged file is refused with a clear message instead of crashing.
//
// Integrity: LibTorch writes a zip archive whose every entry carries a CRC-32, but its reader
// never checks them. load_archive and read_checkpoint_header verify the container and the
// CRC-32 of every stored entry, i.e. all tensors and values (zip_integrity.h), before LibTorch
// parses a byte, so a damaged file is refused naming it. Files of any auvtrack version carry
// these CRCs: intact older files are still accepted, without a format change.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace auvtrack::rl {

inline constexpr std::int64_t kCheckpointFormatVersion = 1;

// A run file (checkpoint.pt, policy.pt, metrics.csv, config.toml) could not be written;
// what() names the file and the cause ("No space left on device"). The file's previous
// version is intact and no temporary file is left.
class RunFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CheckpointHeader {
  std::string kind;           // "training" (everything) or "policy" (the actor only)
  std::string algorithm;      // "masac", "maddpg", "mappo"
  std::string scenario_toml;  // the full resolved scenario
  std::int64_t num_agents = 0;
  std::int64_t observation_size = 0;
  std::int64_t action_size = 1;  // per agent (2 with commanded surge); older files: 1
  std::vector<std::int64_t> hidden_sizes;
  bool shared_actor = false;
  bool actor_agent_index = true;      // files written before this key existed had the index
  std::string critic_view = "joint";  // training checkpoints; older files: "joint"
  // Training checkpoints: the run's config.toml less the keys a resume may change
  // (checkpoint_dependencies, rl/run_files.h); "" in older files, which are not checked for it.
  std::string run_toml = {};
};

void write_header(torch::serialize::OutputArchive& archive, const CheckpointHeader& header);
// The header of a loaded archive. Throws std::runtime_error naming `path` when a key is missing
// or of another type ("not an auvtrack checkpoint") or the format version is unsupported.
CheckpointHeader read_header(torch::serialize::InputArchive& archive,
                             const std::filesystem::path& path);
// Reads the header and checks it against `expected`; throws std::runtime_error saying what
// differs (scenario, algorithm, shape, the keys of run_toml that differ) and naming `path`.
void check_header(torch::serialize::InputArchive& archive, const CheckpointHeader& expected,
                  const std::filesystem::path& path);

// The header of the checkpoint or policy file at `path`, or of a file's bytes (`name` stands
// for the file in messages). For any input, a header or a std::runtime_error naming the file
// and what is wrong: the zip container and its CRC-32s are verified before LibTorch reads it.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& path);
CheckpointHeader read_checkpoint_header(std::span<const std::uint8_t> bytes,
                                        const std::string& name);

// Writes through a temporary file beside `path`, flushed to disk, then renamed over it.
// Throws RunFileError naming `path` and the cause; `path` keeps its previous content.
void save_archive_atomically(torch::serialize::OutputArchive& archive,
                             const std::filesystem::path& path);
// Writes `contents` the same way (config.toml, metrics.csv's header).
void write_run_file(const std::filesystem::path& path, const std::string& contents);
// Throws std::runtime_error("checkpoint 'path' does not exist" / "... is corrupt or truncated:
// <what>"), the CRC-32s verified first.
void load_archive(torch::serialize::InputArchive& archive, const std::filesystem::path& path);

// The tensor stored under `key`, read into a fresh tensor: InputArchive::read into a defined
// tensor keeps that tensor's dtype and reinterprets the stored bytes (a double read into an
// int64 tensor comes back as its bit pattern). read_tensor throws (LibTorch's c10::Error) when
// the key is missing; try_read_tensor returns nothing.
torch::Tensor read_tensor(torch::serialize::InputArchive& archive, const std::string& key);
std::optional<torch::Tensor> try_read_tensor(torch::serialize::InputArchive& archive,
                                             const std::string& key);

}  // namespace auvtrack::rl
