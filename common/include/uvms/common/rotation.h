#pragma once

/// @file
/// Rotations and roll-pitch-yaw Euler angles.
///
/// Conventions (docs/MODEL.md): world W is NED (x north, y east, z down); body frames have
/// x forward, y starboard, z down. Euler angles are rpy = (roll phi, pitch theta, yaw psi) in
/// radians, ZYX convention, exactly the paper's eq. (rotation):
///   R_WB = Rz(psi) * Ry(theta) * Rx(phi),
/// so that p_W = R_WB * p_B. This is the same convention as Fossen's eta_2.

#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace uvms {
namespace math {

/// Half-width of the refused band around pitch = +-90 deg, in degrees.
inline constexpr double kGimbalLockMarginDeg = 0.5;

/// Any function that needs roll and yaw separately (RpyFromRotation) or Euler rates
/// (1/cos(theta) terms) refuses an attitude with |cos(pitch)| < kGimbalLockCos, i.e. with
/// pitch within kGimbalLockMarginDeg = 0.5 deg of +-90 deg. The value is sin(0.5 deg): there
/// 1/cos(theta) is about 115, so Euler rates are still meaningful just outside the band,
/// while inside it roll and yaw are numerically inseparable. A vehicle or object should
/// never operate this close to vertical; if it must, use a rotation matrix or quaternion.
inline constexpr double kGimbalLockCos = 0.0087265354983739347;  // sin(0.5 deg)

/// Throws std::domain_error if |cos(pitch)| < kGimbalLockCos. The message names @p caller,
/// gives the pitch in degrees, says that the ZYX Euler representation is singular at
/// +-90 deg pitch, and what to do. @p pitch in rad.
void ThrowIfNearGimbalLock(double pitch, std::string_view caller);

/// The skew-symmetric (cross-product) matrix: Skew(a) * b = a x b. Inline: the plant's grasp
/// solve builds several per grasp and physics step.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0.0, -a.z(), a.y(),
       a.z(), 0.0, -a.x(),
       -a.y(), a.x(), 0.0;
  return S;
}

/// Inverse of Skew: returns a with Skew(a) = the skew-symmetric part of @p S, i.e.
/// a = 0.5 * [S(2,1) - S(1,2); S(0,2) - S(2,0); S(1,0) - S(0,1)]. For a skew-symmetric S
/// this is exact; a symmetric part is ignored (not checked).
Eigen::Vector3d Unskew(const Eigen::Matrix3d& S);

/// R = Rz(psi) * Ry(theta) * Rx(phi) for rpy = (phi, theta, psi) in rad (paper eq. rotation).
/// Defined for every rpy; never throws.
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy);

/// Inverse of RotationFromRpy: rpy with roll, yaw in (-pi, pi] and pitch in [-pi/2, pi/2].
/// Precondition: R is a rotation matrix (orthonormal, det +1); not checked.
/// @throws std::domain_error if |cos(pitch)| < kGimbalLockCos (pitch within 0.5 deg of
///   +-90 deg), where roll and yaw are not separable.
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

/// Unit quaternion of RotationFromRpy(rpy) (Eigen's (w, x, y, z), w >= 0 not enforced).
/// Never throws.
Eigen::Quaterniond QuaternionFromRpy(const Eigen::Vector3d& rpy);

/// rpy of a quaternion (normalised internally). Precondition: |q| > 0.
/// @throws std::domain_error near gimbal lock, as RpyFromRotation.
Eigen::Vector3d RpyFromQuaternion(const Eigen::Quaterniond& q);

/// Exponential map of SO(3) (Rodrigues): the rotation by angle |w| (rad) about w/|w|,
/// R = I + sin|w|/|w| S(w) + (1 - cos|w|)/|w|^2 S(w)^2, evaluated without cancellation for
/// small |w|. ExpSO3(0) = I. Never throws.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);

/// Logarithm of SO(3): w with ExpSO3(w) = R and |w| in [0, pi]. At |w| = pi the sign of the
/// axis is arbitrary. Precondition: R is a rotation matrix; not checked. Never throws.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// Wraps an angle (rad) to (-pi, pi]. @throws std::domain_error if @p angle is not finite.
double WrapAngle(double angle);

/// WrapAngle applied to each of roll, pitch and yaw. Note this does not bring pitch into
/// [-pi/2, pi/2]; for the canonical triple use RpyFromRotation(RotationFromRpy(rpy)).
/// @throws std::domain_error if an entry is not finite.
Eigen::Vector3d WrapRpy(const Eigen::Vector3d& rpy);

}  // namespace math
}  // namespace uvms
