#pragma once
/// What one vehicle's controller knows, read from the scenario: its own geometry and actuators,
/// the object's geometry and nominal dynamics, the gains, and -- for the leader only -- the goal
/// and the obstacles ("given beforehand", paper Sec. II). The loader reads nothing else: a
/// follower's loader never opens `world` or another vehicle's entry, and it refuses a follower
/// entry that carries a `mission` (goal or obstacles).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/bus/lockstep_defaults.h"
#include "uvms/config/config.h"
#include "uvms/config/models.h"
#include "uvms/ctrl/impedance_controller.h"
#include "uvms/ctrl/momentum_observer.h"
#include "uvms/ctrl/navigation_function.h"
#include "uvms/ctrl/prescribed_performance_estimator.h"

namespace uvms::ctrl {


struct NullSpaceGains {
  double level_stiffness_nm = 20.0;       ///< roll/pitch levelling [N m/rad]
  double level_damping_nms = 10.0;        ///< [N m s/rad]
  double joint_stiffness_nm = 2.0;        ///< posture about the nominal joints [N m/rad]
  double joint_damping_nms = 0.5;         ///< [N m s/rad]
};

struct LeaderMission {
  NavigationFunctionConfig navigation;
  LeaderTrajectoryConfig trajectory;
  /// The plan advances at full speed while the object is within wait_distance_m / 2 of it and
  /// stops when it lags by wait_distance_m (linear in between; 0 disables) [m].
  double wait_distance_m = 0.5;
};

struct ControllerConfig {
  std::string source_file;
  std::string vehicle;
  bool leader = false;
  int team_size = 1;
  double load_share = 1.0;  ///< c_i
  config::ArmModel arm;
  std::vector<config::ThrusterSpec> thrusters;
  /// Nominal vehicle model (vehicle_model of the config) for the vehicle's own disturbance
  /// observer (departure, docs/CONTROL.md): mass, displaced volume, centre of buoyancy, added
  /// mass, damping, and water.
  double vehicle_mass_kg = 13.5;
  double vehicle_volume_m3 = 0.0134;
  Eigen::Vector3d vehicle_cob_m = Eigen::Vector3d(0, 0, -0.01);
  Vector6 vehicle_linear_damping = Vector6::Zero();
  Vector6 vehicle_quadratic_damping = Vector6::Zero();
  double water_density = 1027.0, gravity = 9.81;
  /// Bandwidth of the vehicle disturbance observer [1/s]; 0 disables it.
  double disturbance_observer_rate = 1.0;
  Eigen::Vector3d vehicle_mass_diag = Eigen::Vector3d::Constant(20.0);    ///< m + added mass [kg]
  Eigen::Vector3d vehicle_inertia_diag = Eigen::Vector3d::Constant(0.4);  ///< [kg m^2]
  bool has_object = false;
  ObjectNominalModel object;  ///< nominal dynamics (geometry known, dynamics only nominal)
  Eigen::Vector3d object_size_m = Eigen::Vector3d::Ones();
  Eigen::Isometry3d X_EO = Eigen::Isometry3d::Identity();  ///< object frame seen from E
  Eigen::Isometry3d X_WO0 = Eigen::Isometry3d::Identity(); ///< the object's start pose (config)
  math::ArmVector nominal_joints;  ///< the arm's m joints (arm_model.dh rows) [rad]
  ImpedanceGains impedance;
  PrescribedPerformanceConfig estimator;
  /// Follower: time constant of the first-order filter on the estimated desired velocity
  /// before it enters the impedance law [s] (departure: eq12's output is a high-gain
  /// differentiator, 2k/rho_inf = 80 1/s, that passes sensor noise at 10 Hz), and its bounds.
  double estimate_velocity_filter_s = 0.5;
  /// Follower: time constant [s] of the complementary filter that fuses the object pose (from
  /// nav + joints) with its velocity before the estimator (0: off, the raw pose).
  double pose_fusion_time_s = 0.0;
  /// Disturbance observer: explain the body forces by a water current through the nominal drag
  /// (true) or low-pass them as a force (false). Torques are always low-passed.
  bool current_observer = true;
  /// Departure 14: the current observer's compensation leads its first-order lag
  /// (`disturbance_observer_lead`); used only with an object.
  bool disturbance_observer_lead = false;
  double estimate_max_speed_m_s = 1.0;
  double estimate_max_rate_rad_s = 0.5;
  /// Follower: gain in [0, 1] on the estimated angular velocity (and its derivative) in the
  /// desired velocity of the impedance law. 1 is the paper's eq20. Below 1 the follower damps
  /// the object's rotation instead of feeding it forward (departure 7, docs/CONTROL.md).
  double estimate_angular_feedforward = 1.0;
  /// Follower: hold the object's roll and pitch at their values of the first tick instead of
  /// the estimate's (the estimate's yaw is still followed). false: the paper (departure 7).
  bool hold_roll_pitch = false;
  /// Follower: compensate its own hydrodynamic drag in eq10a's regressor (theta's d and q);
  /// false fixes them at 0 (departure 7, docs/CONTROL.md).
  bool follower_drag_compensation = true;
  /// Follower: add c_i of the object's static load (its net weight and the current's wrench on
  /// it at the vehicle's own current estimate, ObjectCurrentWrenchW) to u as a feed-forward
  /// (departure 11). false: the paper.
  bool object_load_feedforward = false;
  Vector6 K_mu = Vector6::Constant(3.0);  ///< momentum observer gain [1/s]
  NullSpaceGains null_space;
  double control_period_s = 0.1;
  /// sim.lockstep.tick_timeout_s: with no SIM_TICK for this long after the first one (wall
  /// time) the plant is gone and the controller exits 4 [s].
  double tick_timeout_s = bus::kDefaultTickTimeoutS;

  /// Index of this vehicle in the scenario's vehicle list (its modem's number).
  int vehicle_index = 0;
  /// The scenario has an acoustic channel (a `comms:` section, comms.enabled): the controller
  /// listens to <V>_MODEM_RX and publishes <V>_MODEM_TX every tick.
  bool comms = false;
  /// controller.communication: false = lean (the paper's; nothing is sent), true = the explicit
  /// baseline (docs/CONTROL.md, "Explicit communication baseline").
  bool explicit_comms = false;
  /// controller.explicit: the leader broadcasts its trajectory state every period_s, at
  /// t = offset_s + m period_s (a TDMA slot); a follower uses a received state while its age is
  /// below max_age_s, else its estimator [s].
  double explicit_period_s = 1.0;
  double explicit_offset_s = 0.0;
  double explicit_max_age_s = 5.0;
  /// Arm mode: true = joint-servo (the arm's firmware holds the nominal joints; the vehicle's
  /// thrusters produce the end-effector wrench), false = joint torques from J^T u.
  bool arm_servo = true;
  std::optional<LeaderMission> mission;  ///< leader only
};

/// Loads the controller of `vehicle` from a scenario.
/// @throws config::ConfigError naming file, key and what is expected (e.g. a follower entry with
///         a mission, a leader without one, an unknown vehicle name).
ControllerConfig LoadControllerConfig(const config::Node& root, const std::string& vehicle);
/// The names of the scenario's vehicles, in order, defaulted as LoadControllerConfig does
/// (vehicles[i].name, else "UVMS<i>"). @throws ConfigError if `vehicles` is not a list.
std::vector<std::string> VehicleNames(const config::Node& root);

}  // namespace uvms::ctrl
