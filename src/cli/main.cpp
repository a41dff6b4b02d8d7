// auvtrack: cooperative multi-AUV target tracking in a dynamic ocean.
#include <fmt/core.h>

#include <cstdio>
#include <exception>

#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app;
  auvtrack::cli::configure_app(app);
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
