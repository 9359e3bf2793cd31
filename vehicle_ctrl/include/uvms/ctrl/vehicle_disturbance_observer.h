#pragma once

/// @file
/// Vehicle disturbance observer (not in the paper; docs/CONTROL.md departure 14): the role of
/// Delta_i theta_d,i for the vehicle's own unmodelled forces, chiefly the water current's drag.
///
/// Frames and units:
///  - B body frame of the vehicle (FRD), W world (NED). R_WB rotates B -> W.
///  - nu = [v; w]: body velocity [m/s] and body rate [rad/s], both in B.
///  - Wrenches [force (N); torque (N m)] in B, torque about the origin of B.
///  - The current v_c and its rate a_c are in W [m/s], [m/s^2].
///
/// Nominal vehicle model (VehicleNominalModel, Fossen's form, diagonal):
///   M nudot + C(nu) nu + D(nu) nu + g(R_WB) = tau_thr + tau_arm + d,
///   M = diag(m + X_u'.., I + K_p'..),  C(nu) nu = [w x M_v v; w x M_w w + v x M_v v],
///   D(nu) nu = (D_lin + D_quad |nu|) nu (element-wise),
///   g = -[f_g + f_b; r_b x f_b],  f_g = R_WB^T [0; 0; m_w g],  f_b = -R_WB^T [0; 0; rho g V],
/// with m_w the vehicle's weight mass (hull + ballast), V its displaced volume and r_b its
/// centre of buoyancy in B; tau_thr the wrench the thrusters achieved and tau_arm the arm's
/// reaction on the vehicle; d the unknown disturbance.
///
/// Residual at sample k (the interval [t_k-1, t_k] of length T that just ended):
///   d_raw,k = M (nu_k - nu_k-1) / T - tau_thr - tau_arm + C(nu_k) nu_k + D(nu_k) nu_k + g_k,
/// with tau_thr the wrench achieved over that interval and tau_arm the mean reaction over it
/// (the F/T reading of sample k). With the discrete gain a = 1 - exp(-rate T):
///  - model kWrench: d_k = d_k-1 + a (d_raw,k - d_k-1), all six axes: the exact discretisation of
///    the first-order low-pass ddot = rate (d_raw - d) for d_raw held over T;
///  - model kCurrent (the default): torques as above; forces are explained by a current v_c
///    (W) through the nominal drag. Per body axis, with v_r = v - R_WB^T v_c,
///      F_c(v, v_r) = D(v) v - D(v_r) v_r   (the current's force beyond the still-water drag),
///      s = D_lin + 2 D_quad max(|v_r|, kCurrentSlopeSpeed)   (Newton slope dF_c/dv_c),
///      v_c <- v_c + a R_WB ((d_raw,force - f_k - F_c) / max(s, 1)),  |v_c| <= kMaxCurrentEstimate,
///      a_c <- a_c + a ((v_c,k - v_c,k-1) / T - a_c),
///    with f_k = R_WB^T known_force_W (the arm's net weight); the force estimate is
///    F_c evaluated at the present velocity with the new v_c (with `lead`, at v_c + a_c / rate),
///    plus f_k.
/// For a constant disturbance and a model that matches the vehicle, d_raw = d exactly and the
/// estimate (kWrench, or kCurrent on the torques) converges as e^{-rate t}.
///
/// Explicit state; time enters only through Step's dt. Eigen only.

#include <Eigen/Core>

namespace uvms::ctrl {

/// Nominal parameters of the vehicle hull (vehicle_model of the scenario).
struct VehicleNominalModel {
  /// Rigid-body mass plus added mass per body axis (m + X_u', m + Y_v', m + Z_w') [kg], > 0.
  Eigen::Vector3d mass_diag_kg = Eigen::Vector3d::Constant(20.0);
  /// Inertia plus added inertia about the body axes (I + K_p', ...) [kg m^2], > 0.
  Eigen::Vector3d inertia_diag_kg_m2 = Eigen::Vector3d::Constant(0.4);
  /// Mass that weighs: hull plus ballast [kg], >= 0.
  double weight_mass_kg = 13.5;
  /// Displaced volume [m^3], >= 0.
  double volume_m3 = 0.0134;
  /// Centre of buoyancy in B [m].
  Eigen::Vector3d cob_B_m = Eigen::Vector3d(0.0, 0.0, -0.01);
  /// Linear damping on nu: [N s/m] x3, [N m s/rad] x3, >= 0.
  Eigen::Matrix<double, 6, 1> linear_damping = Eigen::Matrix<double, 6, 1>::Zero();
  /// Quadratic damping on nu: [N s^2/m^2] x3, [N m s^2/rad^2] x3, >= 0.
  Eigen::Matrix<double, 6, 1> quadratic_damping = Eigen::Matrix<double, 6, 1>::Zero();
  double water_density_kg_m3 = 1027.0;  ///< rho [kg/m^3], > 0
  double gravity_m_s2 = 9.81;           ///< g [m/s^2], > 0
  /// A known force on the hull [N] in W, beyond the hull's own model: the arm's net weight in
  /// water (its links' mass minus displaced water, times g, along +z_W). With the `current`
  /// model it is taken out of the force residual before the current is fitted and added back
  /// to the estimate, so that it is compensated but not read as a vertical current (which a
  /// follower would then carry over to the object's drag, departure 11).
  Eigen::Vector3d known_force_W = Eigen::Vector3d::Zero();
};

/// How the observer explains the body forces (torques are always low-passed).
enum class VehicleDisturbanceModel {
  kCurrent,  ///< a water current through the nominal drag (scenario: `current`)
  kWrench,   ///< a low-passed force (scenario: `wrench`)
};

struct VehicleDisturbanceObserverConfig {
  VehicleNominalModel vehicle;
  /// Bandwidth of the first-order update [1/s], >= 0; 0 disables the update (the estimate
  /// then stays at zero, or at the force of a zero current in kCurrent, which is zero).
  double rate_per_s = 1.0;
  VehicleDisturbanceModel model = VehicleDisturbanceModel::kCurrent;
  /// kCurrent only: compensate the estimate's lag. The update is first order at rate_per_s, so
  /// a current that changes at a_c is estimated about a_c / rate_per_s behind; with `lead` the
  /// compensation is evaluated at the current predicted over that lag, v_c + a_c / rate_per_s
  /// (docs/CONTROL.md, departure 14). v_c itself (`current_W`) is not changed.
  bool lead = false;
};

/// One sample of what the observer reads.
struct VehicleDisturbanceObserverInputs {
  /// nu_k = [v; w], body velocity [m/s] and rate [rad/s] at this sample, in B.
  Eigen::Matrix<double, 6, 1> nu_B = Eigen::Matrix<double, 6, 1>::Zero();
  /// Attitude at this sample (rotation B -> W).
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  /// The wrench the thrusters achieved over the interval that just ended, in B [N; N m].
  Eigen::Matrix<double, 6, 1> tau_thr_B = Eigen::Matrix<double, 6, 1>::Zero();
  /// The arm's reaction on the vehicle, mean over that interval, in B [N; N m].
  Eigen::Matrix<double, 6, 1> tau_arm_B = Eigen::Matrix<double, 6, 1>::Zero();
};

/// What the observer estimates after a sample.
struct VehicleDisturbanceEstimate {
  /// d_hat: the disturbance wrench on the vehicle, in B [N; N m] (subtract it from the
  /// thruster request to cancel it).
  Eigen::Matrix<double, 6, 1> d_B = Eigen::Matrix<double, 6, 1>::Zero();
  /// v_c estimate, in W [m/s] (kCurrent; zero in kWrench).
  Eigen::Vector3d current_W = Eigen::Vector3d::Zero();
  /// a_c estimate, the low-passed rate of v_c, in W [m/s^2] (kCurrent; zero in kWrench).
  Eigen::Vector3d current_rate_W = Eigen::Vector3d::Zero();
};

/// The observer of the file comment.
class VehicleDisturbanceObserver {
 public:
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  /// Bound of the current estimate [m/s]: far above any current a work-class vehicle operates in.
  static constexpr double kMaxCurrentEstimate = 3.0;
  /// Smallest relative water speed at which the Newton slope is taken [m/s]: on an axis
  /// without linear damping the slope at v_r = 0 is 0, and a Newton step there would turn a
  /// few newtons of residual into metres per second.
  static constexpr double kCurrentSlopeSpeed = 0.1;

  /// @throws std::invalid_argument naming the field if a value is not finite, rate_per_s < 0,
  ///   a mass or inertia entry is <= 0, a damping entry, weight_mass_kg or volume_m3 is < 0,
  ///   or the water density or gravity is <= 0.
  explicit VehicleDisturbanceObserver(VehicleDisturbanceObserverConfig config);

  /// Takes sample k. The first call only stores nu (there is no interval yet) and returns the
  /// zero estimate. Later calls: @p dt [s] is the length of the interval that just ended
  /// (time since the previous call); the update of the file comment runs if rate_per_s > 0
  /// and dt > 0 (otherwise only the kCurrent force is re-evaluated at the present velocity).
  /// Preconditions (unchecked): finite inputs, R_WB a rotation.
  const VehicleDisturbanceEstimate& Step(const VehicleDisturbanceObserverInputs& in, double dt);

  /// The estimate after the last Step (zero before the first).
  const VehicleDisturbanceEstimate& estimate() const { return estimate_; }
  bool initialized() const { return initialized_; }
  const VehicleDisturbanceObserverConfig& config() const { return config_; }

  /// d_raw,k of the file comment for nu_prev = nu_k-1 [N; N m], in B: the disturbance that
  /// explains the measured change of velocity under the nominal model.
  Vector6d Residual(const VehicleDisturbanceObserverInputs& in, const Vector6d& nu_prev,
                    double dt) const;

 private:
  // The kCurrent update of v_c and a_c from the force residual, with gain a over dt.
  void UpdateCurrent(const VehicleDisturbanceObserverInputs& in, const Eigen::Vector3d& force_residual,
                     double a, double dt);

  VehicleDisturbanceObserverConfig config_;
  bool initialized_ = false;
  Vector6d nu_prev_ = Vector6d::Zero();  // nu at the last sample, B [m/s; rad/s]
  VehicleDisturbanceEstimate estimate_;  // d_hat (B), v_c and a_c (W)
};

}  // namespace uvms::ctrl
