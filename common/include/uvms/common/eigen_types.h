#pragma once

/// @file
/// Fixed-size Eigen aliases used across uvms::math. Sizes: 6 = spatial (linear; angular),
/// 10 = UVMS generalized coordinates/velocities (6 vehicle + 4 arm joints).

#include <Eigen/Core>

namespace uvms {
namespace math {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector10d = Eigen::Matrix<double, 10, 1>;
using Matrix6x10d = Eigen::Matrix<double, 6, 10>;

}  // namespace math
}  // namespace uvms
