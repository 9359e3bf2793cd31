#pragma once

/// @file
/// Object-momentum observer of the paper's section III.B (eq. obj_ci, momen_obj, lowpass,
/// external_estimate), after De Luca's generalized-momentum residual: UVMS i estimates its
/// share c_i of the total wrench acting on the object, and from it (with its own F/T reading)
/// its share c_i lambda_e of the unknown external disturbance, from the object's velocity only
/// (no acceleration).
///
/// Frames and conventions (project, docs/CONTROL.md):
///  - W world (NED), O object frame with origin at the object's centre of mass (CoM).
///  - v_O = [pdot_O (m/s); omega_O (rad/s)], BOTH expressed in W (the grasp Jacobians of
///    uvms/common/grasp.h use the same velocity).
///  - Wrenches [force (N); torque (N m)] in W, torque about the CoM unless named otherwise.
///
/// Nominal object model (ObjectNominalModel): a rigid body with diagonal rigid-body inertia
/// about the CoM and diagonal added mass, both in O, linear + quadratic damping on the body
/// velocity, and a net weight along +z_W. The centre of buoyancy is taken at the CoM (no
/// restoring torque) and damping acts on the velocity through the water, not relative to the
/// current: both remainders, like currents, end up in lambda_e.
///
/// Dynamics, derived in body coordinates and mapped to W. With T = blockdiag(R_WO, R_WO),
/// nu = T^T v_O = [u; w] (CoM velocity and angular velocity in O), M_b = diag(m + X_u..,
/// I + K_p..) (6x6, diagonal), P = M_b,lin u and L = M_b,ang w (linear and angular momentum
/// in O, including added mass), Kirchhoff's equations for a body with added mass are
///   M_b nudot + C_b(nu) nu + D_b(nu) nu + g_b = tau_b,
///   C_b(nu) nu = [w x P; w x L + u x P],                      (Fossen's C_RB + C_A)
///   D_b(nu) nu = (D_lin + D_quad |nu|) nu (element-wise),  g_b = T^T g_W,
///   g_W = [0, 0, -net_weight; 0, 0, 0]  (the hydrostatic force +net_weight z_W moved to the
///   left-hand side; NED: positive net weight pulls down),
/// where tau_b is the total wrench of everything not modelled (robots + lambda_e) in O.
/// World-frame form (what the controller uses). From nu = T^T v and Rdot = R S(w):
/// d/dt T^T v = T^T vdot + [-w x u; 0], so with M_O = T M_b T^T:
///   M_O vdot + n_O(v, R) = tau_W,                                           (obj_dyn_b)
///   n_O = T (M_b [-w x u; 0] + C_b nu + D_b nu + g_b)     ("C_O v + D_O v + g_O")
///       = T [w x P - M_b,lin (w x u); w x L + u x P] + T D_b nu + g_W.
/// (For M_b,lin = m I the linear Coriolis term vanishes: the CoM obeys m pddot = f.)
/// World-frame momentum mu = M_O v = T M_b nu = [R P; R L]. Differentiating,
///   d/dt (R P) = R (Pdot + w x P),   d/dt (R L) = R (Ldot + w x L),
/// and substituting Kirchhoff's equations,
///   mudot = tau_W - h(v, R),   h = [0; pdot_W x (R P)] + T D_b nu + g_W.
/// So h = n_O - Mdot_O v ("C_O v - Mdot_O v + D_O v + g_O"): the paper's integrand C_O v + D_O v
/// + g_O is exact only for a constant M_O; with the attitude-dependent world-frame M_O(R) the
/// term is h. Only the Munk moment pdot x (R P) survives (zero without anisotropic added mass).
///
/// Observer (eq. momen_obj with mu_i = c_i mu, h_i = c_i h, K = diag(k_mu)):
///   zeta_i(t) = K (mu_i(t) - mu_i(t0) + int_{t0}^{t} (h_i - zeta_i) dtau),   zeta_i(t0) = 0,
/// so zetadot_i = K (c_i tau_W - zeta_i): a first-order low-pass of c_i times the total
/// wrench (eq. lowpass), time constant 1/k_mu per axis. The paper's eq. momen_obj omits
/// -mu_i(t0); without it zeta_i(t0) = K mu_i(t0) != 0 for a moving object.
/// Discretisation at the samples t_k (trapezoid rule over each step, implicit in zeta):
///   I_k = I_{k-1} + dt/2 (h_{k-1} + h_k) - dt/2 (zeta_{k-1} + zeta_k),
///   zeta_k = K (mu_k - mu_0 + I_k)
///   => zeta_k = K (mu_k - mu_0 + I_{k-1} + dt/2 (h_{k-1} + h_k) - dt/2 zeta_{k-1})
///               / (1 + K dt/2)       (per axis, closed form),
/// i.e. zeta_k = p zeta_{k-1} + K/(1 + K dt/2) (Delta mu + trapezoid of h) with the pole
/// p = (1 - K dt/2)/(1 + K dt/2) (Tustin): |p| < 1 for every K dt > 0, so the update is
/// unconditionally stable, and Delta mu is the measured momentum change (exact), so a constant
/// wrench is recovered exactly in steady state. An explicit-Euler discretisation would have the
/// pole 1 - K dt and need K dt < 2 (docs/CONTROL.md departure 12); here K dt >= 2 still gives p <= 0, an
/// estimate that alternates sign each sample, so K dt >= 2 is refused all the same and K dt
/// should stay well below 1 (default 3 1/s x 0.1 s = 0.3: p = 0.739 vs exp(-0.3) = 0.741).

#include <Eigen/Core>

namespace uvms {
namespace ctrl {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Nominal dynamic parameters of the object (from the object config; "known only nominally").
struct ObjectNominalModel {
  double mass_kg{1.0};  ///< rigid-body mass m [kg], > 0
  /// Rigid-body inertia about the CoM, diagonal in O (Ixx, Iyy, Izz) [kg m^2], each > 0.
  Eigen::Vector3d inertia_O_kg_m2{Eigen::Vector3d::Ones()};
  /// Added mass, diagonal in O: (X_u', Y_v', Z_w') [kg], (K_p', M_q', N_r') [kg m^2], >= 0,
  /// positive = extra inertia (Fossen's -X_udot etc.), about the CoM.
  Vector6d added_mass_O{Vector6d::Zero()};
  /// Linear damping on nu (in O): [N s/m] x3, [N m s/rad] x3, >= 0.
  Vector6d linear_damping_O{Vector6d::Zero()};
  /// Quadratic damping on nu (in O): [N s^2/m^2] x3, [N m s^2/rad^2] x3, >= 0.
  Vector6d quadratic_damping_O{Vector6d::Zero()};
  /// Net weight m g - rho g V along +z_W (down, NED) [N]; negative = positively buoyant.
  double net_weight_N{0.0};
};

/// Parameters of MomentumObserver.
struct MomentumObserverConfig {
  ObjectNominalModel object;  ///< nominal object model M_O, C_O, D_O, g_O
  /// Load-sharing coefficient c_i [-], in (0, 1] (paper eq. C_I: 1/(N+1)).
  double load_share{1.0};
  /// Observer gain K_mu, diagonal [1/s], each > 0: the bandwidth of eq. lowpass per axis.
  Vector6d k_mu{Vector6d::Constant(3.0)};
  /// The control period the observer will be stepped with [s], > 0; K_mu(j) * it < 2 is
  /// checked at construction (every Step re-checks with its own dt). Paper: 0.1 s.
  double sample_period_s{0.1};
};

/// Throws std::invalid_argument naming the field (prefix @p who) if a value of @p model is
/// not finite, mass or an inertia is <= 0, or an added mass or damping entry is < 0.
void ValidateObjectNominalModel(const ObjectNominalModel& model, const char* who);

/// World-frame inertia M_O = T M_b T^T [kg, kg m^2] (rigid body + added mass, about the CoM).
/// @p R_WO object attitude (rotation O -> W). Preconditions (unchecked): valid model, R_WO a
/// rotation.
Matrix6d ObjectInertiaW(const ObjectNominalModel& model, const Eigen::Matrix3d& R_WO);

/// World-frame momentum mu = M_O v_O [N s; N m s] (file comment). @p v_O = [pdot; omega] in W.
Vector6d ObjectMomentumW(const ObjectNominalModel& model, const Vector6d& v_O,
                         const Eigen::Matrix3d& R_WO);

/// n_O = C_O v + D_O v + g_O in W [N; N m about the CoM], such that M_O vdot + n_O = tau_W is
/// the Newton-Euler equation with added mass for the world-frame velocity (file comment).
/// The impedance law's eq. desired_wrench needs exactly this term (times c_i).
Vector6d ObjectBiasW(const ObjectNominalModel& model, const Vector6d& v_O,
                     const Eigen::Matrix3d& R_WO);

/// The wrench of a uniform water current @p v_c_W (W) [m/s] on the object, in W about the CoM
/// [N; N m]: n_O(v_O) - n_O(v_O - [v_c; 0]), the difference between the hydrodynamic bias at
/// the velocity through the water and at the velocity over ground (the restoring part cancels).
/// Zero for v_c = 0. A follower carries c_i of its negative as a feed-forward (docs/CONTROL.md,
/// departure 11).
Vector6d ObjectCurrentWrenchW(const ObjectNominalModel& model, const Vector6d& v_O,
                              const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& v_c_W);

/// h = n_O - Mdot_O v_O in W [N; N m]: d/dt (M_O v_O) = tau_W - h (file comment). The
/// observer's integrand.
Vector6d ObjectMomentumRateBiasW(const ObjectNominalModel& model, const Vector6d& v_O,
                                 const Eigen::Matrix3d& R_WO);

/// The momentum observer of eq. momen_obj for UVMS i, discretised as in the file comment.
/// Explicit state; time enters only through Reset's t0 and Step's dt.
class MomentumObserver {
 public:
  /// Largest |R^T R - I| entry accepted for R_WO [-].
  static constexpr double kRotationTolerance = 1e-6;
  /// The discrete observer requires K_mu(j) * dt < kMaxGainTimesStep [-] (docs/CONTROL.md departure 12).
  static constexpr double kMaxGainTimesStep = 2.0;

  /// @throws std::invalid_argument naming the field if the model is invalid
  ///   (ValidateObjectNominalModel), load_share is not in (0, 1], a k_mu entry is not finite
  ///   and > 0, sample_period_s is not finite and > 0, or k_mu(j) * sample_period_s >= 2
  ///   (the message names K_mu and dt).
  explicit MomentumObserver(MomentumObserverConfig config);

  /// Starts the observer at time @p t0 [s] with the object's velocity @p v_O (W) and attitude
  /// @p R_WO: mu_i(t0) is stored, the integral cleared and zeta_i(t0) = 0.
  /// @throws std::invalid_argument if v_O or t0 is not finite or R_WO is not a rotation
  ///   (kRotationTolerance, det > 0). Strong guarantee.
  void Reset(const Vector6d& v_O, const Eigen::Matrix3d& R_WO, double t0);

  /// Advances by @p dt [s] to the new sample (v_O in W, R_WO) and returns zeta_i
  /// [force (N) in W; torque about the CoM (N m) in W], the estimate of c_i times the total
  /// wrench on the object (robots + external), i.e. c_i (M_O vdot + C_O v + D_O v + g_O).
  /// @throws std::logic_error before the first Reset; std::invalid_argument if dt is not
  ///   finite and > 0, k_mu(j) * dt >= 2 (the message names K_mu and dt), v_O is not finite or
  ///   R_WO is not a rotation. Strong guarantee: on a throw the state is unchanged.
  Vector6d Step(const Vector6d& v_O, const Eigen::Matrix3d& R_WO, double dt);

  /// zeta_i at the last sample (0 right after Reset) [N; N m], in W.
  const Vector6d& zeta() const { return zeta_; }
  /// Time of the last sample [s] (t0 + sum of dt).
  double time() const { return t_; }
  bool initialized() const { return initialized_; }
  const MomentumObserverConfig& config() const { return config_; }

 private:
  MomentumObserverConfig config_;
  bool initialized_{false};
  double t_{0.0};                      // [s]
  Vector6d mu0_{Vector6d::Zero()};     // c_i mu(t0) [N s; N m s]
  Vector6d integral_{Vector6d::Zero()};  // I_k = int (h_i - zeta_i) [N s; N m s]
  Vector6d h_prev_{Vector6d::Zero()};  // c_i h at the last sample [N; N m]
  Vector6d zeta_{Vector6d::Zero()};    // zeta_i at the last sample [N; N m]
};

/// Estimate of lambda_e,i = c_i lambda_e (paper eq. external_estimate) in the project's sign
/// convention [N; N m about the CoM], in W:
///   lambda_e,i ~ zeta_i + J_iO^T lambda_i.
/// Convention: lambda_i is the F/T reading, the wrench the OBJECT exerts on end effector i
/// (in W, about the grasp point). Robot i exerts -lambda_i on the object, i.e. -J_iO^T lambda_i
/// about the CoM, so the object obeys M_O vdot + n_O = -sum_j J_jO^T lambda_j + lambda_e, and
/// zeta_i ~ c_i (-sum_j J_jO^T lambda_j + lambda_e). The paper prints zeta_i - J_iO^T lambda_i
/// with lambda_i the wrench ON the object; both read "zeta_i minus robot i's wrench on the
/// object at the CoM". Like the paper, this assumes robot i carries its share:
/// J_iO^T lambda_i = c_i sum_j J_jO^T lambda_j.
/// Note: zeta_i lags the true wrench by the low-pass 1/K_mu while the reading does not; a
/// robot wrench changing at rate r leaves an error of about c_i r / K_mu.
/// @param zeta_i MomentumObserver output [N; N m], W.
/// @param lambda_i_at_O J_iO^T lambda_i: the F/T reading moved to the object CoM [N; N m], W.
Vector6d ExternalWrenchEstimate(const Vector6d& zeta_i, const Vector6d& lambda_i_at_O);

/// Same, computing J_iO^T lambda_i with uvms::math::GraspJacobian(p_OE_W).
/// @param lambda_i_W F/T reading: wrench of the object on end effector i, in W, torque about
///   the grasp point [N; N m]. @param p_OE_W grasp point relative to the object CoM, in W [m].
Vector6d ExternalWrenchEstimate(const Vector6d& zeta_i, const Vector6d& lambda_i_W,
                                const Eigen::Vector3d& p_OE_W);

}  // namespace ctrl
}  // namespace uvms
