// `auvtrack train` and `auvtrack eval` arrive with the learning code (rl/).
#include "cli/commands.h"

namespace auvtrack::cli {

void register_learning_commands(CLI::App&) {}

}  // namespace auvtrack::cli
