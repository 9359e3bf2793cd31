#pragma once
/// The paper's decentralized adaptive impedance law for one robot (Sec. III.B), in object
/// coordinates: desired object dynamics (y_cmd), the desired wrench with internal forces
/// (desired_wrench), the filters F, Y and f_i (eq32-eq35), the reference velocity v_r (eq37),
/// the impedance error z_i (eq38), the control law (eq10a) and the adaptive laws
/// (eq10b, eq10c). Explicit state; Step(inputs, dt). No LCM, no clock.
///
/// Conventions (docs/CONTROL.md): generalized object velocity v_O = [pdot_O; w_O], both in W;
/// pose error e~ = [p_O - p_d; orientation error current-minus-desired] (= [p - p_d; -eps] with
/// the paper's eps of eq. err_4); wrenches [force; torque] in W. lambda_i is the F/T reading:
/// the wrench the OBJECT exerts on end effector i, about the grasp point, in W (eq6). u_i is the
/// wrench the robot's actuators apply at its end effector (eq. UVMS_task_space).
#include <array>

#include <Eigen/Core>

#include "uvms/common/eigen_types.h"

namespace uvms::ctrl {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector10 = Eigen::Matrix<double, 10, 1>;

/// Number of dynamic parameters theta_i (eq10b) and disturbance parameters theta_d,i (eq10c).
inline constexpr int kNumTheta = 10;
inline constexpr int kNumThetaD = 6;

struct ImpedanceGains {
  /// Desired object impedance for y_cmd [kg, kg m^2 | N s/m, N m s/rad | N/m, N m/rad].
  Vector6 M_dO = Vector6::Ones(), D_dO = Vector6::Constant(2.0), K_dO = Vector6::Ones();
  /// Desired robot impedance (w_i, eq32) -> K_f = M_d^-1, K_g = K_f D_d, K_p = K_f K_d, and
  /// F + Y = K_g, F Y = K_p (needs K_g^2 >= 4 K_p per axis for real F, Y;
  /// docs/CONTROL.md departure 5).
  Vector6 M_d = Vector6::Constant(100.0), D_d = Vector6::Constant(283.0),
          K_d = Vector6::Constant(200.0);
  /// Which root of s^2 - K_g s + K_p is F on each axis (the other is Y): the larger (false,
  /// the default) or the smaller (true). Both solve the paper's F + Y = K_g, F Y = K_p. F is
  /// the position gain of v_r (a stiffness K F in eq10a), Y the pole of the force filter f
  /// (eq34); the static compliance e = J^T lambda_d / K_d is the same either way.
  std::array<bool, 6> F_smaller_root{};
  /// eq10a gain: K_i = J_iO^T diag(K) J_iO, i.e. K is given at the end effector
  /// [N s/m, N m s/rad] (docs/CONTROL.md).
  Vector6 K = (Vector6() << 60, 60, 60, 5, 5, 5).finished();
  /// eq10b, eq10c adaptation gains (paper Table I: 10 I_10 and 10 I_6).
  Vector10 Gamma = Vector10::Constant(10.0);
  Vector6 Gamma_d = Vector6::Constant(10.0);
  /// Projection bounds of the estimates (kept bounded: docs/CONTROL.md).
  Vector10 theta_min = Vector10::Zero(), theta_max = Vector10::Constant(1e3);
  Vector6 theta_d_min = Vector6::Constant(-50.0), theta_d_max = Vector6::Constant(50.0);
  /// Initial estimates theta_hat(0), theta_hat_d(0).
  Vector10 theta0 = Vector10::Zero();
  Vector6 theta_d0 = Vector6::Zero();
  /// Gain on the measured-force cancellation -lambda_i of eq10a (the paper has 1; docs/CONTROL.md
  /// departure 8: at 10 Hz the internal-force mode then has an eigenvalue of exactly 1).
  double force_cancellation_gain = 0.5;
  /// Desired internal wrench lambda^d_int,i [N, N m] (W, at the grasp point).
  Vector6 lambda_int = Vector6::Zero();
};

/// Inputs of one control step.
struct ImpedanceInputs {
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();          ///< object CoM in W [m]
  Eigen::Matrix3d R_WO = Eigen::Matrix3d::Identity();     ///< object attitude
  Vector6 v_O = Vector6::Zero();                          ///< [pdot; w] in W
  Eigen::Vector3d p_d = Eigen::Vector3d::Zero();          ///< desired object position [m]
  Eigen::Matrix3d R_d = Eigen::Matrix3d::Identity();      ///< desired attitude
  Vector6 v_d = Vector6::Zero();                          ///< desired [pdot; w] in W
  Vector6 vdot_d = Vector6::Zero();                       ///< its time derivative
  Vector6 lambda = Vector6::Zero();                       ///< F/T reading in W (see file doc)
  Eigen::Vector3d p_OE_W = Eigen::Vector3d::Zero();       ///< l_i: grasp point from CoM, in W
  Matrix6 M_Oi = Matrix6::Identity();                     ///< c_i M_O (nominal), in W
  Vector6 n_Oi = Vector6::Zero();                         ///< c_i (C_O v + D_O v + g_O), in W
  Vector6 lambda_ei = Vector6::Zero();                    ///< estimate of c_i lambda_e (eq. external_estimate)
  /// Anti-windup: false when the actuators could not deliver the last u (the caller scaled it
  /// down). eq10b and eq10c then only take the part of their step that moves each estimate
  /// towards its initial value (conditional integration), never further out.
  bool actuators_free = true;
};

/// Outputs of one control step (also what <V>_CTRL reports).
struct ImpedanceOutputs {
  Vector6 u = Vector6::Zero();         ///< eq10a: actuator wrench at the end effector, W
  Vector6 z = Vector6::Zero();         ///< eq38
  Vector6 pose_error = Vector6::Zero();///< e~_O
  Vector6 v_r = Vector6::Zero();       ///< eq37
  Vector6 vdot_r = Vector6::Zero();
  Vector6 f = Vector6::Zero();         ///< filtered desired wrench (eq34 filter)
  Vector6 y_cmd = Vector6::Zero();
  Vector6 lambda_d = Vector6::Zero();  ///< desired_wrench, at the grasp point, W
  double theta_norm = 0.0;
  double theta_d_norm = 0.0;
};

class ImpedanceController {
 public:
  /// @throws std::invalid_argument naming the gain and axis when a gain is not positive, when
  ///         K_g^2 < 4 K_p on some axis (F, Y would not be real), or theta bounds are inverted.
  explicit ImpedanceController(const ImpedanceGains& gains);

  /// One sample: updates f, theta_hat, theta_hat_d over dt and returns the command.
  ImpedanceOutputs Step(const ImpedanceInputs& in, double dt);

  /// The regressor Omega_i (6 x 10) of eq10b at the reference motion, documented in
  /// docs/CONTROL.md: theta = [m_x m_y m_z I d_x d_y d_z q_x q_y q_z] of the robot seen at its
  /// end effector (masses per axis, one rotational inertia, linear and quadratic drag per axis;
  /// the net weight is a constant end-effector wrench, part of Delta_i theta_d,i),
  /// Omega_i = J_iO^T [diag(a_r,E,lin) | a_r,E,rot | diag(v_r,E,lin) | diag(|v| v)_r,E,lin] with
  /// v_r,E = J_iO v_r and a_r,E = J_iO vdot_r + Jdot_iO v_r.
  static Eigen::Matrix<double, 6, kNumTheta> Regressor(const Eigen::Vector3d& p_OE_W,
                                                       const Eigen::Vector3d& w_O,
                                                       const Vector6& v_r, const Vector6& vdot_r);
  /// Delta_i (6 x 6) of eq10c: a constant wrench at the end effector, J_iO^T.
  static Matrix6 DisturbanceRegressor(const Eigen::Vector3d& p_OE_W);

  const Vector10& theta_hat() const { return theta_; }
  const Vector6& theta_d_hat() const { return theta_d_; }
  const Vector6& F() const { return F_; }
  const Vector6& Y() const { return Y_; }
  const ImpedanceGains& gains() const { return gains_; }

 private:
  ImpedanceGains gains_;
  Vector6 K_f_, F_, Y_;
  Vector6 f_ = Vector6::Zero();
  Vector10 theta_;
  Vector6 theta_d_;
};

}  // namespace uvms::ctrl
