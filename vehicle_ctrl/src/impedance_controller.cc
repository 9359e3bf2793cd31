#include "uvms/ctrl/impedance_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "uvms/common/grasp.h"
#include "uvms/common/orientation_error.h"

namespace uvms::ctrl {
namespace {

void RequirePositive(const Vector6& v, const char* name) {
  for (int i = 0; i < 6; ++i) {
    if (!(v(i) > 0.0) || !std::isfinite(v(i))) {
      throw std::invalid_argument(std::string("impedance gains: ") + name + "[" +
                                  std::to_string(i) + "] must be a finite number > 0, got " +
                                  std::to_string(v(i)));
    }
  }
}

// Conditional integration: zero every component of *step that would not bring value closer to
// start (anti-windup, departure 9).
template <typename V>
void KeepStepsTowards(const V& start, const V& value, V* step) {
  for (Eigen::Index k = 0; k < step->size(); ++k) {
    const double from = value(k) - start(k);
    if (std::abs(from + (*step)(k)) >= std::abs(from)) (*step)(k) = 0.0;
  }
}

}  // namespace

ImpedanceController::ImpedanceController(const ImpedanceGains& g) : gains_(g) {
  RequirePositive(g.M_dO, "M_dO");
  RequirePositive(g.D_dO, "D_dO");
  RequirePositive(g.K_dO, "K_dO");
  RequirePositive(g.M_d, "M_d");
  RequirePositive(g.D_d, "D_d");
  RequirePositive(g.K_d, "K_d");
  RequirePositive(g.K, "K");
  RequirePositive(g.Gamma_d, "Gamma_d");
  for (int i = 0; i < kNumTheta; ++i) {
    if (!(g.Gamma(i) > 0.0)) throw std::invalid_argument("impedance gains: Gamma[" + std::to_string(i) + "] must be > 0");
    if (!(g.theta_min(i) <= g.theta_max(i))) throw std::invalid_argument("impedance gains: theta_min[" + std::to_string(i) + "] > theta_max");
  }
  for (int i = 0; i < kNumThetaD; ++i) {
    if (!(g.theta_d_min(i) <= g.theta_d_max(i))) throw std::invalid_argument("impedance gains: theta_d_min[" + std::to_string(i) + "] > theta_d_max");
  }
  if (!(g.force_cancellation_gain >= 0.0 && g.force_cancellation_gain <= 1.0)) {
    throw std::invalid_argument("impedance gains: force_cancellation_gain must be in [0, 1]");
  }
  // eq32: K_f = M_d^-1, K_g = K_f D_d, K_p = K_f K_d; F + Y = K_g, F Y = K_p (constant F, so the
  // paper's dF/dt + Y F = K_p reduces to F Y = K_p): F, Y are the roots of s^2 - K_g s + K_p.
  K_f_ = g.M_d.cwiseInverse();
  for (int i = 0; i < 6; ++i) {
    const double Kg = K_f_(i) * g.D_d(i), Kp = K_f_(i) * g.K_d(i);
    const double disc = Kg * Kg - 4.0 * Kp;
    if (disc < -1e-12 * Kg * Kg) {
      throw std::invalid_argument(
          "impedance gains: axis " + std::to_string(i) + ": K_g^2 = " + std::to_string(Kg * Kg) +
          " < 4 K_p = " + std::to_string(4 * Kp) +
          ", so F + Y = K_g, F Y = K_p has no real positive solution (the paper's M_d = D_d = "
          "K_d = I is such a case); raise D_d to at least 2 sqrt(M_d K_d)");
    }
    const double r = std::sqrt(std::max(0.0, disc));
    F_(i) = 0.5 * (Kg + r);
    Y_(i) = 0.5 * (Kg - r);
    if (Y_(i) <= 0.0) Y_(i) = F_(i) = 0.5 * Kg;  // double root
    if (g.F_smaller_root[static_cast<size_t>(i)]) std::swap(F_(i), Y_(i));
  }
  theta_ = g.theta0.cwiseMax(g.theta_min).cwiseMin(g.theta_max);
  theta_d_ = g.theta_d0.cwiseMax(g.theta_d_min).cwiseMin(g.theta_d_max);
}

Eigen::Matrix<double, 6, kNumTheta> ImpedanceController::Regressor(const Eigen::Vector3d& p_OE_W,
                                                                   const Eigen::Vector3d& w_O,
                                                                   const Vector6& v_r,
                                                                   const Vector6& vdot_r) {
  const Matrix6 J = math::GraspJacobian(p_OE_W);
  const Matrix6 Jdot = math::GraspJacobianDot(p_OE_W, w_O);
  const Vector6 vE = J * v_r;
  const Vector6 aE = J * vdot_r + Jdot * v_r;
  Eigen::Matrix<double, 6, kNumTheta> omega_E = Eigen::Matrix<double, 6, kNumTheta>::Zero();
  for (int i = 0; i < 3; ++i) {
    omega_E(i, i) = aE(i);                              // m_x, m_y, m_z
    omega_E(3 + i, 3) = aE(3 + i);                      // I (one rotational inertia)
    omega_E(i, 4 + i) = vE(i);                          // d_x, d_y, d_z (linear drag)
    omega_E(i, 7 + i) = std::abs(vE(i)) * vE(i);        // q_x, q_y, q_z (quadratic drag)
  }
  return J.transpose() * omega_E;
}

Matrix6 ImpedanceController::DisturbanceRegressor(const Eigen::Vector3d& p_OE_W) {
  return math::GraspJacobian(p_OE_W).transpose();
}

ImpedanceOutputs ImpedanceController::Step(const ImpedanceInputs& in, double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("ImpedanceController::Step: dt must be > 0");
  const ImpedanceGains& g = gains_;
  ImpedanceOutputs out;
  // e~_O and v~_O (eq. err_4 with the sign made current-minus-desired, docs/CONTROL.md).
  out.pose_error = math::PoseErrorCurrentMinusDesired(in.p_O, in.R_WO, in.p_d, in.R_d);
  const Vector6 v_err = in.v_O - in.v_d;
  // y_cmd: the desired object dynamics M_dO v~dot + D_dO v~ + K_dO e~ = 0.
  out.y_cmd = in.vdot_d - g.M_dO.cwiseInverse().cwiseProduct(g.D_dO.cwiseProduct(v_err) +
                                                              g.K_dO.cwiseProduct(out.pose_error));
  // desired_wrench: lambda^d_i = lambda^d_int,i - J_iO^-T (M_Oi y_cmd + C_Oi v + D_Oi v + g_Oi - lambda_ei).
  const Matrix6 J_inv_T = math::GraspJacobianInverseTranspose(in.p_OE_W);
  const Matrix6 J_T = math::GraspJacobian(in.p_OE_W).transpose();
  out.lambda_d = g.lambda_int - J_inv_T * (in.M_Oi * out.y_cmd + in.n_Oi - in.lambda_ei);
  // eq34 filter: fdot + Y f = K_f J_iO^T lambda^d_i, exact for an input held over dt.
  const Vector6 drive = K_f_.cwiseProduct(J_T * out.lambda_d);
  for (int i = 0; i < 6; ++i) {
    const double a = std::exp(-Y_(i) * dt);
    f_(i) = a * f_(i) + (1.0 - a) * drive(i) / Y_(i);
  }
  const Vector6 fdot = drive - Y_.cwiseProduct(f_);
  out.f = f_;
  // eq37: v_r = v_d - F e~ + f; its derivative with dF/dt = 0.
  out.v_r = in.v_d - F_.cwiseProduct(out.pose_error) + f_;
  out.vdot_r = in.vdot_d - F_.cwiseProduct(v_err) + fdot;
  // eq38: z = v_O - v_r (= eq35 with F e~ in place of the printed Fdot e~).
  out.z = in.v_O - out.v_r;
  // eq10a: u_i = -lambda_i + J_iO^-T [Omega theta_hat + Delta theta_hat_d - K z].
  const auto omega = Regressor(in.p_OE_W, in.v_O.tail<3>(), out.v_r, out.vdot_r);
  const Matrix6 delta = DisturbanceRegressor(in.p_OE_W);
  // K_i = J_iO^T diag(K_E) J_iO: positive definite as eq10a requires, with K_E given at the end
  // effector, so that an object rotation error is corrected by end-effector forces on the lever
  // arm l_i rather than by wrist torques (the wrist of a ~10 N m arm is the weak link).
  const Matrix6 J = math::GraspJacobian(in.p_OE_W);
  const Matrix6 K_i = J.transpose() * g.K.asDiagonal() * J;
  out.u = -g.force_cancellation_gain * in.lambda +
          J_inv_T * (omega * theta_ + delta * theta_d_ - K_i * out.z);
  // eq10b, eq10c with projection onto the bounds (keeps the estimates bounded). Anti-windup
  // (departure 9): while the actuators are saturated, a component takes its step only if the
  // step brings it closer to its initial value (conditional integration).
  Vector10 step = -dt * g.Gamma.cwiseProduct(omega.transpose() * out.z);
  Vector6 step_d = -dt * g.Gamma_d.cwiseProduct(delta.transpose() * out.z);
  if (!in.actuators_free) {
    KeepStepsTowards(g.theta0, theta_, &step);
    KeepStepsTowards(g.theta_d0, theta_d_, &step_d);
  }
  theta_ = (theta_ + step).cwiseMax(g.theta_min).cwiseMin(g.theta_max);
  theta_d_ = (theta_d_ + step_d).cwiseMax(g.theta_d_min).cwiseMin(g.theta_d_max);
  out.theta_norm = theta_.norm();
  out.theta_d_norm = theta_d_.norm();
  return out;
}

}  // namespace uvms::ctrl
