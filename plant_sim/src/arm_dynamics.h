#pragma once
// The joint-space mass matrix of a UVMS (a hull and an m-joint arm) over Bullet's generalized
// velocities. Internal to the plant (plant_sim/src).
#include <array>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <Eigen/Core>

#include "small_cholesky.h"
#include "uvms/common/eigen_types.h"

namespace uvms::plant::internal {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// M ((6+m) x (6+m)) over Bullet's generalized velocities u = [w_0 (W); v_0 of the hull's COM
// (W); qdot_0..m-1] by the composite-rigid-body algorithm, with Bullet's folded masses and
// inertias (the M that Bullet's articulated-body algorithm inverts): spatial inertias I_b and
// joint axes s_j = [a_j; a_j x (p_0 - o_j)] expressed at the hull's COM p_0, where Bullet's base
// twist lives (joint j turns about a_j through o_j); C_j = sum of I_b from link j to the tip;
//   M_00 = C_hull,  M_0j = C_j s_j,  M_ij = s_i^T C_max(i,j) s_j.
// Used by the grasp solve (M^-1 J^T, cheaper than 6 calls of calcAccelerationDeltasMultiDof,
// checked equal to them to 1e-14) and by the joint drives (the effective inverse inertia of
// each joint, (M^-1)_jj, for the implicit end stops and the dampers' stability check). Needs
// Bullet's link transforms at the current positions (forwardKinematics). m comes from the
// multibody (its links, the arm model's DH rows); storage is inline (kMaxUvmsDofs).
struct ArmDynamics {
  static constexpr int kMaxDof = math::kMaxUvmsDofs;
  using MatrixM = BoundedCholesky<kMaxDof>::Matrix;
  using VectorM = BoundedCholesky<kMaxDof>::Vector;
  int dof = 0;  // 6 + m, set by Update
  MatrixM M;
  BoundedCholesky<kMaxDof> M_chol;
  Eigen::Vector3d p_0 = Eigen::Vector3d::Zero();  // hull COM (W)
  std::array<Eigen::Vector3d, math::kMaxArmJoints> axis_W{}, pivot_W{};
  /// (M^-1)_jj of joint j [1/(kg m^2)]: its acceleration per unit joint torque, all else free.
  double JointInverseInertia(int j) const {
    return M_chol.Solve(VectorM::Unit(dof, 6 + j))(6 + j);
  }

  /// Recomputes M, its factorisation and the joint axes from Bullet's link transforms (after
  /// forwardKinematics).
  void Update(const btMultiBody& mb);
};

}  // namespace uvms::plant::internal
