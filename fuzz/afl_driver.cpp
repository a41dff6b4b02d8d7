// main() of the fuzz targets in the AFL++ build (afl-g++, AFL++'s GCC mode). Its assembler-pass
// instrumentation brings the fork server but not the runtime that libAFLDriver.a needs, so this
// plain driver runs the target's LLVMFuzzerTestOneInput once per process: on standard input (how
// afl-fuzz passes an input) or on each file named on the command line (replaying findings and
// regression inputs).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<std::uint8_t> read_all(std::istream& in) {
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    const std::vector<std::uint8_t> input = read_all(std::cin);
    LLVMFuzzerTestOneInput(input.data(), input.size());
    return 0;
  }
  for (int k = 1; k < argc; ++k) {
    std::ifstream in(argv[k], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "cannot read %s\n", argv[k]);
      return 1;
    }
    const std::vector<std::uint8_t> input = read_all(in);
    LLVMFuzzerTestOneInput(input.data(), input.size());
  }
  return 0;
}
