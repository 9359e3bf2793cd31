#pragma once

/// @file
/// A bank of fixed thrusters on one vehicle: saturation, a first-order lag (the thruster's
/// own speed loop, far faster than the 10 Hz controller) and the thrust -> body wrench map.
/// Body frame B: x forward, y starboard, z down; wrenches [F_B; M_B] (N; N m) about the body
/// origin Bo. No clock: time enters only as the step dt.

#include <vector>

#include <Eigen/Core>

namespace uvms::plant {

/// One thruster. A thrust T [N] (positive = "forward" for the thruster) exerts the force
/// T direction_B on the vehicle at position_B.
struct ThrusterConfig {
  /// Point of application relative to the body origin Bo, in B [m].
  Eigen::Vector3d position_B = Eigen::Vector3d::Zero();
  /// Unit vector in B along which a positive thrust pushes the vehicle [-].
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitX();
  /// Largest positive thrust [N], > 0. T200 at 16 V: about 5.25 kgf = 51 N forward
  /// (Blue Robotics T200 datasheet), rounded to 50 N.
  double max_forward_N = 50.0;
  /// Largest reverse thrust magnitude [N], > 0. T200 at 16 V: about 4.1 kgf = 40 N.
  double max_reverse_N = 40.0;
  /// Time constant tau of the first-order lag from the saturated setpoint to the thrust [s],
  /// >= 0 (0 = no lag). Not on the datasheet: an assumed spin-up time of an ESC/propeller.
  double time_constant_s = 0.05;
  /// Fraction of the (saturated) setpoint the thruster delivers, in [0, 1]: 1 healthy, 0 dead
  /// (a fault of the truth, truth_perturbation.faults; the controllers do not know it).
  double efficiency = 1.0;
};

/// The thrusters of one vehicle, with their lagged thrust as explicit state.
class ThrusterBank {
 public:
  /// Unit-norm tolerance on direction_B [-].
  static constexpr double kUnitTolerance = 1e-9;

  /// @param configs thrusters in index order (the order of the setpoint vector).
  /// @throws std::invalid_argument naming the thruster index and field if configs is empty, a
  ///         direction_B is not a unit vector (|norm - 1| > kUnitTolerance), a position is not
  ///         finite, a thrust limit is not finite and > 0, or a time constant is not finite
  ///         and >= 0.
  explicit ThrusterBank(std::vector<ThrusterConfig> configs);

  /// Number of thrusters n.
  int size() const { return static_cast<int>(configs_.size()); }
  const std::vector<ThrusterConfig>& configs() const { return configs_; }

  /// Allocation (thrust configuration) matrix B, 6 x n: column i = [d_i; r_i x d_i], so that
  /// BodyWrench() = B * Thrust() (Fossen 2011's thrust configuration matrix T, control
  /// allocation chapter, for fixed non-rotatable thrusters).
  Eigen::Matrix<double, 6, Eigen::Dynamic> AllocationMatrix() const;

  /// Clamps each setpoint to [-max_reverse_N, max_forward_N] [N].
  /// @throws std::invalid_argument as Step.
  Eigen::VectorXd Saturate(const Eigen::VectorXd& setpoints_N) const;

  /// Advances the thrust over dt with the setpoints held: saturation, then the exact solution
  /// of the lag tau Tdot = u - T for a constant u over dt:
  ///   T += (1 - exp(-dt / tau)) (u_sat - T)     (T = u_sat if tau = 0).
  /// @param setpoints_N n thrust setpoints [N].
  /// @param dt_s step [s], finite and >= 0.
  /// @throws std::invalid_argument if setpoints_N has the wrong size, setpoint i is not finite
  ///         (the message names i), or dt_s is not finite and >= 0.
  void Step(const Eigen::VectorXd& setpoints_N, double dt_s);

  /// Current thrust of each thruster [N] (n).
  const Eigen::VectorXd& Thrust() const { return thrust_N_; }

  /// Wrench of the current thrust on the vehicle, [F_B; M_B] (N; N m) about Bo.
  Eigen::Matrix<double, 6, 1> BodyWrench() const;

  /// Sets every thrust to `thrust_N` (n values, each within the limits), e.g. 0 at start.
  /// @throws std::invalid_argument as Step, or if a value is outside the limits.
  void Reset(const Eigen::VectorXd& thrust_N);

 private:
  void CheckSetpoints(const Eigen::VectorXd& setpoints_N, const char* who) const;

  std::vector<ThrusterConfig> configs_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> allocation_;
  Eigen::VectorXd thrust_N_;
  Eigen::VectorXd gain_;     // 1 - exp(-dt / tau) of each thruster for dt = gain_dt_s_
  double gain_dt_s_ = -1.0;  // the dt the gains are for (-1: none yet)
};

/// BlueROV2 Heavy layout (8 x T200; ArduSub/PX4 "vectored 6DOF" frame), APPROXIMATE geometry
/// for the 0.457 x 0.575 x 0.254 m hull, body origin at the centre of gravity:
///   0 front-starboard horizontal ( 0.156,  0.111, 0.085)  d = ( c, -c, 0)
///   1 front-port      horizontal ( 0.156, -0.111, 0.085)  d = ( c,  c, 0)
///   2 rear-starboard  horizontal (-0.156,  0.111, 0.085)  d = (-c, -c, 0)
///   3 rear-port       horizontal (-0.156, -0.111, 0.085)  d = (-c,  c, 0)   c = cos 45 deg
///   4 front-starboard vertical   ( 0.120,  0.218, 0.000)  d = (0, 0, 1)  (positive = down)
///   5 front-port      vertical   ( 0.120, -0.218, 0.000)  d = (0, 0, 1)
///   6 rear-starboard  vertical   (-0.120,  0.218, 0.000)  d = (0, 0, 1)
///   7 rear-port       vertical   (-0.120, -0.218, 0.000)  d = (0, 0, 1)
/// The horizontal thrusters sit at +-45 deg in the corners, their axes tangential so that each
/// has a yaw arm of (0.156 + 0.111) cos 45 = 0.189 m; the directions follow the sign pattern of
/// ArduSub's vectored-frame mixing (forward, lateral, yaw) for motors 1-4 as recalled, and the
/// vertical ones sit outboard at the heavy frame's sides. Positions are approximate values as
/// used in BlueROV2 Heavy simulation models, not measured from CAD.
/// @param time_constant_s lag of every thruster [s], >= 0.
std::vector<ThrusterConfig> BlueRov2HeavyThrusters(double time_constant_s = 0.05);

}  // namespace uvms::plant
