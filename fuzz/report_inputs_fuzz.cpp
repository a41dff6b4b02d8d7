// libFuzzer target: report.html's own input readers (src/report/report_inputs.h) on arbitrary
// text. The first byte picks the reader: 'C' the CSV column reader (columns "x" and "y" of the
// rest), anything else replays.json's reader. std::runtime_error is the documented answer to a
// bad file; a crash, a sanitizer report, any other exception or a hang is a finding. An accepted
// index entry must name a plain .csv file.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "report/report_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] == 'C') {
      std::istringstream in{std::string(text)};
      auvtrack::report::parse_csv_columns(in, "fuzz.csv", "x", "y");
    } else {
      for (const auto& entry : auvtrack::report::parse_replay_index(text, "replays.json")) {
        if (entry.file.find('/') != std::string::npos || entry.episode < 0) std::abort();
      }
    }
  } catch (const std::runtime_error&) {
    return 0;
  }
  return 0;
}
