// libFuzzer target: every input is read both as a train file (parse_train_config) and as a run
// file (parse_run_config), the two parsers of train_config_loader.h. ConfigError is their
// documented answer to a bad file; anything else (a crash, a sanitizer report, another exception
// type, a hang) is a finding. Accepted files must survive the writers' round trip exactly.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "config/train_config_loader.h"

namespace {

void fuzz_train_file(std::string_view text) {
  std::string written;
  try {
    written = auvtrack::train_config_to_toml(auvtrack::parse_train_config(text, "fuzz.toml"));
  } catch (const auvtrack::ConfigError&) {
    return;
  }
  if (auvtrack::train_config_to_toml(auvtrack::parse_train_config(written, "written.toml")) !=
      written) {
    std::abort();
  }
}

void fuzz_run_file(std::string_view text) {
  std::string written;
  try {
    written = auvtrack::run_config_to_toml(auvtrack::parse_run_config(text, "config.toml"));
  } catch (const auvtrack::ConfigError&) {
    return;
  }
  if (auvtrack::run_config_to_toml(auvtrack::parse_run_config(written, "written.toml")) !=
      written) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz_train_file(text);
  fuzz_run_file(text);
  return 0;
}
