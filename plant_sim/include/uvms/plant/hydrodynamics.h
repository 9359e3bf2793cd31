#pragma once

/// @file
/// Hydrodynamics of one submerged rigid body (vehicle hull, arm link or carried object) as pure
/// functions (state, parameters) -> generalized force. The model is Fossen's 6-DoF model on the
/// velocity relative to an irrotational, spatially uniform current:
///
///   Fossen, T. I., "Handbook of Marine Craft Hydrodynamics and Motion Control", Wiley, 2011
///   (2nd ed. 2021; the section numbers below are those of the 2011 edition, equation numbers
///   as best known -- check against the edition at hand):
///
///   M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau
///                                                           (Sec. 8.3, relative-velocity model)
///   nu = [v_WB_B; w_WB_B],  nu_r = nu - nu_c,  nu_c = [R_WB^T v_WC_W; 0]  (irrotational current)
///
/// Conventions (docs/MODEL.md section 1): world W is NED (z down, depth positive), body B is
/// x forward, y starboard, z down. A 6-vector wrench is [F_B; M_B]: force [N] and moment [N m]
/// expressed in B, the moment taken about the body origin Bo. A 6-vector velocity is
/// [v; w]: linear velocity of Bo [m/s] and angular velocity [rad/s], expressed in B.
/// Every function returns the force APPLIED to the body (a force you add to the body in a
/// simulator), i.e. the negative of the corresponding left-hand-side term of Fossen's equation.
/// The force functions do not validate their inputs (they run every physics sub-step): call
/// ValidateHydroParams() once when the parameters are loaded from the config.
///
/// How to use the added mass (docs/MODEL.md section 3, the folding scheme): never apply
/// -M_A * (acceleration of the previous step) as a force on a body whose simulated mass is the
/// rigid-body mass m: the discrete loop a_k = (F - M_A a_{k-1}) / m has the eigenvalue -M_A/m,
/// which is -1.38 in heave for the BlueROV2 (18.686 kg / 13.5 kg), so it diverges. Instead:
///  - either integrate (M_RB + M_A) nu_dot = TotalHydroWrench(...) + tau - C_RB(nu) nu with a
///    6x6 mass matrix (a reference integrator, a controller's model), using TotalHydroWrench;
///  - or, in a rigid-body engine (Bullet) with a SCALAR mass and a diagonal inertia, give the
///    body the folded inertia of FoldAddedMass() and apply FoldedHydroWrench() every step, with
///    the simulator's own gravity switched off for that body (the restoring wrench carries the
///    true weight m g; the engine's mass is larger than m). See FoldAddedMass().

#include <Eigen/Core>

namespace uvms::plant {

/// 6-vector: a wrench [F; M] (N; N m) or a velocity [v; w] (m/s; rad/s), expressed in B.
using Vector6 = Eigen::Matrix<double, 6, 1>;
/// 6x6 matrix acting on such vectors.
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Hydrostatic and hydrodynamic parameters of one rigid body. All vectors in body axes B,
/// positions relative to the body origin Bo. Coefficients are given as positive numbers
/// (Fossen's X_udot etc. are the negatives: Xu' = -X_udot, D_lin(0) = -X_u, D_quad(0) = -X_|u|u).
struct HydroParams {
  /// Mass of the body in air [kg], >= 0.
  double mass = 0.0;
  /// Displaced water volume [m^3], >= 0 (fully submerged body).
  double volume = 0.0;
  /// Centre of gravity G relative to the body origin Bo, in B [m].
  Eigen::Vector3d r_BG_B = Eigen::Vector3d::Zero();
  /// Centre of buoyancy (centroid of the displaced volume) relative to Bo, in B [m].
  /// (Name as in the project brief: "BB" = body origin to buoyancy centre.)
  Eigen::Vector3d r_BB_B = Eigen::Vector3d::Zero();
  /// Added-mass diagonal (Xu', Yv', Zw' [kg]; Kp', Mq', Nr' [kg m^2]), >= 0, about Bo.
  Vector6 added_mass_diag = Vector6::Zero();
  /// Linear damping diagonal ([N s/m] x3, [N m s/rad] x3), >= 0.
  Vector6 linear_damping = Vector6::Zero();
  /// Quadratic damping diagonal ([N s^2/m^2] x3, [N m s^2/rad^2] x3), >= 0.
  Vector6 quadratic_damping = Vector6::Zero();
  /// Rigid-body principal moments of inertia about G, in B axes (Ixx, Iyy, Izz) [kg m^2], >= 0.
  /// Not used by the force functions; only by EffectiveInertia() and FoldAddedMass().
  Eigen::Vector3d inertia_diag_G = Eigen::Vector3d::Zero();
};

/// The surrounding water and gravity.
struct HydroEnvironment {
  /// Water density [kg/m^3] (sea water, docs/MODEL.md section 8).
  double rho_water = 1027.0;
  /// Gravitational acceleration [m/s^2], acting along +z of NED.
  double g = 9.81;
};

/// Kinematic state of the body.
struct BodyState {
  /// Orientation of B in W (maps B components to W components).
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  /// Body velocity [v_WB_B; w_WB_B] of the origin Bo (m/s; rad/s), expressed in B.
  Vector6 nu = Vector6::Zero();
};

/// Uniform (spatially constant), irrotational current at one instant.
struct CurrentState {
  /// Water velocity in W, expressed in W [m/s].
  Eigen::Vector3d v_WC_W = Eigen::Vector3d::Zero();
  /// Time derivative (in W) of v_WC_W [m/s^2].
  Eigen::Vector3d a_WC_W = Eigen::Vector3d::Zero();
};

/// Checks every field of `params` (finite, non-negative where a sign is required).
/// @throws std::invalid_argument naming the field and the offending value.
void ValidateHydroParams(const HydroParams& params);

/// Net buoyancy rho g V - m g [N]: positive when the body floats up (NED: the net force is
/// along -z of W).
double NetBuoyancy(const HydroParams& params, const HydroEnvironment& env);

/// Restoring (gravity + buoyancy) wrench, Fossen (2011) Sec. 4.1, eqs. (4.3)-(4.6):
///   f_g = R_WB^T [0; 0; m g] at G,   f_b = -R_WB^T [0; 0; rho g V] at the centre of buoyancy,
///   returned: [f_g + f_b; r_BG_B x f_g + r_BB_B x f_b]  =  -g(eta) in Fossen's notation
/// (Fossen's g(eta) sits on the left-hand side; this function returns the applied force).
/// @param params body parameters (mass, volume, r_BG_B, r_BB_B are used).
/// @param env water density and gravity.
/// @param R_WB orientation of B in W (rotation matrix, B components -> W components).
/// @return wrench [N; N m] in B about Bo.
Vector6 RestoringWrench(const HydroParams& params, const HydroEnvironment& env,
                        const Eigen::Matrix3d& R_WB);

/// Viscous damping wrench, Fossen (2011) Sec. 6.4 / 7.5, diagonal linear + quadratic model:
///   returned: -(D_lin + D_quad |nu_r|) nu_r   (element-wise |.|)
/// @param params body parameters (linear_damping, quadratic_damping are used).
/// @param nu_r body velocity relative to the water, [v_r; w_r] (m/s; rad/s) in B.
/// @return wrench [N; N m] in B about Bo.
Vector6 DampingWrench(const HydroParams& params, const Vector6& nu_r);

/// Added-mass matrix M_A = diag(Xu', Yv', Zw', Kp', Mq', Nr') [kg; kg m^2] about Bo, in B.
/// Use it in a 6x6 mass matrix (M_RB + M_A), never as "-M_A * lagged acceleration" on a body
/// whose simulated mass is m (see the file comment and FoldAddedMass()).
Matrix6 AddedMassMatrix(const HydroParams& params);

/// Added-mass Coriolis-centripetal matrix for a diagonal M_A in Fossen's skew-symmetric
/// parametrisation, Fossen (2011) Sec. 6.3, Thm. 6.2 (with A12 = A21 = 0):
///   C_A(nu_r) = [ 0            -S(A11 v_r) ]
///               [ -S(A11 v_r)  -S(A22 w_r) ],   S(a) b = a x b.
/// C_A(nu_r) = -C_A(nu_r)^T, so nu_r^T C_A(nu_r) nu_r = 0 (it does no work).
/// @param params body parameters (added_mass_diag is used).
/// @param nu_r relative body velocity (m/s; rad/s) in B.
Matrix6 AddedMassCoriolisMatrix(const HydroParams& params, const Vector6& nu_r);

/// Added-mass Coriolis-centripetal wrench -C_A(nu_r) nu_r =
///   [ (A11 v_r) x w_r ;  (A11 v_r) x v_r + (A22 w_r) x w_r ]
/// (the second line contains the Munk moment). Returned as an applied wrench [N; N m] in B.
/// Correct for an integrator with the 6x6 mass matrix M_RB + M_A; a simulator that folds the
/// added mass into its own inertia already produces part of this term (use FoldedHydroWrench).
/// @param params body parameters (added_mass_diag is used).
/// @param nu_r relative body velocity (m/s; rad/s) in B.
Vector6 AddedMassCoriolisWrench(const HydroParams& params, const Vector6& nu_r);

/// Per-axis effective inertia of the body in water.
struct EffectiveInertiaDiag {
  /// m + (Xu', Yv', Zw') [kg] along the B axes.
  Eigen::Vector3d mass_B = Eigen::Vector3d::Zero();
  /// inertia_diag_G + (Kp', Mq', Nr') [kg m^2] about the B axes through G (= Bo, see below).
  Eigen::Vector3d inertia_B = Eigen::Vector3d::Zero();
};

/// Diagonal of M_RB + M_A for a body whose origin is its centre of gravity: the per-axis mass
/// and inertia a body "feels" when it accelerates in water. (If r_BG_B != 0 the true M_RB has
/// off-diagonal m S(r_BG) blocks that this diagonal ignores.)
EffectiveInertiaDiag EffectiveInertia(const HydroParams& params);

/// Body-frame current velocity nu_c = [R_WB^T v_WC_W; 0] (m/s; rad/s). The angular part is
/// zero because the current is irrotational.
Vector6 CurrentVelocityInBody(const Eigen::Matrix3d& R_WB, const CurrentState& current);

/// Time derivative of nu_c in the (rotating) body frame, Fossen (2011) Sec. 8.3:
///   nudot_c = [R_WB^T a_WC_W - w_WB_B x (R_WB^T v_WC_W); 0].
/// For a constant current this is -S(w) v_c, the rotation of a fixed vector seen from B.
Vector6 CurrentVelocityRateInBody(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_WB_B,
                                  const CurrentState& current);

/// Relative velocity nu_r = nu - nu_c (m/s; rad/s) in B.
Vector6 RelativeVelocity(const BodyState& body, const CurrentState& current);

/// Force of an accelerating (time-varying) uniform current, applied wrench [N; N m] in B:
///   M_A nudot_c
///     (added-mass part; Fossen 2011 Sec. 8.3: M_A nu_r_dot = M_A nu_dot - M_A nudot_c)
/// + [rho V a_c_B; r_BB_B x (rho V a_c_B)],  a_c_B = R_WB^T a_WC_W
///     (Froude-Krylov force: the pressure gradient -rho a_c of the accelerating water,
///      integrated over the hull, acts at the centre of buoyancy).
/// Why both: a body in a uniform flow with acceleration a_c feels (rho V + m_a) a_c - m_a a_body
/// (Newman, "Marine Hydrodynamics", MIT Press 1977, Ch. 4, force on a body in an
/// accelerating uniform stream; the inertia term of Morison's equation). Fossen's model
/// assumes a constant current and carries only the M_A part; with the paper's sinusoidal current
/// (|a_c| <= 0.063 m/s^2) the Froude-Krylov term is about 0.9 N on the BlueROV2, comparable to
/// the added-mass part, so it is included. For a constant current a_WC_W = 0 and only the
/// rotation term of nudot_c remains.
/// @param params body parameters (added_mass_diag, volume, r_BB_B are used).
/// @param env water density.
/// @param body orientation R_WB and angular velocity (nu.tail<3>()) of the body.
/// @param current current velocity and acceleration in W.
Vector6 CurrentAccelerationWrench(const HydroParams& params, const HydroEnvironment& env,
                                  const BodyState& body, const CurrentState& current);

/// Sum of all hydrodynamic and hydrostatic terms except the inertial -M_A nu_dot:
///   RestoringWrench + DampingWrench(nu_r) + AddedMassCoriolisWrench(nu_r)
///   + CurrentAccelerationWrench.
/// Use with an integrator that solves (M_RB + M_A) nu_dot + C_RB(nu) nu = this + tau.
/// For Bullet with folded inertia use FoldedHydroWrench instead (this one would double-count
/// the gyroscopic part of the added inertia).
/// @return wrench [N; N m] in B about Bo.
Vector6 TotalHydroWrench(const HydroParams& params, const HydroEnvironment& env,
                         const BodyState& body, const CurrentState& current);

/// Inertia to give a rigid-body simulator with a scalar mass and a diagonal inertia (Bullet's
/// btRigidBody / btMultiBody base and links), and the part of M_A that the scalar cannot carry.
struct AddedMassFolding {
  /// Simulator mass m + max(Xu', Yv', Zw') [kg].
  double mass_sim = 0.0;
  /// Simulator inertia about G, body axes: inertia_diag_G + (Kp', Mq', Nr') [kg m^2].
  Eigen::Vector3d inertia_sim_G = Eigen::Vector3d::Zero();
  /// Residual translational added mass (Xu', Yv', Zw') - max(...) [kg], each <= 0: the part of
  /// M_A that FoldedHydroWrench applies explicitly from a lagged acceleration.
  Eigen::Vector3d residual_added_mass_B = Eigen::Vector3d::Zero();
};

/// Folds the added mass into a scalar-mass rigid body. Rotational added inertia folds exactly
/// into the diagonal inertia. Translational added mass is anisotropic (BlueROV2: 6.4 / 7.1 /
/// 18.7 kg) but the engine's mass is a scalar, so the LARGEST of the three is folded and the
/// (non-positive) remainder dA_i = A_i - A_max is applied by FoldedHydroWrench as -dA a_lagged.
/// With the remainder applied from the previous step's acceleration, the discrete loop
///   (m + A_max) a_k = F - dA_i a_{k-1}
/// has the eigenvalue (A_max - A_i) / (m + A_max), which lies in [0, 1) for every body: it
/// converges monotonically to F / (m + A_i) (BlueROV2: 0.38 surge, 0.36 sway, 0 heave). Folding
/// the smallest instead gives a negative eigenvalue that diverges when A_max - A_min > m + A_min.
/// Precondition: the body origin is the centre of gravity (the simulator integrates about G).
/// @throws std::invalid_argument if params are invalid or |r_BG_B| > 1e-12 m (move the origin
///         to G and give r_BB_B relative to it).
AddedMassFolding FoldAddedMass(const HydroParams& params);

/// Applied wrench [N; N m] in B about Bo (= G) for a body that a rigid-body engine integrates
/// with the folded inertia of FoldAddedMass() (and with the engine's gravity OFF for this body):
///   RestoringWrench + DampingWrench(nu_r) + CurrentAccelerationWrench     (as in Fossen)
/// + residual added-mass wrench, chosen so that (engine's folded inertia terms) + (this) equals
///   Fossen's -M_A nu_r_dot - C_A(nu_r) nu_r exactly when a_WB_B is exact:
///   F: -dA vdot - w x (A11 v_r) + w x ((mass_sim - m) v)      with vdot = a_WB_B - w x v,
///   M: -v_r x (A11 v_r)                                        (Munk moment),
///   where the engine already contributes -(mass_sim - m)(vdot + w x v) and
///   -(A22 wdot + w x (A22 w)) through its inertia and gyroscopic terms.
/// @param params body parameters (must satisfy FoldAddedMass's precondition).
/// @param env water density and gravity.
/// @param folding the result of FoldAddedMass(params).
/// @param body orientation and body velocity.
/// @param current current velocity and acceleration in W.
/// @param a_WB_B_lagged inertial linear acceleration of Bo (time derivative in W of the world
///        velocity) expressed in B [m/s^2], typically the finite difference of the world velocity
///        over the previous step, rotated into B. Only dA (<= 0) multiplies it.
Vector6 FoldedHydroWrench(const HydroParams& params, const HydroEnvironment& env,
                          const AddedMassFolding& folding, const BodyState& body,
                          const CurrentState& current, const Eigen::Vector3d& a_WB_B_lagged);

/// Steady heave speed of the body at zero attitude in still water, where the damping balances
/// the net buoyancy: solves lin_w |w| + quad_w w^2 = |rho g V - m g| analytically
/// (|w| = 2 F / (lin + sqrt(lin^2 + 4 quad F)), the cancellation-free root).
/// @return the NED heave velocity w [m/s]: negative (rising) for a positively buoyant body,
///         positive (sinking) for a negatively buoyant one, 0 if neutrally buoyant.
/// @throws std::invalid_argument if the body is not neutral and both heave damping
///         coefficients are zero (no finite terminal speed), or if params are invalid.
double TerminalHeaveSpeed(const HydroParams& params, const HydroEnvironment& env);

}  // namespace uvms::plant
