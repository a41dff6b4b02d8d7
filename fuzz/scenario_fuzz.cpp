// libFuzzer target: parse_scenario on arbitrary text. A ConfigError is the documented answer to
// a bad file; a crash, a sanitizer report, any other exception or a hang is a finding. An
// accepted scenario must also survive the writer's round trip exactly (scenario_loader.h:
// parse_scenario(scenario_to_toml(s)) == s).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "config/scenario_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string written;
  try {
    written = auvtrack::scenario_to_toml(auvtrack::parse_scenario(text, "fuzz.toml"));
  } catch (const auvtrack::ConfigError&) {
    return 0;
  }
  // A scenario the loader accepted reads back from its own output to the same text.
  if (auvtrack::scenario_to_toml(auvtrack::parse_scenario(written, "written.toml")) != written) {
    std::abort();
  }
  return 0;
}
