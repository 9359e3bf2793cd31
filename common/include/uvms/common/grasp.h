#pragma once

/// @file
/// Grasp Jacobians J_iO and the grasp matrix G of the paper (eq. eq4, dotv_obj,
/// object_grasp_matrix, grasp matrix).
///
/// Velocities are v = [pdot_W (m/s); omega_W (rad/s)], both expressed in the world frame W
/// (euler_jacobian.h). For a rigid grasp, end effector E_i of UVMS i and the object O share
/// omega, and v_Ei = J_iO * v_O with
///   J_iO = [[I3, -S(l_i)], [0, I3]],
/// where l_i = p_OEi_W is the position of grasp point E_i relative to the object centre of mass
/// O, EXPRESSED IN W: l_i_W = R_WO * l_i_O. The paper calls l_i "constant"; it is constant in
/// the object frame, so l_i_W (and J_iO) change with the object's attitude.
///
/// Wrenches are lambda = [force (N); torque (N m)], in W, torque about the point named.
/// By duality lambda_O = J_iO^T lambda_i moves a wrench from E_i to O:
///   J_iO^T [f; tau] = [f; tau + l_i x f].

#include <vector>

#include <Eigen/Core>

#include "uvms/common/eigen_types.h"

namespace uvms {
namespace math {

/// J_iO = [[I3, -S(p_OE_W)], [0, I3]]: object velocity v_O -> grasp point velocity v_E
/// (paper eq. eq4). @p p_OE_W grasp point relative to the object CoM, in W (m). Never throws.
Matrix6d GraspJacobian(const Eigen::Vector3d& p_OE_W);

/// d/dt J_iO = [[0, -S(w_WO_W x p_OE_W)], [0, 0]], since d/dt p_OE_W = w x p_OE_W for a
/// point fixed on the object (paper eq. dotv_obj). @p w_WO_W object angular velocity in W
/// (rad/s). Never throws.
Matrix6d GraspJacobianDot(const Eigen::Vector3d& p_OE_W, const Eigen::Vector3d& w_WO_W);

/// J_iO^-1 = [[I3, S(p_OE_W)], [0, I3]] (closed form): v_E -> v_O. Never throws.
Matrix6d GraspJacobianInverse(const Eigen::Vector3d& p_OE_W);

/// J_iO^-T = [[I3, 0], [-S(p_OE_W), I3]]: object wrench -> the wrench at E with the same
/// effect, i.e. inverse of the duality map above. Never throws.
Matrix6d GraspJacobianInverseTranspose(const Eigen::Vector3d& p_OE_W);

/// The grasp matrix G = [J_LO; J_F1O; ...; J_FNO] (6(N+1) x 6, paper eq. grasp matrix),
/// one block row per entry of @p p_OEi_W (grasp point i relative to the object CoM, in W, m),
/// in the given order. lambda_O = G^T lambda (paper eq. object_grasp_matrix).
/// @throws std::invalid_argument if @p p_OEi_W is empty.
Eigen::MatrixXd GraspMatrix(const std::vector<Eigen::Vector3d>& p_OEi_W);

}  // namespace math
}  // namespace uvms
