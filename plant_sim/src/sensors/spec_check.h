#pragma once
/// Argument checks shared by the sensor models (private to plant_sim/src/sensors).
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace uvms::plant::sensors::detail {

[[noreturn]] inline void Invalid(const std::string& item, const std::string& requirement,
                                 double got) {
  std::ostringstream os;
  os << item << ": " << requirement << ", got " << got;
  throw std::invalid_argument(os.str());
}

inline void RequireFinite(const std::string& item, double v) {
  if (!std::isfinite(v)) Invalid(item, "must be finite", v);
}

inline void RequirePositive(const std::string& item, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) Invalid(item, "must be finite and > 0", v);
}

inline void RequireNonNegative(const std::string& item, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) Invalid(item, "must be finite and >= 0", v);
}

inline void RequireProbability(const std::string& item, double v) {
  if (!(v >= 0.0 && v <= 1.0)) Invalid(item, "must be a probability in [0, 1]", v);
}

}  // namespace uvms::plant::sensors::detail
