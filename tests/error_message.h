// The message of an exception a test provokes, shared by the test folders.
#pragma once

#include <exception>
#include <functional>
#include <string>

namespace auvtrack::testing_support {

// The message of what `f` throws, or "(no error)".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace auvtrack::testing_support
