// The message of the std::invalid_argument that f throws, or "" when it throws none: the rig's bad
// parameters must be refused with a message naming the field.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace hil::rig::test {

inline std::string invalid_argument_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace hil::rig::test
