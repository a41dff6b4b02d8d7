// The one error of the config layer: a scenario, train or run file (or a Scenario built in code)
// that breaks a rule; what() is the complete message, naming the file, line and key.
#pragma once

#include <stdexcept>

namespace auvtrack {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace auvtrack
