#pragma once

/// @file
/// Euler-rate Jacobians for roll-pitch-yaw (ZYX) angles and the paper's object representation
/// Jacobian J_O (paper eq. obj_dyn_a and eq. object_Euler-vel).
///
/// Convention for a 6-vector generalized velocity of a rigid body (object or end effector):
///   v = [pdot_W (3, m/s); omega_W (3, rad/s)], BOTH expressed in the world frame W,
/// so that the paper's J_iO (grasp.h) holds with omega_i = omega_O. The pose coordinates are
///   x = [p_W (3, m); rpy (3, rad)],  xdot = J_O(rpy) * v  (paper eq. obj_dyn_a).
///
/// Sign/typo note: the paper's eq. (object_Euler-vel) prints the (2,3) entry of J'_O as
/// -sin(theta). That is a typo: the correct matrix (Fossen's T(Theta)) has -sin(phi) there.
/// We implement the correct one; the finite-difference test in test/math would fail with the
/// printed entry. Also, J'_O = T maps BODY angular velocity to Euler rates; since our v holds
/// omega in W, J_O = diag(I3, T(rpy) R(rpy)^T).
///
/// Functions with 1/cos(theta) terms throw std::domain_error when |cos(pitch)| <
/// kGimbalLockCos (rotation.h). The inverses are polynomial in sin/cos, defined (though
/// singular) at every attitude, and never throw.

#include <Eigen/Core>

#include "uvms/common/eigen_types.h"

namespace uvms {
namespace math {

/// T(rpy): body angular velocity w_B (rad/s) -> Euler rates rpy_dot (rad/s), Fossen's T(Theta),
/// the paper's J'_O with the (2,3) typo corrected:
///   [[1, s_phi t_theta, c_phi t_theta], [0, c_phi, -s_phi], [0, s_phi/c_theta, c_phi/c_theta]].
/// @throws std::domain_error near gimbal lock.
Eigen::Matrix3d EulerRateJacobianBody(const Eigen::Vector3d& rpy);

/// T(rpy)^-1: Euler rates -> body angular velocity w_B,
///   [[1, 0, -s_theta], [0, c_phi, c_theta s_phi], [0, -s_phi, c_theta c_phi]].
/// Never throws.
Eigen::Matrix3d EulerRateJacobianBodyInverse(const Eigen::Vector3d& rpy);

/// T(rpy) R(rpy)^T: world angular velocity w_W (rad/s) -> Euler rates (rad/s). Closed form
///   [[c_psi/c_theta, s_psi/c_theta, 0], [-s_psi, c_psi, 0], [c_psi t_theta, s_psi t_theta, 1]]
/// (independent of roll). @throws std::domain_error near gimbal lock.
Eigen::Matrix3d EulerRateJacobianWorld(const Eigen::Vector3d& rpy);

/// R(rpy) T(rpy)^-1: Euler rates -> world angular velocity w_W. Its columns are the world
/// directions of the roll, pitch and yaw axes: [Rz(psi)Ry(theta) e_x, Rz(psi) e_y, e_z] =
///   [[c_psi c_theta, -s_psi, 0], [s_psi c_theta, c_psi, 0], [-s_theta, 0, 1]]. Never throws.
Eigen::Matrix3d EulerRateJacobianWorldInverse(const Eigen::Vector3d& rpy);

/// J_O(rpy) = diag(I3, T R^T): v = [pdot_W; omega_W] -> xdot = [pdot_W; rpy_dot]
/// (paper eq. obj_dyn_a with omega in W). @throws std::domain_error near gimbal lock.
Matrix6d ObjectRepresentationJacobian(const Eigen::Vector3d& rpy);

/// J_O(rpy)^-1 = diag(I3, R T^-1): xdot -> v. Never throws.
Matrix6d ObjectRepresentationJacobianInverse(const Eigen::Vector3d& rpy);

/// d/dt J_O along a motion with Euler angles rpy and rates rpy_dot (rad/s), closed form.
/// @throws std::domain_error near gimbal lock.
Matrix6d ObjectRepresentationJacobianDot(const Eigen::Vector3d& rpy,
                                         const Eigen::Vector3d& rpy_dot);

/// d/dt J_O^-1 along a motion with Euler angles rpy and rates rpy_dot (rad/s), closed form.
/// Never throws.
Matrix6d ObjectRepresentationJacobianInverseDot(const Eigen::Vector3d& rpy,
                                                const Eigen::Vector3d& rpy_dot);

}  // namespace math
}  // namespace uvms
