#pragma once
/// The physical models that both the plant and the controllers read from a scenario (the
/// arm's geometry and limits, the thruster layout), parsed in one place.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "uvms/common/uvms_kinematics.h"
#include "uvms/config/config.h"

namespace uvms::config {

/// arm_model: geometry (DH, mount, tool), link masses/volumes/radii, joint limits and drives.
/// m = kinematics.num_joints() (the rows of `dh`, 1..math::kMaxArmJoints); every per-joint
/// list below has m entries (the loader refuses any other length). A default-constructed model
/// has no joints; LoadArmModel fills it.
struct ArmModel {
  math::ArmParams kinematics;
  std::vector<double> link_mass_kg;
  std::vector<double> link_volume_m3;
  std::vector<double> link_radius_m;
  double link_drag_coefficient = 1.0;
  math::ArmVector joint_lower_rad;
  math::ArmVector joint_upper_rad;
  math::ArmVector joint_torque_limit_nm;
  math::ArmVector joint_damping_nm_s;
  math::ArmVector nominal_joints_rad;
  /// Joint-servo mode gains of the arm's own joint loop [N m/rad], [N m s/rad].
  math::ArmVector servo_stiffness_nm_rad;
  math::ArmVector servo_damping_nms_rad;

  int num_joints() const { return kinematics.num_joints(); }
};

/// One thruster of vehicle_model.thrusters.
struct ThrusterSpec {
  Eigen::Vector3d position_B = Eigen::Vector3d::Zero();   ///< [m] in B
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitX(); ///< unit, in B
  double max_forward_N = 50.0;
  double max_reverse_N = 40.0;
  double time_constant_s = 0.05;
};

/// Parses `arm_model`. @throws ConfigError naming the key.
ArmModel LoadArmModel(const Node& arm);
/// Parses `vehicle_model.thrusters`: n >= 1 thrusters in `layout`, each with a unit
/// direction. The layout's allocation matrix may have any rank (a rank < 6 layout leaves some
/// DOF unactuated: the controller's allocation projects onto what it can produce, docs/MODEL.md).
/// @throws ConfigError naming the key.
std::vector<ThrusterSpec> LoadThrusters(const Node& thrusters);

/// Truth and belief (docs/MODEL.md, "Truth and belief"). The plant simulates the truth
/// sections `vehicle_model` (or a vehicle's own `vehicles[i].vehicle_model`), `arm_model`,
/// `object`, `water` and `sensors`, perturbed by `truth_perturbation`; the controllers and the
/// navigation processes read only the belief sections `nominal.vehicle_model`
/// (`vehicles[i].nominal.vehicle_model`), `nominal.arm_model`, `nominal.object`,
/// `nominal.water` and `nominal.sensors`, besides the scenario's geometry and mission. This
/// returns `root` with every belief section that the scenario does not give defaulted to the
/// truth section of the same name (the same files, before any perturbation), so that a
/// scenario without `nominal:` runs on a controller model equal to the unperturbed truth.
Node WithNominalDefaults(const Node& root);
/// What a controller or a navigation process may read: WithNominalDefaults(root) without the
/// truth sections (vehicle_model, arm_model, water, sensors, current, world,
/// truth_perturbation, every vehicles[i].vehicle_model, and of `object` everything but its
/// start pose). scripts/run_scenario.sh hands this (uvms_plant --print-belief) to every
/// uvms_ctrl and uvms_nav, so that none of them can read the truth.
Node BeliefOnly(const Node& root);
/// The nominal vehicle model of vehicles[i] (root from WithNominalDefaults):
/// vehicles[i].nominal.vehicle_model, else nominal.vehicle_model. @throws ConfigError.
Node NominalVehicleModel(const Node& root, size_t i);

/// Helpers shared by the loaders.
/// A list of exactly `m` numbers, one per arm joint (`m` = the arm model's DH rows); fails
/// naming the key and the expected count.
math::ArmVector AsJointVector(const Node& n, int m);
Eigen::Matrix<double, 6, 1> AsNonNegative6(const Node& n);
Eigen::Matrix<double, 6, 1> AsPositive6(const Node& n, const std::string& unit);

}  // namespace uvms::config
