#pragma once
/// Everything the plant needs from a scenario file, parsed and validated
/// (LoadPlantConfig). Units are SI; frames as in docs/ICD.md.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/bus/lockstep_defaults.h"
#include "uvms/common/uvms_kinematics.h"
#include "uvms/config/config.h"
#include "uvms/config/models.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/plant/current_model.h"
#include "uvms/plant/hydrodynamics.h"
#include "uvms/plant/thrusters.h"
#include "uvms/plant/world.h"

namespace uvms::plant {

struct SimSpec {
  double physics_step_s = 0.001;    ///< Bullet step h [s]
  double control_period_s = 0.1;    ///< tick period T_s [s], an integer multiple of h
  double duration_s = 60.0;         ///< simulated time of a run [s]
  double truth_rate_hz = 30.0;      ///< SIM_TRUTH rate [Hz]
  int solver_iterations = 50;       ///< sequential-impulse iterations per step (contacts, and
                                    ///< the grasps with grasp_solver "bullet") [-]
  /// How the grasp constraints are solved: "direct" (default: an exact solve of the grasp
  /// constraints' linear system each step) or "bullet" (btMultiBodyFixedConstraint rows in
  /// Bullet's sequential-impulse solver, solver_iterations iterations; for cross-checks).
  std::string grasp_solver = "direct";
  /// The arm joints' viscous dampers (gearbox friction + servo damping): "explicit" (c qdot at
  /// the start of the step; stable only while h g c < 2, checked at construction) or
  /// "exponential" (each joint's damper integrated exactly for its effective inverse inertia g
  /// at the step's pose, the other torques held: the torque c_h qdot with
  /// c_h = (1 - exp(-h g c)) / (h g), stable at any step; docs/MODEL.md, "Arm joint drives").
  std::string joint_damper = "explicit";
  // Lockstep protocol (docs/ICD.md); the defaults are uvms/bus/lockstep_defaults.h.
  double retransmit_timeout_s = bus::kDefaultRetransmitTimeoutS;
  double lost_limit_s = bus::kDefaultLostLimitS;
  double hello_timeout_s = bus::kDefaultHelloTimeoutS;
  std::string on_lost = "abort";    ///< "abort" or "failsafe"
  bool rejoin = true;               ///< failsafe: a lost controller that speaks again rejoins
  /// a controller with no SIM_TICK for this long exits 4 [s]
  double tick_timeout_s = bus::kDefaultTickTimeoutS;
  double stale_command_limit_s = 0.5;  ///< real time: older commands trigger the failsafe [s]
  /// Real time: wall time the plant waits after tick k for the commands of tick k (at most half
  /// a period) before it runs the physics of [t_k, t_k+1) on the newest ones [s].
  double command_wait_s = 0.05;
};

struct VehicleModel {
  HydroParams hydro;                       ///< hull, origin at the CoG
  Eigen::Vector3d hull_size_m = Eigen::Vector3d(0.457, 0.575, 0.254);
  std::vector<ThrusterConfig> thrusters;
};

/// The arm model shared with the controllers (common/config/models.h).
using ArmModel = config::ArmModel;

struct ObjectModel {
  bool present = false;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< box edge lengths in O
  HydroParams hydro;                                 ///< origin at the CoG = box centre
  Eigen::Isometry3d X_WO0 = Eigen::Isometry3d::Identity();  ///< initial pose
};

/// One fault of a vehicle's hardware (truth_perturbation.faults; truth_perturbation.h).
struct HardwareFault {
  std::string kind;         ///< "thruster", "joint_friction" or "ft_bias"
  int index = -1;           ///< thruster or joint index (from 0); -1 for ft_bias
  double value = 0.0;       ///< thrust_scale [-] or coulomb_friction_nm [N m]
  Vector6 ft_bias = Vector6::Zero();  ///< ft_bias: [force N; torque N m] added in E
};

/// The factors truth_perturbation applied to one body (1 = unperturbed).
struct TruthFactors {
  double mass = 1.0, volume = 1.0;
  Eigen::Vector3d inertia = Eigen::Vector3d::Ones();
  Vector6 added_mass = Vector6::Ones(), linear_damping = Vector6::Ones(),
          quadratic_damping = Vector6::Ones();
};

struct VehicleSpec {
  /// The vehicle's own truth model (vehicles[i].vehicle_model, else the scenario's
  /// vehicle_model, perturbed); empty: PlantConfig::vehicle (configs built in code).
  std::optional<VehicleModel> model;
  TruthFactors truth_factors;
  std::vector<HardwareFault> faults;
  std::string name;
  std::string role;                         ///< "leader" or "follower" (the plant ignores it)
  Eigen::Vector3d grasp_point_O = Eigen::Vector3d::Zero();  ///< l_i in the object frame [m]
  double heading_rad = 0.0;                 ///< initial yaw of the vehicle [rad]
  math::ArmVector joints_rad;  ///< initial arm joints [rad], the arm model's m
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();     ///< no object: initial position [m]
  Eigen::Vector3d velocity_B = Eigen::Vector3d::Zero();     ///< initial body velocity [m/s]
  Eigen::Vector3d angular_velocity_B = Eigen::Vector3d::Zero();  ///< initial [rad/s]
};

struct SensorSpec {
  double nav_rate_hz = 10.0;
  double nav_position_noise_m = 0.0;
  double nav_rpy_noise_rad = 0.0;
  double nav_velocity_noise_m_s = 0.0;
  double nav_angular_velocity_noise_rad_s = 0.0;
  double ft_rate_hz = 10.0;
  double ft_force_noise_n = 0.0;
  double ft_torque_noise_nm = 0.0;
  double ft_force_bias_std_n = 0.0;
  double ft_torque_bias_std_nm = 0.0;
  double joints_rate_hz = 10.0;
  double joints_position_noise_rad = 0.0;
  double joints_velocity_noise_rad_s = 0.0;
  double altimeter_max_range_m = 50.0;
  double altimeter_noise_m = 0.0;
  /// Slow random walk of the F/T bias (0: a constant bias) [N/sqrt(s)], [N m/sqrt(s)].
  double ft_force_bias_walk = 0.0;
  double ft_torque_bias_walk = 0.0;
  /// sensors.nav.source: "plant" (<V>_NAV from the truth with white noise, published by the
  /// plant) or "onboard" (the plant publishes the raw sensor buses of `raw`; one uvms_nav per
  /// vehicle fuses them into <V>_NAV).
  std::string nav_source = "plant";
  bool onboard() const { return nav_source == "onboard"; }
  /// The raw sensors (sensors.imu, .dvl, .depth, .ahrs, .usbl), published in onboard mode.
  uvms::sensors::SensorSuiteSpec raw;
};

struct PlantConfig {
  std::string source_file;
  std::string name;
  uint64_t seed = 1;
  SimSpec sim;
  HydroEnvironment water;
  std::string current_model = "sinusoidal";
  CurrentModelParams current;
  WorldSpec world;
  std::optional<std::string> world_bt_file;  ///< load this .bt instead of rasterising
  VehicleModel vehicle;
  ArmModel arm;
  /// Vehicles without arm links (YAML `arm_model: none`): hull only, for validation of the
  /// hull's hydrodynamics against closed forms. Not allowed with an object. The arm model then
  /// keeps its defaults and joint readings are zero.
  bool hull_only = false;
  ObjectModel object;
  std::vector<VehicleSpec> vehicles;
  SensorSpec sensors;
  /// A `comms:` section (comms.enabled, default true): uvms_acomms runs the acoustic channel; the
  /// plant names <V>_MODEM_RX in every tick and publishes SIM_MODEM_GEOMETRY.
  bool comms = false;
  /// truth_perturbation was given (its factors in VehicleSpec::truth_factors and
  /// object_truth_factors; its seed and draw rule below).
  bool truth_perturbed = false;
  uint64_t truth_seed = 0;
  std::string truth_draw = "sign";
  TruthFactors object_truth_factors;
  /// The model of vehicle i as simulated (its own, else `vehicle`).
  const VehicleModel& VehicleModelOf(size_t i) const {
    return vehicles[i].model ? *vehicles[i].model : vehicle;
  }
};

/// Parses and validates the plant's part of a scenario.
/// @throws config::ConfigError naming the file, the key and what is expected.
PlantConfig LoadPlantConfig(const config::Node& root);

/// Parses the arm and vehicle models (shared with the controllers).
using config::LoadArmModel;
VehicleModel LoadVehicleModel(const config::Node& vehicle, const HydroEnvironment& water);

}  // namespace uvms::plant
