// fuzz_make_checkpoint_corpus DIR: writes checkpoint_header_fuzz's seeds into
// DIR/checkpoint_header_fuzz/: header-only checkpoints of both kinds, as raw archive bytes and as
// entry lines (checkpoint_fuzz_header.h).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "checkpoint_fuzz_header.h"
#include "seed_files.h"

namespace fs = std::filesystem;

namespace {

using auvtrack::fuzz::write_seed;

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_checkpoint_corpus DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  using namespace auvtrack;
  for (const std::string_view kind : {"training", "policy"}) {
    const rl::CheckpointHeader h = fuzz::expected_checkpoint_header(kind);
    torch::serialize::OutputArchive archive;
    rl::write_header(archive, h);
    std::ostringstream bytes;
    archive.save_to(bytes);
    write_seed(out / "checkpoint_header_fuzz", std::string(kind) + "-raw.bin",
               std::string(1, fuzz::kRawCheckpointInput) + bytes.str());

    std::string escaped;
    for (const char c : h.scenario_toml)
      escaped += c == '\n' ? std::string("\\n") : std::string(1, c);
    const std::string lines = fmt::format(
        "format_version=i:{}\nkind=s:{}\nalgorithm=s:{}\nscenario_toml=s:{}\nnum_agents=i:{}\n"
        "observation_size=i:{}\nhidden_sizes=l:{}\nshared_actor=b:{}\nactor_agent_index=b:{}\n"
        "critic_view=s:{}\n",
        rl::kCheckpointFormatVersion, h.kind, h.algorithm, escaped, h.num_agents,
        h.observation_size, fmt::join(h.hidden_sizes, ","), h.shared_actor ? 1 : 0,
        h.actor_agent_index ? 1 : 0, h.critic_view);
    write_seed(out / "checkpoint_header_fuzz", std::string(kind) + "-entries.txt",
               std::string(1, fuzz::kStructuredCheckpointInput) + lines);
  }
  return 0;
}
