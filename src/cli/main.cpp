// auvtrack: cooperative multi-AUV target tracking in a dynamic ocean.
#include <fmt/core.h>

#include <cstdio>
#include <exception>

#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"auvtrack: multi-AUV target tracking with reinforcement learning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "auvtrack " AUVTRACK_VERSION);
  auvtrack::cli::register_scenarios(app);
  auvtrack::cli::register_field(app);
  auvtrack::cli::register_simulate(app);
  auvtrack::cli::register_learning_commands(app);
  auvtrack::cli::register_reproduce(app);
  auvtrack::cli::register_report_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "auvtrack: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
