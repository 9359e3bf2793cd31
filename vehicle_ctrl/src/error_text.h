// Text for the controllers' argument errors (internal to vehicle_ctrl/src).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace uvms::ctrl::detail {

/// A number in an error message: 6 significant digits.
inline std::string Num(double value) {
  std::ostringstream os;
  os.precision(6);
  os << value;
  return os.str();
}

/// Throws std::invalid_argument "WHO.FIELD: WHAT", e.g. "NavigationFunctionConfig.k: must be > 0".
[[noreturn]] inline void ThrowField(const std::string& who, const std::string& field, const std::string& what) {
  throw std::invalid_argument(who + "." + field + ": " + what);
}

}  // namespace uvms::ctrl::detail
