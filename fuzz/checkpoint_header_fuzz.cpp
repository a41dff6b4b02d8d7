// libFuzzer target: reading a checkpoint's header, as every loader does it: load_archive on a
// file, then check_header against the run's expected header (rl/checkpoint.h), both for a
// "training" and for a "policy" header. Inputs are either a file's raw bytes (torch's zip and
// pickle readers behind load_archive) or header entries of arbitrary names, types and values
// written into a valid archive (check_header's own reading of each key); see
// checkpoint_fuzz_header.h. std::runtime_error is the documented answer to a missing, damaged or
// mismatched file; a crash, a sanitizer report, any other exception type (c10::Error included)
// or a hang is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "checkpoint_fuzz_header.h"
#include "fuzz_support.h"

namespace {

using auvtrack::fuzz::expected_checkpoint_header;

std::int64_t to_int(std::string_view s) {
  std::int64_t v = 0;
  bool negative = false;
  for (const char c : s) {
    if (c == '-') {
      negative = !negative;
    } else if (c >= '0' && c <= '9') {
      v = static_cast<std::int64_t>(static_cast<std::uint64_t>(v) * 10u +
                                    static_cast<std::uint64_t>(c - '0'));
    }
  }
  return negative ? static_cast<std::int64_t>(0u - static_cast<std::uint64_t>(v)) : v;
}

c10::IValue entry_value(char type, std::string_view text) {
  switch (type) {
    case 'i':
      return c10::IValue(to_int(text));
    case 'b':
      return c10::IValue(text == "1");
    case 'd':
      return c10::IValue(std::strtod(std::string(text).c_str(), nullptr));
    case 'l': {
      std::vector<std::int64_t> list;
      std::size_t start = 0;
      while (start <= text.size() && list.size() < 16) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        list.push_back(to_int(text.substr(start, comma - start)));
        start = comma + 1;
      }
      return c10::IValue(list);
    }
    case 't':
      return c10::IValue(torch::zeros({to_int(text) & 63}));
    default: {
      std::string s;
      for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '\\' && i + 1 < text.size() && text[i + 1] == 'n') {
          s.push_back('\n');
          ++i;
        } else {
          s.push_back(text[i]);
        }
      }
      return c10::IValue(s);
    }
  }
}

// Writes the "key=T:value" lines as an archive to `path`.
void write_structured(std::string_view text, const std::filesystem::path& path) {
  torch::serialize::OutputArchive archive;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos || eq == 0 || line.size() < eq + 3 || line[eq + 2] != ':') {
      continue;
    }
    archive.write("header/" + std::string(line.substr(0, eq)),
                  entry_value(line[eq + 1], line.substr(eq + 3)));
  }
  archive.save_to(path.string());
}

void read_header(const std::filesystem::path& path, std::string_view kind) {
  torch::serialize::InputArchive archive;
  try {
    auvtrack::rl::load_archive(archive, path);
    auvtrack::rl::check_header(archive, expected_checkpoint_header(kind), path);
  } catch (const std::runtime_error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: the fuzzer measures one input at a time, and torch's pool only adds noise.
  torch::set_num_threads(1);
  expected_checkpoint_header("training");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::filesystem::path path = auvtrack::fuzz::private_temp_dir() / "checkpoint.pt";
  const std::string_view body(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] == auvtrack::fuzz::kStructuredCheckpointInput) {
    try {
      write_structured(body, path);
    } catch (const std::exception&) {
      return 0;  // torch refused to write such an entry: not an input of the reader
    }
  } else if (data[0] == auvtrack::fuzz::kRawCheckpointInput) {
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(body.data(), body.size());
  } else {
    return 0;
  }
  read_header(path, "training");
  read_header(path, "policy");
  return 0;
}
