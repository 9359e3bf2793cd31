#include "uvms/ctrl/momentum_observer.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "uvms/common/grasp.h"
#include "error_text.h"

namespace uvms {
namespace ctrl {
namespace {

using detail::Num;

using detail::ThrowField;

void CheckVector(const Eigen::VectorXd& v, const char* who, const char* field, bool positive) {
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    const double x = v(j);
    if (!std::isfinite(x) || (positive ? x <= 0.0 : x < 0.0)) {
      ThrowField(who, std::string(field) + "(" + std::to_string(j) + ")",
                 "is " + Num(x) + "; must be finite and " + (positive ? "> 0" : ">= 0"));
    }
  }
}

// The body velocity nu = T^T v = [u; w] in O.
struct BodyState {
  Eigen::Vector3d u;  // CoM velocity in O [m/s]
  Eigen::Vector3d w;  // angular velocity in O [rad/s]
  Eigen::Vector3d P;  // linear momentum (rigid body + added mass) in O [N s]
  Eigen::Vector3d L;  // angular momentum about the CoM in O [N m s]
};

Eigen::Vector3d LinearInertia(const ObjectNominalModel& model) {
  return Eigen::Vector3d::Constant(model.mass_kg) + model.added_mass_O.head<3>();
}

Eigen::Vector3d AngularInertia(const ObjectNominalModel& model) {
  return model.inertia_O_kg_m2 + model.added_mass_O.tail<3>();
}

BodyState ToBody(const ObjectNominalModel& model, const Vector6d& v_O,
                 const Eigen::Matrix3d& R_WO) {
  BodyState s;
  s.u = R_WO.transpose() * v_O.head<3>();
  s.w = R_WO.transpose() * v_O.tail<3>();
  s.P = LinearInertia(model).cwiseProduct(s.u);
  s.L = AngularInertia(model).cwiseProduct(s.w);
  return s;
}

// T D_b(nu) nu + g_W [N; N m], in W.
Vector6d DampingAndRestoringW(const ObjectNominalModel& model, const BodyState& s,
                              const Eigen::Matrix3d& R_WO) {
  Vector6d nu;
  nu << s.u, s.w;
  const Vector6d d_b = (model.linear_damping_O +
                        model.quadratic_damping_O.cwiseProduct(nu.cwiseAbs()))
                           .cwiseProduct(nu);
  Vector6d out;
  out.head<3>() = R_WO * d_b.head<3>();
  out.tail<3>() = R_WO * d_b.tail<3>();
  out(2) -= model.net_weight_N;  // g_W = [0, 0, -net_weight; 0, 0, 0]
  return out;
}

void CheckRotation(const Eigen::Matrix3d& R_WO, const char* who) {
  if (!R_WO.allFinite()) {
    throw std::invalid_argument(std::string(who) + ": R_WO has a non-finite entry.");
  }
  const double err =
      (R_WO.transpose() * R_WO - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > MomentumObserver::kRotationTolerance || R_WO.determinant() <= 0.0) {
    throw std::invalid_argument(std::string(who) + ": R_WO is not a rotation (max |R^T R - I| = " +
                                Num(err) + ", det = " + Num(R_WO.determinant()) +
                                "); pass the object attitude R_WO (O -> W), orthonormalised.");
  }
}

void CheckVelocity(const Vector6d& v_O, const char* who) {
  if (!v_O.allFinite()) {
    throw std::invalid_argument(std::string(who) +
                                ": v_O = [pdot_O; omega_O] (W) has a non-finite entry.");
  }
}

// K_mu(j) * dt < 2 for every axis; @p what names where dt came from.
void CheckGainTimesStep(const Vector6d& k_mu, double dt, const std::string& who,
                        const std::string& what) {
  for (int j = 0; j < 6; ++j) {
    const double kdt = k_mu(j) * dt;
    if (!(kdt < MomentumObserver::kMaxGainTimesStep)) {
      throw std::invalid_argument(
          who + ": K_mu(" + std::to_string(j) + ") * dt = " + Num(k_mu(j)) + " 1/s * " +
          Num(dt) + " s (" + what + ") = " + Num(kdt) +
          " >= 2: the discrete momentum observer needs K_mu dt < 2 (docs/CONTROL.md departure 12) and "
          "should keep it well below 1 (default K_mu = 3 1/s at dt = 0.1 s). Lower "
          "momentum_observer.k_mu or the control period.");
    }
  }
}

}  // namespace

void ValidateObjectNominalModel(const ObjectNominalModel& model, const char* who) {
  const std::string w(who);
  if (!std::isfinite(model.mass_kg) || model.mass_kg <= 0.0) {
    ThrowField(w, "mass_kg", "is " + Num(model.mass_kg) + "; must be finite and > 0");
  }
  CheckVector(model.inertia_O_kg_m2, who, "inertia_O_kg_m2", true);
  CheckVector(model.added_mass_O, who, "added_mass_O", false);
  CheckVector(model.linear_damping_O, who, "linear_damping_O", false);
  CheckVector(model.quadratic_damping_O, who, "quadratic_damping_O", false);
  if (!std::isfinite(model.net_weight_N)) {
    ThrowField(w, "net_weight_N", "is " + Num(model.net_weight_N) + "; must be finite");
  }
}

Matrix6d ObjectInertiaW(const ObjectNominalModel& model, const Eigen::Matrix3d& R_WO) {
  Matrix6d M = Matrix6d::Zero();
  M.topLeftCorner<3, 3>() = R_WO * LinearInertia(model).asDiagonal() * R_WO.transpose();
  M.bottomRightCorner<3, 3>() = R_WO * AngularInertia(model).asDiagonal() * R_WO.transpose();
  return M;
}

Vector6d ObjectMomentumW(const ObjectNominalModel& model, const Vector6d& v_O,
                         const Eigen::Matrix3d& R_WO) {
  const BodyState s = ToBody(model, v_O, R_WO);
  Vector6d mu;
  mu << R_WO * s.P, R_WO * s.L;  // mu = T M_b nu = M_O v_O
  return mu;
}

Vector6d ObjectBiasW(const ObjectNominalModel& model, const Vector6d& v_O,
                     const Eigen::Matrix3d& R_WO) {
  const BodyState s = ToBody(model, v_O, R_WO);
  // n_O = T [w x P - M_lin (w x u); w x L + u x P] + T D_b nu + g_W (header comment).
  const Eigen::Vector3d lin = s.w.cross(s.P) - LinearInertia(model).cwiseProduct(s.w.cross(s.u));
  const Eigen::Vector3d ang = s.w.cross(s.L) + s.u.cross(s.P);
  Vector6d n;
  n << R_WO * lin, R_WO * ang;
  return n + DampingAndRestoringW(model, s, R_WO);
}

Vector6d ObjectCurrentWrenchW(const ObjectNominalModel& model, const Vector6d& v_O,
                              const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& v_c_W) {
  Vector6d v_rel = v_O;
  v_rel.head<3>() -= v_c_W;
  return ObjectBiasW(model, v_O, R_WO) - ObjectBiasW(model, v_rel, R_WO);
}

Vector6d ObjectMomentumRateBiasW(const ObjectNominalModel& model, const Vector6d& v_O,
                                 const Eigen::Matrix3d& R_WO) {
  const BodyState s = ToBody(model, v_O, R_WO);
  // h = [0; pdot_W x (R P)] + T D_b nu + g_W: mudot = tau_W - h (header comment).
  Vector6d h = Vector6d::Zero();
  h.tail<3>() = v_O.head<3>().cross(R_WO * s.P);
  return h + DampingAndRestoringW(model, s, R_WO);
}

MomentumObserver::MomentumObserver(MomentumObserverConfig config) : config_(std::move(config)) {
  const char* who = "MomentumObserverConfig";
  ValidateObjectNominalModel(config_.object, "MomentumObserverConfig.object");
  const double c = config_.load_share;
  if (!std::isfinite(c) || c <= 0.0 || c > 1.0) {
    ThrowField(who, "load_share", "c_i = " + Num(c) + "; must be in (0, 1] (paper eq. C_I)");
  }
  CheckVector(config_.k_mu, who, "k_mu", true);
  const double T = config_.sample_period_s;
  if (!std::isfinite(T) || T <= 0.0) {
    ThrowField(who, "sample_period_s", "is " + Num(T) + "; must be finite and > 0");
  }
  CheckGainTimesStep(config_.k_mu, T, who, "dt = sample_period_s");
}

void MomentumObserver::Reset(const Vector6d& v_O, const Eigen::Matrix3d& R_WO, double t0) {
  const char* who = "MomentumObserver::Reset";
  CheckVelocity(v_O, who);
  CheckRotation(R_WO, who);
  if (!std::isfinite(t0)) {
    throw std::invalid_argument(std::string(who) + ": t0 = " + Num(t0) + " is not finite.");
  }
  const double c = config_.load_share;
  mu0_ = c * ObjectMomentumW(config_.object, v_O, R_WO);
  h_prev_ = c * ObjectMomentumRateBiasW(config_.object, v_O, R_WO);
  integral_.setZero();
  zeta_.setZero();  // eq. momen_obj at t = t0
  t_ = t0;
  initialized_ = true;
}

Vector6d MomentumObserver::Step(const Vector6d& v_O, const Eigen::Matrix3d& R_WO, double dt) {
  const char* who = "MomentumObserver::Step";
  if (!initialized_) {
    throw std::logic_error(std::string(who) + ": called before Reset(v_O, R_WO, t0).");
  }
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument(std::string(who) + ": dt = " + Num(dt) +
                                " s; must be finite and > 0.");
  }
  CheckGainTimesStep(config_.k_mu, dt, who, "this step");
  CheckVelocity(v_O, who);
  CheckRotation(R_WO, who);

  const double c = config_.load_share;
  const Vector6d mu = c * ObjectMomentumW(config_.object, v_O, R_WO);  // mu_i = M_Oi v_O
  const Vector6d h = c * ObjectMomentumRateBiasW(config_.object, v_O, R_WO);
  const Vector6d h_trapezoid = 0.5 * dt * (h_prev_ + h);
  // eq. momen_obj, trapezoid rule, implicit in zeta_k, solved per axis (header comment):
  //   zeta_k = K (mu_k - mu_0 + I_{k-1} + dt/2 (h_{k-1} + h_k) - dt/2 zeta_{k-1})
  //            / (1 + K dt/2).
  const Vector6d& K = config_.k_mu;
  const Vector6d rhs = mu - mu0_ + integral_ + h_trapezoid - 0.5 * dt * zeta_;
  const Vector6d zeta =
      (K.cwiseProduct(rhs).array() / (1.0 + 0.5 * dt * K.array())).matrix();
  integral_ += h_trapezoid - 0.5 * dt * (zeta_ + zeta);
  zeta_ = zeta;
  h_prev_ = h;
  t_ += dt;
  return zeta_;
}

Vector6d ExternalWrenchEstimate(const Vector6d& zeta_i, const Vector6d& lambda_i_at_O) {
  // eq. external_estimate with lambda_i = wrench of the object on end effector i.
  return zeta_i + lambda_i_at_O;
}

Vector6d ExternalWrenchEstimate(const Vector6d& zeta_i, const Vector6d& lambda_i_W,
                                const Eigen::Vector3d& p_OE_W) {
  return ExternalWrenchEstimate(zeta_i, math::GraspJacobian(p_OE_W).transpose() * lambda_i_W);
}

}  // namespace ctrl
}  // namespace uvms
