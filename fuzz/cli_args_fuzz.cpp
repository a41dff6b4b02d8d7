// libFuzzer target: the command line of `auvtrack`. The real app is built as main() builds it,
// then every (sub)command's callbacks are replaced by no-ops, so that parsing, option conversion
// and validators run but no command does. The input is split into arguments at newlines and NUL
// bytes (argv[0] is "auvtrack"). CLI::ParseError (help and version requests included) is the
// documented answer to a bad command line, std::invalid_argument and std::runtime_error that of
// a rejected value; a crash, a sanitizer report, another exception type or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cli/commands.h"

namespace {

// At most this many arguments from one input: a longer command line only repeats what these
// already reach.
constexpr std::size_t kMaxArguments = 64;

// CLI11 has no getter for a callback; a derived class may name the protected members.
struct CallbackAccess : CLI::App {
  static std::function<void()>& final_of(CLI::App& app) {
    return app.*(&CallbackAccess::final_callback_);
  }
  static std::function<void()>& parse_complete_of(CLI::App& app) {
    return app.*(&CallbackAccess::parse_complete_callback_);
  }
};

// The commands' callbacks own their options' storage (shared_ptr captures): they are moved into
// `keep`, alive until parsing is over, and replaced by no-ops.
void disable_callbacks(CLI::App& app, std::vector<std::function<void()>>& keep) {
  keep.push_back(std::exchange(CallbackAccess::final_of(app), [] {}));
  keep.push_back(std::exchange(CallbackAccess::parse_complete_of(app), [] {}));
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    disable_callbacks(*sub, keep);
  }
}

std::vector<std::string> split_arguments(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"auvtrack"};
  std::string current;
  for (std::size_t i = 0; i < size && args.size() < kMaxArguments; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n' || c == '\0') {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty() && args.size() < kMaxArguments) args.push_back(current);
  return args;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CLI::App app;
  auvtrack::cli::configure_app(app);
  std::vector<std::function<void()>> keep;
  disable_callbacks(app, keep);

  std::vector<std::string> args = split_arguments(data, size);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  try {
    app.parse(static_cast<int>(args.size()), argv.data());
  } catch (const CLI::ParseError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
