#pragma once

/// @file
/// Eigen aliases used across uvms::math. Sizes: 6 = spatial (linear; angular); the UVMS
/// generalized coordinates/velocities are 6 (vehicle) + m (arm joints), m = 1..kMaxArmJoints
/// from the arm model (`arm_model.dh`). The UVMS vectors and matrices have a run-time size and a
/// compile-time maximum (Eigen's MaxRows/MaxCols): their storage is inline, so sizing,
/// copying and products never touch the heap (the control loop stays allocation-free).

#include <Eigen/Core>

namespace uvms {
namespace math {

/// Most arm joints a model may have (`arm_model.dh` rows), and the most UVMS DOFs.
inline constexpr int kMaxArmJoints = 7;
inline constexpr int kMaxUvmsDofs = 6 + kMaxArmJoints;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
/// Arm joint vector (m entries).
using ArmVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>;
/// UVMS generalized coordinates / velocities / forces (6 + m entries).
using UvmsVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUvmsDofs, 1>;
/// Geometric Jacobian and its derivative (6 x (6 + m)).
using UvmsJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxUvmsDofs>;
/// (6 + m) x 6 (pseudo-inverses of UvmsJacobian).
using UvmsJacobianT = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxUvmsDofs, 6>;
/// (6 + m) x (6 + m) (null-space projectors).
using UvmsMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUvmsDofs, kMaxUvmsDofs>;

}  // namespace math
}  // namespace uvms
