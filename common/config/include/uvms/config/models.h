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
struct ArmModel {
  math::ArmParams kinematics;
  std::array<double, 4> link_mass_kg{};
  std::array<double, 4> link_volume_m3{};
  std::array<double, 4> link_radius_m{};
  double link_drag_coefficient = 1.0;
  Eigen::Vector4d joint_lower_rad = Eigen::Vector4d::Constant(-3.1);
  Eigen::Vector4d joint_upper_rad = Eigen::Vector4d::Constant(3.1);
  Eigen::Vector4d joint_torque_limit_nm = Eigen::Vector4d::Constant(10.0);
  Eigen::Vector4d joint_damping_nm_s = Eigen::Vector4d::Constant(0.5);
  Eigen::Vector4d nominal_joints_rad = Eigen::Vector4d(0.0, 2.5, 1.5, 0.0);
  /// Joint-servo mode gains of the arm's own joint loop [N m/rad], [N m s/rad].
  Eigen::Vector4d servo_stiffness_nm_rad = Eigen::Vector4d::Constant(40.0);
  Eigen::Vector4d servo_damping_nms_rad = Eigen::Vector4d::Constant(2.0);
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
/// Parses `vehicle_model.thrusters` (8 thrusters, rank-6 allocation). @throws ConfigError.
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
Eigen::Vector4d AsVector4(const Node& n);
Eigen::Matrix<double, 6, 1> AsNonNegative6(const Node& n);
Eigen::Matrix<double, 6, 1> AsPositive6(const Node& n, const std::string& unit);

}  // namespace uvms::config
