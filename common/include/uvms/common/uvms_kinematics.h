#pragma once

/// @file
/// Kinematics of one UVMS: a floating-base vehicle B plus an m-revolute-joint arm
/// (m = 1..kMaxArmJoints, one per DH row; the shipped one is a 4-joint Reach Alpha 5 class arm)
/// described by classic (standard) Denavit-Hartenberg parameters.
///
/// Frames: W world (NED); B vehicle body (x forward, y starboard, z down, origin at the CoG);
/// 0 = M the arm base (mount) frame, fixed in B by X_BM; k = 1..m the DH link frames, with
///   X_{k-1,k} = A_k(q_k) = Rz(theta_k) * Tz(d_k) * Tx(a_k) * Rx(alpha_k),
///   theta_k = q_k + theta_offset_k,
/// so joint k turns about z_{k-1} through the origin of frame k-1; E the end-effector
/// (grasp/tool) frame, fixed in the last frame m by X_4E (the name is the 4-joint arm's; it is
/// X_mE). X_WE = X_WB * X_BM * A_1 ... A_m * X_4E.
///
/// Generalized coordinates (6 + m): q = [p_WB (3, NED, m); rpy_WB (3, rad, ZYX as in
/// rotation.h); q_m (m, rad)]. Generalized velocity (6 + m), the paper's zeta_i:
/// zeta = [v_WB_B (3, m/s, body linear velocity expressed in B); w_WB_B (3, rad/s, body
/// angular velocity expressed in B); qdot_m (m, rad/s)]. Every function takes m from
/// ArmParams::dh and requires q (and zeta) of size 6 + m. Note qdot != zeta for the vehicle
/// part: [pdot_WB; rpy_dot] = VehicleKinematicsJacobian(rpy) * [v_WB_B; w_WB_B].

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/common/eigen_types.h"

namespace uvms {
namespace math {


/// One row of a classic DH table.
struct DhRow {
  double a = 0.0;             ///< link length along x_k (m)
  double alpha = 0.0;         ///< link twist about x_k (rad)
  double d = 0.0;             ///< link offset along z_{k-1} (m)
  double theta_offset = 0.0;  ///< joint angle offset: theta_k = q_k + theta_offset (rad)
};

/// Geometry of the arm and its mounting on the vehicle.
struct ArmParams {
  /// Arm base (DH frame 0) pose in the vehicle body frame B (m, rotation).
  Eigen::Isometry3d X_BM = Eigen::Isometry3d::Identity();
  /// DH rows of joints 1..m (index 0 = joint 1), 1 <= m <= kMaxArmJoints.
  std::vector<DhRow> dh;
  /// End-effector (grasp/tool) frame in the last DH frame m.
  Eigen::Isometry3d X_4E = Eigen::Isometry3d::Identity();

  /// m, the number of joints.
  int num_joints() const { return static_cast<int>(dh.size()); }
  /// 6 + m, the size of q and zeta.
  int dofs() const { return 6 + num_joints(); }
};

/// Default arm: Reach Alpha 5 (Reach Robotics), DH table from the Reach Alpha 5 product
/// manual (kinematics section): a = [0.020, 0.15071, 0.020, 0] m, alpha = [pi/2, pi, -pi/2,
/// pi/2], d = [0.0462, 0, 0, -0.180] m, theta_offset = [0, -1.3004, -0.2704, pi/2] rad.
/// Mount: at p_BM = (0.25, 0, 0.10) m in B (bow, below the CoG), with the arm base z axis
/// (joint 1 axis) along body +x (forward) and the base x axis along body +z (down):
/// R_BM = [x_M y_M z_M] = [e_z, -e_y, e_x] (a 180 deg rotation about (e_x + e_z)/sqrt(2)).
/// The arm therefore reaches forward, joints 2 and 3 bend it in the body x-z plane, and its
/// working half-space is forward and below the mount (the other choice, x_M = up, would sweep
/// it up into the hull). At q_m = 0 (the manual's zero pose) the arm is folded back under the
/// hull (stowed); e.g. q_m = (0, 2.5, 1.5, 0) rad puts the end effector 0.37 m forward of and
/// 0.10 m below the mount. X_4E = identity.
/// These are defaults; the plant and controllers read the values from config.
ArmParams ReachAlpha5Default();

/// Checks that there are 1..kMaxArmJoints DH rows, that X_BM and X_4E have orthonormal,
/// right-handed rotations (to 1e-9) and that all numbers are finite. @throws std::invalid_argument naming the offending field.
void ValidateArmParams(const ArmParams& params);

/// The DH link transform A_k(q) = Rz(q + theta_offset) Tz(d) Tx(a) Rx(alpha). Never throws.
Eigen::Isometry3d DhTransform(const DhRow& row, double q);

/// All frames of a UVMS at one configuration, in W.
struct UvmsFrames {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< vehicle body
  /// X_Wk[0] = X_W0 = X_WM (arm mount / DH base); X_Wk[k] = pose of DH frame k, k = 1..m
  /// (entries beyond m unused; fixed capacity, no allocation).
  std::array<Eigen::Isometry3d, kMaxArmJoints + 1> X_Wk{};
  int num_joints = 0;  ///< m
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();  ///< end effector
};

/// Pose of the vehicle body, X_WB, from q (uses p_WB and rpy_WB only). Never throws.
Eigen::Isometry3d VehiclePose(const UvmsVector& q);

/// Pose X_WE of the end effector. @throws std::invalid_argument if q is not finite or its
/// size is not 6 + m.
Eigen::Isometry3d ForwardKinematics(const ArmParams& params, const UvmsVector& q);

/// Every frame (body, mount, links 1..m, end effector) at q.
/// @throws std::invalid_argument if q is not finite or its size is not 6 + m.
UvmsFrames ForwardKinematicsAllFrames(const ArmParams& params, const UvmsVector& q);

/// Geometric Jacobian J (6 x (6+m)): [pdot_WE_W (m/s); w_WE_W (rad/s)] = J(q) * zeta, both in W
/// (paper eq. eq222). No Euler rates are involved; defined at every attitude.
/// @throws std::invalid_argument if q is not finite.
UvmsJacobian GeometricJacobian(const ArmParams& params, const UvmsVector& q);

/// dJ/dt (6 x (6+m)) along the motion with generalized velocity zeta, analytic (the paper's
/// J^d_i(zeta, q), eq. der_upsilon): [pdot; w]_dot = J zetadot + GeometricJacobianDot * zeta.
/// @throws std::invalid_argument if q or zeta is not finite.
UvmsJacobian GeometricJacobianDot(const ArmParams& params, const UvmsVector& q,
                                  const UvmsVector& zeta);

/// Fossen's J(eta) (6x6) = diag(R_WB(rpy), T(rpy)): [pdot_WB (m/s); rpy_dot (rad/s)] from
/// [v_WB_B; w_WB_B]. @throws std::domain_error near gimbal lock (rotation.h).
Matrix6d VehicleKinematicsJacobian(const Eigen::Vector3d& rpy);

}  // namespace math
}  // namespace uvms
