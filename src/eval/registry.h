// The registries of the tool in one page: learners (config/learners.h), built-in policies
// (control/policy.h), suite tasks (config/tasks.h) and vehicle models (config/scenario.h).
// docs/reference/registry.md is registry_markdown() (a test keeps it so), and `auvtrack
// registry` prints it.
#pragma once

#include <string>

namespace auvtrack {

std::string registry_markdown();

}  // namespace auvtrack
