#pragma once

/// @file
/// The paper's orientation error in outer-product form (eq. err_4, after Caccavale et al.
/// 1998 / Siciliano et al.) and a pose error with a consistent sign.
///
/// Sign (derived; checked in test/math/orientation_error_test.cc). With R = [n o a] (current)
/// and R_d = [n_d o_d a_d] (desired), sum_i r_i x r_d_i = Unskew(R_d R^T - R R_d^T). Writing
/// the current attitude as the desired one rotated by delta_W in the world frame,
///   R = ExpSO3(delta_W) * R_d,   delta_W = LogSO3(R * R_d^T),
/// gives EXACTLY  eps = -sin(|delta_W|) * delta_W / |delta_W|,  so for small errors
///   eps = -delta_W + O(|delta_W|^3):
/// eps is DESIRED-MINUS-CURRENT (as in Siciliano, where e_P = p_d - p goes with it).
/// The paper stacks it with the position error eta_1 - eta_1^d, which is current-minus-desired;
/// for a consistent current-minus-desired pose error use -eps (PoseErrorCurrentMinusDesired).
/// eps is expressed in W. It is unique only for |delta_W| < pi/2 (sin is not monotonic beyond).

#include <Eigen/Core>

#include "uvms/common/eigen_types.h"

namespace uvms {
namespace math {

/// Paper eq. (err_4), exactly as printed:
///   eps = 1/2 (n x n_d + o x o_d + a x a_d),
/// with R_WB = [n o a] the current and R_WBd = [n_d o_d a_d] the desired attitude.
/// Desired-minus-current for small errors (see the file comment). In W, dimensionless.
/// Precondition: both are rotation matrices; not checked. Never throws.
Eigen::Vector3d OrientationErrorOuterProduct(const Eigen::Matrix3d& R_WB,
                                             const Eigen::Matrix3d& R_WBd);

/// Current-minus-desired pose error [p_WB - p_WBd (m); -eps (dimensionless)], with eps from
/// OrientationErrorOuterProduct(R_WB, R_WBd). For small errors the lower half is
/// +delta_W = LogSO3(R_WB R_WBd^T), the same sign as the position half, so it pairs with
/// velocity errors v - v_d in impedance/PD laws. Everything in W. Never throws.
Vector6d PoseErrorCurrentMinusDesired(const Eigen::Vector3d& p_WB, const Eigen::Matrix3d& R_WB,
                                      const Eigen::Vector3d& p_WBd,
                                      const Eigen::Matrix3d& R_WBd);

}  // namespace math
}  // namespace uvms
