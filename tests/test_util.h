#pragma once
// Helpers shared by the test folders (tests/ is on every test executable's include path).
#include <functional>
#include <string>

#include "core/error.h"

namespace dgrl {

// The message of the dgrl::Error that f throws, or "" if it throws none.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace dgrl
