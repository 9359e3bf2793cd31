#pragma once

/// @file
/// Random samples for the property tests (fixed seeds in each test; one definition here so
/// that every suite draws its vectors and attitudes the same way).

#include <random>

#include <Eigen/Core>

#include "uvms/common/constants.h"
#include "uvms/common/rotation.h"

namespace uvms {
namespace test {

using ::uvms::math::kPi;
constexpr double kDeg = kPi / 180.0;

/// Each component uniform in [-scale, scale].
inline Eigen::Vector3d RandomVector(std::mt19937* gen, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(*gen), u(*gen), u(*gen));
}

/// Roll and yaw uniform in [-pi, pi], pitch uniform in [-max_pitch, max_pitch] [rad].
inline Eigen::Vector3d RandomRpy(std::mt19937* gen, double max_pitch) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-max_pitch, max_pitch);
  return Eigen::Vector3d(angle(*gen), pitch(*gen), angle(*gen));
}

/// An attitude from roll, yaw in [-pi, pi] and pitch in [-pi/2, pi/2].
inline Eigen::Matrix3d RandomRotation(std::mt19937* gen) {
  std::uniform_real_distribution<double> u(-kPi, kPi);
  return math::RotationFromRpy(Eigen::Vector3d(u(*gen), 0.5 * u(*gen), u(*gen)));
}

}  // namespace test
}  // namespace uvms
