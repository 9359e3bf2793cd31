#pragma once

/// @file
/// A follower's estimate of the object's desired trajectory from the object's own measured
/// motion (paper section III.C): the prescribed-performance estimator of eq11-eq13.
///
/// Per axis j = 1..6 of x = [p_W (m); roll, pitch, yaw (rad)] (the paper's x_O):
///  - e_j = x_j - xhat_j (angle-wrapped to (-pi, pi] for j = 4..6),
///  - eq11: the estimator keeps -rho_j(t) < e_j(t) < rho_j(t),
///  - performane:function: rho_j(t) = (rho_0j - rho_inf_j) exp(-lambda t) + rho_inf_j,
///    with t the time since Reset,
///  - eq12: xhat_dot_j = k_j ln((1 + e_j/rho_j) / (1 - e_j/rho_j)),
///  - eq13: xhat_ddot_j = 2 k_j / (1 - (e_j/rho_j)^2) (edot_j rho_j - e_j rhodot_j) / rho_j^2.
/// The caller maps xhat_dot, xhat_ddot to body velocities with J_O^{-1} (paper eq20).

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace uvms {
namespace ctrl {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Integrator of eq12 over one sub-step.
enum class PpeIntegrator {
  kRk4,           ///< classic 4-stage Runge-Kutta (default)
  kExplicitEuler  ///< forward Euler (for comparison; stable only for h < rho (1-r^2) / k)
};

/// Parameters of the estimator; defaults are the paper's Table II.
struct PrescribedPerformanceConfig {
  /// rho_{j,0} [m or rad], > rho_inf_j; must exceed |e_j(0)| (Reset makes e(0) = 0).
  Vector6d rho_0{(Vector6d() << 5.0, 4.0, 4.0, 1.0, 1.0, 1.0).finished()};
  /// rho_{j,inf} [m or rad], > 0: the ultimate bound on |e_j|.
  Vector6d rho_inf{Vector6d::Constant(0.03)};
  double lambda{1.0};  ///< convergence rate of rho [1/s], > 0
  /// eq12 gains k_j [m/s or rad/s], > 0. The linearised gain of eq12 is 2 k_j / rho_j [1/s],
  /// 80 1/s at rho_inf with the defaults.
  Vector6d k{Vector6d::Constant(1.2)};
  /// Longest integration sub-step [s], > 0. docs/CONTROL.md departure 7: at 80 1/s an Euler step of
  /// 0.1 s leaves the funnel. The local gain is 2k/(rho (1 - r^2)), r = e/rho; at rho_inf and
  /// h = 0.02 s RK4 is stable for |r| < 0.65 (h G < 2.79), Euler for |r| < 0.45 (h G < 2).
  double max_substep{0.02};
  /// Clamp on |e/rho| inside eq12/eq13 [-], in (0, 1): eq12 is evaluated at
  /// sign(r) min(|r|, ratio_limit), which bounds |xhat_dot_j| by k_j ln((1+l)/(1-l))
  /// (25.7 m/s for the defaults). A clamp means the funnel was (numerically) left.
  double ratio_limit{1.0 - 1e-9};
  PpeIntegrator integrator{PpeIntegrator::kRk4};
  /// Re-acquisition: an axis whose discrete estimate leaves the funnel restarts on the
  /// measurement (departure, docs/CONTROL.md). Off by default (the paper's law as printed).
  bool reacquire{false};
};

/// Estimator outputs at one instant.
struct PrescribedPerformanceOutput {
  double t{0.0};                        ///< time the outputs describe [s]
  Vector6d xhat{Vector6d::Zero()};       ///< estimate of x^d_O [m, rad]; angles wrapped
  Vector6d xhat_dot{Vector6d::Zero()};   ///< eq12 [m/s, rad/s]
  Vector6d xhat_ddot{Vector6d::Zero()};  ///< eq13 at t [m/s^2, rad/s^2]
  /// eq13 averaged over the last Step: (xhat_dot(t) - xhat_dot(t - dt)) / dt, i.e. the integral
  /// of eq13 over the period including the jump of eq12 when a new measurement arrives
  /// [m/s^2, rad/s^2]. After Reset the previous value is eq12 at e = 0, i.e. 0. Evaluate()
  /// sets it equal to xhat_ddot.
  Vector6d xhat_ddot_mean{Vector6d::Zero()};
  Vector6d rho{Vector6d::Zero()};        ///< performane:function [m, rad]
  Vector6d rho_dot{Vector6d::Zero()};    ///< its time derivative [m/s, rad/s]
  Vector6d e{Vector6d::Zero()};          ///< x - xhat (wrapped for angles) [m, rad]
  Vector6d ratio{Vector6d::Zero()};      ///< e / rho, unclamped [-]
  std::array<bool, 6> clamped{};        ///< |e/rho| > ratio_limit for this output, per axis
};

/// The prescribed-performance estimator of paper eq11-eq13, one instance per follower.
///
/// Time and measurement model of Step(x_meas, xdot_meas, dt): the measurement is taken at the
/// estimator's current time t; over [t, t + dt] it is held as a first-order hold
/// x(t + s) = x_meas + xdot_meas s, and eq12 is integrated with n = ceil(dt / max_substep)
/// equal sub-steps. The returned outputs describe t + dt (e uses x_meas + xdot_meas dt).
class PrescribedPerformanceEstimator {
 public:
  /// @throws std::invalid_argument naming the parameter unless rho_0 > rho_inf > 0, k > 0,
  ///   lambda > 0, max_substep > 0, 0 < ratio_limit < 1, all finite.
  explicit PrescribedPerformanceEstimator(PrescribedPerformanceConfig config);

  /// Starts the estimate at xhat = @p x0 (so e(t0) = 0 < rho_0) at time @p t0 [s]; rho is
  /// measured from t0. @throws std::invalid_argument if x0 or t0 is not finite.
  void Reset(const Vector6d& x0, double t0);

  /// Integrates eq12 from t to t + @p dt [s] (see the class comment) and returns the outputs
  /// at t + dt. @p x_meas [m, rad] and @p xdot_meas [m/s, rad/s] (Euler-angle rates, not body
  /// rates) are the measured object pose and its time derivative at t.
  /// @throws std::logic_error before Reset; std::invalid_argument if dt <= 0 or an input is
  ///   not finite.
  PrescribedPerformanceOutput Step(const Vector6d& x_meas, const Vector6d& xdot_meas,
                                   double dt);

  /// The outputs at the current time t for a measurement (x_meas, xdot_meas) taken at t,
  /// without advancing the state or counting clamps. @throws like Step.
  PrescribedPerformanceOutput Evaluate(const Vector6d& x_meas, const Vector6d& xdot_meas) const;

  /// performane:function rho(t) [m, rad] and its derivative, t absolute [s].
  Vector6d Rho(double t) const;
  Vector6d RhoDot(double t) const;

  /// eq12 for one axis [unit/s]: k ln((1 + r)/(1 - r)) with r = e/rho clamped to
  /// |r| <= ratio_limit; sets *clamped if the clamp was applied (may be null).
  double Eq12(int axis, double e, double rho, bool* clamped) const;

  /// eq13 for one axis [unit/s^2], with the same clamp of e/rho as Eq12.
  double Eq13(int axis, double e, double edot, double rho, double rho_dot) const;

  double time() const { return t_; }
  const Vector6d& xhat() const { return xhat_; }
  bool initialized() const { return initialized_; }
  const PrescribedPerformanceConfig& config() const { return config_; }

  /// Number of eq12 evaluations (per axis, per RK4 stage, and per output) that Step clamped
  /// since construction or ResetClampCount(). Zero in a healthy run.
  std::int64_t clamp_count() const { return clamp_count_; }
  void ResetClampCount() { clamp_count_ = 0; }
  /// Sub-steps at which an axis left the funnel and restarted on the measurement.
  std::int64_t reacquisitions() const { return reacquisitions_; }

 private:
  // e = x - xhat per axis, wrapped for the angle axes.
  Vector6d Error(const Vector6d& x, const Vector6d& xhat) const;
  // eq12 for all axes at time t; counts clamps into *count if non-null.
  Vector6d Rate(const Vector6d& x, const Vector6d& xhat, double t, std::int64_t* count) const;
  // Full output set at time t for measurement x, xdot and estimate xhat.
  PrescribedPerformanceOutput Outputs(const Vector6d& x, const Vector6d& xdot,
                                      const Vector6d& xhat, double t) const;
  void RequireReady(const char* where) const;

  PrescribedPerformanceConfig config_;
  Vector6d xhat_{Vector6d::Zero()};      // estimate at t_ [m, rad], angles wrapped
  Vector6d xhat_dot_prev_{Vector6d::Zero()};  // eq12 output of the last Step [unit/s]
  double t_{0.0};                        // current time [s]
  double t0_{0.0};                       // Reset time, origin of rho [s]
  bool initialized_{false};
  std::int64_t reacquisitions_ = 0;
  std::int64_t clamp_count_{0};
};

}  // namespace ctrl
}  // namespace uvms
