#pragma once

/// @file
/// The leader's safe-navigation law: the Rimon-Koditschek navigation function of the paper
/// (eq8), its gradient field (eq9) made usable at the paper's k = 12 (docs/CONTROL.md departure 6), and a
/// propagator of the leader's desired object trajectory x^d_{O_L}(t) with
/// d/dt x^d_{O_L} = v^d_{O_L}.
///
/// Sphere world, all positions in the world frame W (NED) in metres:
///  - gamma(x)  = |x - x_d|^2                                  (attraction to the goal x_d)
///  - beta_0(x) = (r_W - R)^2 - |x - c_W|^2                    (workspace ball, shrunk by R)
///  - beta_m(x) = |x - p_m|^2 - (r_m + R)^2,  m = 1..M         (obstacle m, grown by R)
///  - beta(x)   = beta_0(x) * prod_m beta_m(x)
/// where R is the radius of the ball B(x_O, R) that covers the whole team and the object
/// (paper section II.C), so the object's reference point x may go anywhere beta > 0.
///
/// Departure from the paper: eq8 is written on the full object pose x_O; here it acts on the
/// object position only (the obstacles are spheres in position space). The orientation is
/// steered separately by LeaderTrajectory, by a first-order law with the same gain K_NF.

#include <vector>

#include <Eigen/Core>

namespace uvms {
namespace ctrl {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// A static spherical obstacle pi_m = B(p_m, r_m) of the paper.
struct SphereObstacle {
  Eigen::Vector3d p_W_center{Eigen::Vector3d::Zero()};  ///< centre p_m in W [m]
  double radius{0.0};                                  ///< radius r_m [m], > 0
};

/// Parameters of the navigation function and of the leader's desired-velocity field.
struct NavigationFunctionConfig {
  Eigen::Vector3d p_W_goal{Eigen::Vector3d::Zero()};  ///< desired object position x_d in W [m]
  Eigen::Vector3d p_W_workspace_center{Eigen::Vector3d::Zero()};  ///< workspace centre c_W [m]
  double workspace_radius{0.0};          ///< workspace ball radius r_W [m], > team_radius
  std::vector<SphereObstacle> obstacles;  ///< static obstacles, disjoint after growing by R
  double team_radius{0.0};  ///< R [m], >= 0: grows each obstacle, shrinks the workspace
  double k{12.0};           ///< eq8 exponent k [-], > 1 (paper Table I: 12)
  double k_nf{0.5};         ///< eq9 gain K_NF [1/s], > 0 (paper Table I: 0.5)
  double v_max{0.3};        ///< saturation of the desired speed |v| [m/s], > 0
};

/// Rimon-Koditschek navigation function (paper eq8) on a sphere world, with the leader's
/// desired velocity field (paper eq9, in the underflow-free form of Direction()).
///
/// Every query at a point x requires x in the free space, i.e. every beta_i(x) > 0; otherwise
/// it throws std::domain_error naming the violated constraint and its penetration depth.
/// Phi and the velocity field vanish at the goal: Phi(x_d) = 0 and DesiredVelocity(x_d) = 0.
class NavigationFunction {
 public:
  /// Validates @p config and stores it.
  /// @throws std::invalid_argument naming the offending field if: any value is not finite;
  ///   workspace_radius <= team_radius; team_radius < 0; an obstacle radius <= 0; two grown
  ///   obstacles intersect (the team could not pass between them); a grown obstacle is not
  ///   strictly inside the shrunk workspace; the goal is inside a grown obstacle or outside
  ///   the shrunk workspace; k <= 1; k_nf <= 0; v_max <= 0.
  explicit NavigationFunction(NavigationFunctionConfig config);

  const NavigationFunctionConfig& config() const { return config_; }

  /// gamma(x) = |x - x_d|^2 [m^2]. Defined everywhere (no free-space check).
  double Gamma(const Eigen::Vector3d& x) const;

  /// beta(x) = beta_0 * prod_m beta_m [m^(2(M+1))], > 0 in free space.
  /// @throws std::domain_error if x is not in the free space.
  double Beta(const Eigen::Vector3d& x) const;

  /// Signed clearance [m]: min over the workspace and every obstacle of the distance from x
  /// to the grown/shrunk boundary, positive in free space. Never throws (NaN in, NaN out).
  double Clearance(const Eigen::Vector3d& x) const;

  /// eq8: phi(x) = gamma / (gamma^k + beta)^(1/k), in [0, 1); phi(x_d) = 0. In double
  /// precision phi == 1.0 wherever beta/gamma^k < ~k 1e-16 (most of the workspace for k = 12).
  /// @throws std::domain_error if x is not in the free space.
  double Phi(const Eigen::Vector3d& x) const;

  /// 1 - phi(x) [-], in (0, 1], computed without cancellation as -expm1(ln phi), with
  /// ln phi = -log1p(beta/gamma^k)/k far from the goal. For k = 12, phi itself
  /// rounds to exactly 1.0 over most of the workspace; use this to compare phi values there.
  /// @throws std::domain_error if x is not in the free space.
  double PhiComplement(const Eigen::Vector3d& x) const;

  /// Analytic gradient of eq8 [1/m]:
  ///   grad phi = (beta grad gamma - (gamma/k) grad beta) (gamma^k + beta)^(-1/k - 1).
  /// This is the literal gradient. For k = 12 it collapses once gamma^k >> beta (the
  /// vanishing gradient, docs/CONTROL.md departure 6): in the tests' world |grad phi| is 0.7 1/m at 2 m from the goal, 4e-5 at
  /// 3 m, 1e-11 at 5 m and 2e-24 at 16 m. Do not drive the object with it; use Direction().
  /// @throws std::domain_error if x is not in the free space.
  Eigen::Vector3d GradPhi(const Eigen::Vector3d& x) const;

  /// The remedy for the vanishing gradient [m]: a direction with the integral curves of grad phi,
  ///   d(x) = (x - x_d) - (gamma / (2k)) sum_{i=0..M} grad(beta_i) / beta_i,
  /// with grad phi = DirectionFactor(x) * d(x) and DirectionFactor(x) > 0 in free space.
  /// d(x_d) = 0. @throws std::domain_error if x is not in the free space.
  Eigen::Vector3d Direction(const Eigen::Vector3d& x) const;

  /// The positive factor c(x) = 2 beta (gamma^k + beta)^(-1 - 1/k) [1/m^2] with
  /// GradPhi(x) = c(x) Direction(x). @throws std::domain_error outside the free space.
  double DirectionFactor(const Eigen::Vector3d& x) const;

  /// Leader's desired object velocity (eq9 with Direction() for grad phi) [m/s], in W:
  ///   v(x) = -K_NF d(x), scaled down (direction kept) so that |v| <= v_max.
  /// This is the time derivative of the position part of x^d_{O_L}; eq9's J_O^{-1} (the map
  /// to the object's body velocity) is applied by the caller. v(x_d) = 0.
  /// @throws std::domain_error if x is not in the free space.
  Eigen::Vector3d DesiredVelocity(const Eigen::Vector3d& x) const;

  /// Analytic Jacobian dv/dx [1/s] of DesiredVelocity. At the saturation boundary
  /// K_NF |d| = v_max (a kink) the unsaturated branch is returned.
  /// @throws std::domain_error if x is not in the free space.
  Eigen::Matrix3d DesiredVelocityJacobian(const Eigen::Vector3d& x) const;

  /// Acceleration along the flow [m/s^2]: a(x) = (dv/dx)(x) v(x), i.e. d/dt v(x(t)) on
  /// the integral curve x' = v(x). @throws std::domain_error outside the free space.
  Eigen::Vector3d DesiredAcceleration(const Eigen::Vector3d& x) const;

 private:
  // ln phi(x) (eq8) <= 0, -inf at the goal; throws std::domain_error outside free space.
  double LogPhi(const Eigen::Vector3d& x) const;
  // beta_0..beta_M at x; throws std::domain_error if any is <= 0 or x is not finite.
  Eigen::VectorXd CheckedBetas(const Eigen::Vector3d& x) const;
  // grad beta_i at x, one column per i = 0..M.
  Eigen::Matrix3Xd BetaGradients(const Eigen::Vector3d& x) const;
  // d(x) and its Jacobian.
  Eigen::Vector3d DirectionFrom(const Eigen::Vector3d& x, const Eigen::VectorXd& betas,
                                const Eigen::Matrix3Xd& grads) const;

  NavigationFunctionConfig config_;
};

/// Parameters of the leader's trajectory propagator (orientation part and integration).
struct LeaderTrajectoryConfig {
  Eigen::Vector3d rpy_goal{Eigen::Vector3d::Zero()};  ///< desired object roll, pitch, yaw [rad]
  double max_angular_rate{0.1};  ///< bound on |rpy_dot| (Euclidean norm) [rad/s], > 0
  /// Longest integration sub-step [s], > 0. A Step(dt) uses n = max(10, ceil(dt/max_substep))
  /// RK4 sub-steps of dt/n, so a sub-step is never longer than dt/10.
  double max_substep{0.01};
  /// Start-up ramp [s], >= 0: the desired velocity is s(t) v(x) with s rising smoothly from 0
  /// to 1 over ramp_time (s = sin^2(pi/2 (t - t0)/T)), so the team is not asked for a step in
  /// velocity at t0. A positive scalar on the field: the integral curves are unchanged.
  double ramp_time{0.0};
};

/// The leader's desired trajectory at one instant. Pose and rates are the paper's
/// x^d_{O_L} = [p; rpy] and its time derivatives (not body velocities).
struct LeaderTrajectorySample {
  double t{0.0};                          ///< time [s]
  Vector6d pose{Vector6d::Zero()};          ///< [p_W (m); roll, pitch, yaw (rad), wrapped]
  Vector6d velocity{Vector6d::Zero()};      ///< [pdot_W (m/s); rpy_dot (rad/s)]
  Vector6d acceleration{Vector6d::Zero()};  ///< [pddot_W (m/s^2); rpy_ddot (rad/s^2)]
  double phi{0.0};                        ///< eq8 value at the position [-]
  double clearance{0.0};                  ///< NavigationFunction::Clearance [m]
  bool position_saturated{false};         ///< |v| was limited to v_max
  bool orientation_saturated{false};      ///< |rpy_dot| was limited to max_angular_rate
};

/// Propagates the leader's desired object trajectory, d/dt x^d_{O_L} = v^d_{O_L} (paper,
/// after eq9), with explicit state (pose, time). Position: the saturated navigation field of
/// NavigationFunction::DesiredVelocity. Orientation (departure, see navigation_function.h):
///   rpy_dot = K_NF wrap(rpy_goal - rpy), scaled down so that |rpy_dot| <= max_angular_rate.
class LeaderTrajectory {
 public:
  /// @throws std::invalid_argument if a config value is not finite or not positive;
  ///   std::domain_error (from the navigation function) if the start position is not free.
  /// @param pose0 initial desired pose [p_W (m); rpy (rad)], @param t0 initial time [s].
  LeaderTrajectory(NavigationFunction navigation, LeaderTrajectoryConfig config,
                   const Vector6d& pose0, double t0);

  /// Restarts from @p pose0 at time @p t0. Same throws as the constructor.
  void Reset(const Vector6d& pose0, double t0);

  /// Advances the state by @p dt [s] (> 0, finite) with RK4 sub-steps and returns the sample
  /// at the new time. Strong guarantee: on a throw the state is unchanged.
  /// @throws std::invalid_argument for a bad dt; std::domain_error if an RK4 stage leaves
  ///   the free space (cannot happen for sub-steps small against the clearance).
  LeaderTrajectorySample Step(double dt);
  /// Step with an extra speed scale in [0, 1] over this step (a positive scalar on the field:
  /// same integral curves), e.g. to let the plan wait for a team that lags behind it.
  LeaderTrajectorySample Step(double dt, double speed_scale);

  /// The sample at the current state, without advancing.
  LeaderTrajectorySample Current() const;

  double time() const { return t_; }
  const NavigationFunction& navigation() const { return navigation_; }
  const LeaderTrajectoryConfig& config() const { return config_; }

 private:
  // Orientation field rpy_dot(rpy) and whether it saturated.
  Eigen::Vector3d AngularRate(const Eigen::Vector3d& rpy, bool* saturated) const;
  /// Ramp factor s(t) and its derivative.
  double Ramp(double t, double* rate) const;

  NavigationFunction navigation_;
  LeaderTrajectoryConfig config_;
  Eigen::Vector3d p_{Eigen::Vector3d::Zero()};    // desired position [m]
  Eigen::Vector3d rpy_{Eigen::Vector3d::Zero()};  // desired rpy [rad], wrapped
  double t_start_{0.0};                             // Reset time, origin of the ramp [s]
  double t_{0.0};                                 // time [s]
};

}  // namespace ctrl
}  // namespace uvms
