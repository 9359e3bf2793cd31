#pragma once

/// @file
/// ThrownMessage(f): runs f and returns "invalid_argument: WHAT", "domain_error: WHAT" or
/// "logic_error: WHAT" for what it threw, or "no throw", so that tests can check both the kind
/// of error and that its message names the field.

#include <functional>
#include <stdexcept>
#include <string>

namespace uvms {
namespace test {

inline std::string ThrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return std::string("invalid_argument: ") + e.what();
  } catch (const std::domain_error& e) {
    return std::string("domain_error: ") + e.what();
  } catch (const std::logic_error& e) {
    return std::string("logic_error: ") + e.what();
  }
  return "no throw";
}

}  // namespace test
}  // namespace uvms
