#include "uvms/common/uvms_kinematics.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uvms/common/constants.h"
#include "uvms/common/euler_jacobian.h"
#include "uvms/common/rotation.h"

namespace uvms {
namespace math {

namespace {


// Name of entry i of q (or of zeta), for error messages.
std::string EntryName(int i, bool velocity) {
  static const char* const kConfig[6] = {"p_WB.x", "p_WB.y", "p_WB.z", "roll", "pitch", "yaw"};
  static const char* const kVelocity[6] = {"v_WB_B.x", "v_WB_B.y", "v_WB_B.z",
                                           "w_WB_B.x", "w_WB_B.y", "w_WB_B.z"};
  if (i < 6) return velocity ? kVelocity[i] : kConfig[i];
  return std::string(velocity ? "qdot_m[" : "q_m[") + std::to_string(i - 6) + "]";
}

void ThrowIfBad(const ArmParams& params, const UvmsVector& x, bool velocity, const char* caller) {
  const char* what = velocity ? "zeta" : "q";
  if (x.size() != params.dofs() || params.num_joints() < 1 ||
      params.num_joints() > kMaxArmJoints) {
    throw std::invalid_argument(std::string(caller) + ": " + what + " has " +
                                std::to_string(x.size()) + " entries, expected 6 + " +
                                std::to_string(params.num_joints()) +
                                " (the arm's DH rows, 1.." + std::to_string(kMaxArmJoints) + ")");
  }
  for (int i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x(i))) {
      throw std::invalid_argument(std::string(caller) + ": " + what + " entry " +
                                  std::to_string(i) + " (" + EntryName(i, velocity) + ") is " +
                                  std::to_string(x(i)) +
                                  "; the state fed to the kinematics must be finite (check "
                                  "the navigation/joint data or the integrator upstream).");
    }
  }
}

void CheckRotation(const Eigen::Matrix3d& R, const char* field) {
  const double orth_err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!R.allFinite() || orth_err > 1e-9 || R.determinant() < 0.0) {
    throw std::invalid_argument(std::string("ArmParams.") + field +
                                ": rotation part is not a proper rotation (max |R^T R - I| = " +
                                std::to_string(orth_err) + ", det = " +
                                std::to_string(R.determinant()) +
                                "); give an orthonormal, right-handed rotation.");
  }
}

}  // namespace

ArmParams ReachAlpha5Default() {
  ArmParams p;
  p.dh.resize(4);
  // Reach Alpha 5 DH table (Reach Robotics, product manual, kinematics section).
  p.dh[0] = DhRow{0.020, kPi / 2.0, 0.0462, 0.0};
  p.dh[1] = DhRow{0.15071, kPi, 0.0, -1.3004};
  p.dh[2] = DhRow{0.020, -kPi / 2.0, 0.0, -0.2704};
  p.dh[3] = DhRow{0.0, kPi / 2.0, -0.180, kPi / 2.0};
  // Mount at the bow, below the CoG; arm base z (joint 1 axis) forward along body x, base x
  // down along body z, so the arm reaches forward and its links bend in the body x-z plane.
  Eigen::Matrix3d R_BM;
  R_BM.col(0) = Eigen::Vector3d::UnitZ();   // x_M = +z_B (down)
  R_BM.col(1) = -Eigen::Vector3d::UnitY();  // y_M = -y_B (port)
  R_BM.col(2) = Eigen::Vector3d::UnitX();   // z_M = +x_B (forward)
  p.X_BM = Eigen::Isometry3d::Identity();
  p.X_BM.linear() = R_BM;
  p.X_BM.translation() = Eigen::Vector3d(0.25, 0.0, 0.10);
  p.X_4E = Eigen::Isometry3d::Identity();
  return p;
}

void ValidateArmParams(const ArmParams& params) {
  if (params.num_joints() < 1 || params.num_joints() > kMaxArmJoints) {
    throw std::invalid_argument("ArmParams.dh: " + std::to_string(params.num_joints()) +
                                " rows, expected 1.." + std::to_string(kMaxArmJoints) +
                                " (one per revolute joint)");
  }
  CheckRotation(params.X_BM.linear(), "X_BM");
  CheckRotation(params.X_4E.linear(), "X_4E");
  if (!params.X_BM.translation().allFinite() || !params.X_4E.translation().allFinite()) {
    throw std::invalid_argument(
        "ArmParams.X_BM/X_4E: translation is not finite; give finite offsets in m.");
  }
  for (int k = 0; k < params.num_joints(); ++k) {
    const DhRow& r = params.dh[static_cast<std::size_t>(k)];
    if (!std::isfinite(r.a) || !std::isfinite(r.alpha) || !std::isfinite(r.d) ||
        !std::isfinite(r.theta_offset)) {
      throw std::invalid_argument("ArmParams.dh[" + std::to_string(k) +
                                  "]: a DH value is not finite; give a (m), alpha (rad), "
                                  "d (m), theta_offset (rad).");
    }
  }
}

Eigen::Isometry3d DhTransform(const DhRow& row, double q) {
  const double theta = q + row.theta_offset;
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  // Rz(theta) Tz(d) Tx(a) Rx(alpha), multiplied out.
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
  A.linear() << ct, -st * ca, st * sa,
                st, ct * ca, -ct * sa,
                0.0, sa, ca;
  A.translation() << row.a * ct, row.a * st, row.d;
  return A;
}

Eigen::Isometry3d VehiclePose(const UvmsVector& q) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = RotationFromRpy(q.segment<3>(3));
  X_WB.translation() = q.head<3>();
  return X_WB;
}

UvmsFrames ForwardKinematicsAllFrames(const ArmParams& params, const UvmsVector& q) {
  ThrowIfBad(params, q, false, "ForwardKinematicsAllFrames");
  const int m = params.num_joints();
  UvmsFrames f;
  f.num_joints = m;
  f.X_WB = VehiclePose(q);
  f.X_Wk[0] = f.X_WB * params.X_BM;
  for (int k = 1; k <= m; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    f.X_Wk[ku] = f.X_Wk[ku - 1] * DhTransform(params.dh[ku - 1], q(5 + k));
  }
  f.X_WE = f.X_Wk[static_cast<std::size_t>(m)] * params.X_4E;
  return f;
}

Eigen::Isometry3d ForwardKinematics(const ArmParams& params, const UvmsVector& q) {
  return ForwardKinematicsAllFrames(params, q).X_WE;
}

UvmsJacobian GeometricJacobian(const ArmParams& params, const UvmsVector& q) {
  const UvmsFrames f = ForwardKinematicsAllFrames(params, q);
  const int m = params.num_joints();
  const Eigen::Matrix3d R_WB = f.X_WB.linear();
  const Eigen::Vector3d p_WE = f.X_WE.translation();
  const Eigen::Vector3d p_BE_W = p_WE - f.X_WB.translation();
  UvmsJacobian J = UvmsJacobian::Zero(6, 6 + m);
  // Vehicle: pdot_E = R v_B + (R w_B) x p_BE_W; w_E = R w_B (+ joints).
  J.block<3, 3>(0, 0) = R_WB;
  J.block<3, 3>(0, 3) = -Skew(p_BE_W) * R_WB;
  J.block<3, 3>(3, 3) = R_WB;
  // Joint k turns about z_{k-1} through p_{k-1}.
  for (int k = 1; k <= m; ++k) {
    const Eigen::Isometry3d& X = f.X_Wk[static_cast<std::size_t>(k - 1)];
    const Eigen::Vector3d z = X.linear().col(2);
    J.block<3, 1>(0, 5 + k) = z.cross(p_WE - X.translation());
    J.block<3, 1>(3, 5 + k) = z;
  }
  return J;
}

UvmsJacobian GeometricJacobianDot(const ArmParams& params, const UvmsVector& q,
                                  const UvmsVector& zeta) {
  ThrowIfBad(params, zeta, true, "GeometricJacobianDot");
  const UvmsFrames f = ForwardKinematicsAllFrames(params, q);
  const int m = params.num_joints();
  const auto mu = static_cast<std::size_t>(m);
  const Eigen::Matrix3d R_WB = f.X_WB.linear();
  const Eigen::Vector3d p_WB = f.X_WB.translation();
  const Eigen::Vector3d v_WB_W = R_WB * zeta.head<3>();
  const Eigen::Vector3d w_WB_W = R_WB * zeta.segment<3>(3);

  // Velocity recursion over the frames, all in W. Frame 0 is fixed on the vehicle; the
  // origin p_{k-1} lies on joint k's axis, so it moves with link k-1 and with link k:
  //   w_k = w_{k-1} + z_{k-1} qdot_k,   pdot_k = pdot_{k-1} + w_k x (p_k - p_{k-1}).
  std::array<Eigen::Vector3d, kMaxArmJoints + 1> w_Wk;
  std::array<Eigen::Vector3d, kMaxArmJoints + 1> pdot_Wk;
  w_Wk[0] = w_WB_W;
  pdot_Wk[0] = v_WB_W + w_WB_W.cross(f.X_Wk[0].translation() - p_WB);
  for (int k = 1; k <= m; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const Eigen::Vector3d z_prev = f.X_Wk[ku - 1].linear().col(2);
    w_Wk[ku] = w_Wk[ku - 1] + z_prev * zeta(5 + k);
    pdot_Wk[ku] = pdot_Wk[ku - 1] +
                  w_Wk[ku].cross(f.X_Wk[ku].translation() - f.X_Wk[ku - 1].translation());
  }
  const Eigen::Vector3d p_WE = f.X_WE.translation();
  const Eigen::Vector3d& w_last = w_Wk[mu];
  const Eigen::Vector3d pdot_WE = pdot_Wk[mu] + w_last.cross(p_WE - f.X_Wk[mu].translation());

  // Vehicle columns: d/dt R = S(w) R; d/dt (-S(p_BE_W) R) = -S(pdot_E - pdot_B) R - S(p_BE_W) S(w) R.
  const Eigen::Matrix3d Rdot = Skew(w_WB_W) * R_WB;
  const Eigen::Vector3d p_BE_W = p_WE - p_WB;
  UvmsJacobian Jd = UvmsJacobian::Zero(6, 6 + m);
  Jd.block<3, 3>(0, 0) = Rdot;
  Jd.block<3, 3>(0, 3) = -Skew(pdot_WE - v_WB_W) * R_WB - Skew(p_BE_W) * Rdot;
  Jd.block<3, 3>(3, 3) = Rdot;
  // Joint columns: z_{k-1} rotates with frame k-1, zdot = w_{k-1} x z_{k-1}.
  for (int k = 1; k <= m; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const Eigen::Vector3d z = f.X_Wk[ku - 1].linear().col(2);
    const Eigen::Vector3d zdot = w_Wk[ku - 1].cross(z);
    const Eigen::Vector3d r = p_WE - f.X_Wk[ku - 1].translation();
    const Eigen::Vector3d rdot = pdot_WE - pdot_Wk[ku - 1];
    Jd.block<3, 1>(0, 5 + k) = zdot.cross(r) + z.cross(rdot);
    Jd.block<3, 1>(3, 5 + k) = zdot;
  }
  return Jd;
}

Matrix6d VehicleKinematicsJacobian(const Eigen::Vector3d& rpy) {
  ThrowIfNearGimbalLock(rpy(1), "VehicleKinematicsJacobian");
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = RotationFromRpy(rpy);
  J.bottomRightCorner<3, 3>() = EulerRateJacobianBody(rpy);
  return J;
}

}  // namespace math
}  // namespace uvms
