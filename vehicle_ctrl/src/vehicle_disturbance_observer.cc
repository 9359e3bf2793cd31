#include "uvms/ctrl/vehicle_disturbance_observer.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

namespace uvms::ctrl {
namespace {

using Vector6d = VehicleDisturbanceObserver::Vector6d;

// The current's force beyond the still-water drag: D(v) v - D(v_r) v_r, per body axis, with
// D(x) = Dl + Dq |x| (nominal linear + quadratic damping).
Eigen::Vector3d CurrentForce(const Eigen::Vector3d& Dl, const Eigen::Vector3d& Dq, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& vr) {
  return (Dl + Dq.cwiseProduct(v.cwiseAbs())).cwiseProduct(v) - (Dl + Dq.cwiseProduct(vr.cwiseAbs())).cwiseProduct(vr);
}

void Require(bool ok, const std::string& field, const char* what) {
  if (!ok) throw std::invalid_argument("VehicleDisturbanceObserver: " + field + " must be " + what);
}

template <typename Derived>
void RequireEach(const Eigen::MatrixBase<Derived>& x, const std::string& field, bool strictly_positive) {
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double v = x(j);
    const bool ok = std::isfinite(v) && (strictly_positive ? v > 0.0 : v >= 0.0);
    Require(ok, field + "(" + std::to_string(j) + ")", strictly_positive ? "finite and > 0" : "finite and >= 0");
  }
}

void Validate(const VehicleDisturbanceObserverConfig& c) {
  const VehicleNominalModel& m = c.vehicle;
  RequireEach(m.mass_diag_kg, "vehicle.mass_diag_kg", true);
  RequireEach(m.inertia_diag_kg_m2, "vehicle.inertia_diag_kg_m2", true);
  RequireEach(m.linear_damping, "vehicle.linear_damping", false);
  RequireEach(m.quadratic_damping, "vehicle.quadratic_damping", false);
  Require(std::isfinite(m.weight_mass_kg) && m.weight_mass_kg >= 0.0, "vehicle.weight_mass_kg", "finite and >= 0");
  Require(std::isfinite(m.volume_m3) && m.volume_m3 >= 0.0, "vehicle.volume_m3", "finite and >= 0");
  Require(m.cob_B_m.allFinite(), "vehicle.cob_B_m", "finite");
  Require(std::isfinite(m.water_density_kg_m3) && m.water_density_kg_m3 > 0.0, "vehicle.water_density_kg_m3",
          "finite and > 0");
  Require(std::isfinite(m.gravity_m_s2) && m.gravity_m_s2 > 0.0, "vehicle.gravity_m_s2", "finite and > 0");
  Require(m.known_force_W.allFinite(), "vehicle.known_force_W", "finite");
  Require(std::isfinite(c.rate_per_s) && c.rate_per_s >= 0.0, "rate_per_s", "finite and >= 0");
}

}  // namespace

VehicleDisturbanceObserver::VehicleDisturbanceObserver(VehicleDisturbanceObserverConfig config)
    : config_(std::move(config)) {
  Validate(config_);
}

Vector6d VehicleDisturbanceObserver::Residual(const VehicleDisturbanceObserverInputs& in,
                                              const Vector6d& nu_prev, double dt) const {
  const VehicleNominalModel& m = config_.vehicle;
  const Vector6d& nu = in.nu_B;
  const Eigen::Matrix3d& R_WB = in.R_WB;
  Vector6d Mdiag;
  Mdiag << m.mass_diag_kg, m.inertia_diag_kg_m2;
  const Eigen::Vector3d v = nu.head<3>(), w = nu.tail<3>();
  const Eigen::Vector3d Mv = Mdiag.head<3>().cwiseProduct(v), Mw = Mdiag.tail<3>().cwiseProduct(w);
  Vector6d coriolis;
  coriolis << w.cross(Mv), w.cross(Mw) + v.cross(Mv);
  const Vector6d damping = (m.linear_damping + m.quadratic_damping.cwiseProduct(nu.cwiseAbs())).cwiseProduct(nu);
  const Eigen::Vector3d fg = R_WB.transpose() * Eigen::Vector3d(0, 0, m.weight_mass_kg * m.gravity_m_s2);
  const Eigen::Vector3d fb =
      -R_WB.transpose() * Eigen::Vector3d(0, 0, m.water_density_kg_m3 * m.gravity_m_s2 * m.volume_m3);
  Vector6d restoring;  // Fossen's g(eta): minus the applied gravity and buoyancy
  restoring << -(fg + fb), -m.cob_B_m.cross(fb);
  return Mdiag.cwiseProduct(nu - nu_prev) / dt - in.tau_thr_B - in.tau_arm_B + coriolis + damping + restoring;
}

void VehicleDisturbanceObserver::UpdateCurrent(const VehicleDisturbanceObserverInputs& in,
                                               const Eigen::Vector3d& force_raw, double a, double dt) {
  const Eigen::Vector3d Dl = config_.vehicle.linear_damping.head<3>();
  const Eigen::Vector3d Dq = config_.vehicle.quadratic_damping.head<3>();
  const Eigen::Vector3d v = in.nu_B.head<3>();
  Eigen::Vector3d& vc = estimate_.current_W;
  Eigen::Vector3d& ac = estimate_.current_rate_W;
  // One Newton step per body axis on the residual, scaled by a: v_c moves towards the value
  // that explains the force residual. The velocity-dependent part of the compensation is then
  // evaluated at the present velocity (a low-passed force would cancel, with a lag, the extra
  // damping the current gives; that lag acts as negative damping on the team).
  const Eigen::Vector3d vr = v - in.R_WB.transpose() * vc;
  const Eigen::Vector3d model = CurrentForce(Dl, Dq, v, vr);
  const Eigen::Vector3d slope = Dl + 2.0 * Dq.cwiseProduct(vr.cwiseAbs().cwiseMax(kCurrentSlopeSpeed));
  const Eigen::Vector3d step_B = (force_raw - model).cwiseQuotient(slope.cwiseMax(1.0));
  const Eigen::Vector3d vc_before = vc;
  vc += a * (in.R_WB * step_B);
  if (vc.norm() > kMaxCurrentEstimate) vc *= kMaxCurrentEstimate / vc.norm();
  // The current's rate, low-passed at the observer's own rate. Its acceleration pushes a
  // carried object with (rho V + M_A) a_c, a quarter period ahead of the drag (departure 11).
  ac += a * ((vc - vc_before) / dt - ac);
}

const VehicleDisturbanceEstimate& VehicleDisturbanceObserver::Step(const VehicleDisturbanceObserverInputs& in,
                                                                   double dt) {
  const bool current = config_.model == VehicleDisturbanceModel::kCurrent;
  Vector6d& d_hat = estimate_.d_B;
  if (initialized_ && config_.rate_per_s > 0.0 && dt > 0.0) {
    const Vector6d d_raw = Residual(in, nu_prev_, dt);
    const double a = 1.0 - std::exp(-config_.rate_per_s * dt);
    if (current) {
      UpdateCurrent(in, d_raw.head<3>() - in.R_WB.transpose() * config_.vehicle.known_force_W, a, dt);
      d_hat.tail<3>() += a * (d_raw.tail<3>() - d_hat.tail<3>());
    } else {
      d_hat += a * (d_raw - d_hat);
    }
  }
  if (current && initialized_) {
    // The force the estimated current exerts beyond the still-water drag, at the present velocity.
    const Eigen::Vector3d Dl = config_.vehicle.linear_damping.head<3>();
    const Eigen::Vector3d Dq = config_.vehicle.quadratic_damping.head<3>();
    const Eigen::Vector3d v = in.nu_B.head<3>();
    Eigen::Vector3d vc = estimate_.current_W;
    if (config_.lead && config_.rate_per_s > 0.0) vc += estimate_.current_rate_W / config_.rate_per_s;
    d_hat.head<3>() = CurrentForce(Dl, Dq, v, v - in.R_WB.transpose() * vc) +
                      in.R_WB.transpose() * config_.vehicle.known_force_W;
  }
  nu_prev_ = in.nu_B;
  initialized_ = true;
  return estimate_;
}

}  // namespace uvms::ctrl
