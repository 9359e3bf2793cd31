#pragma once
/// The plant's truth and sensor readings as bus messages (docs/ICD.md): SIM_TRUTH, <V>_FT,
/// <V>_JOINTS and SIM_MODEM_GEOMETRY. Plain Eigen values in, so that the bus does not depend
/// on the plant (plant_sim/): uvms_plant copies its readings into these.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uvms/joint_state_t.hpp"
#include "uvms/modem_geometry_t.hpp"
#include "uvms/truth_t.hpp"
#include "uvms/wrench_t.hpp"

namespace uvms::bus {

/// Ground truth of one instant (the fields of truth_t; one entry per vehicle in the vectors,
/// in the scenario's order). Frames and units as in truth_t.
struct TruthValues {
  double t = 0.0;  ///< simulation time [s]
  bool has_object = false;
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero(), rpy_WO = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WO_W = Eigen::Vector3d::Zero(), w_WO_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p_WB, rpy_WB, v_WB_B;
  std::vector<Eigen::VectorXd> q_m;     ///< the vehicle's m joints [rad]
  std::vector<Eigen::VectorXd> thrust;  ///< the vehicle's n thrusters [N]
  std::vector<double> vehicle_clearance;
  Eigen::Vector3d current_W = Eigen::Vector3d::Zero();
  double min_clearance = 1e9;
  double object_clearance = 1e9;  ///< published as -1 without an object
  int collision_count = 0;
  double max_grasp_error = 0.0;
};

/// SIM_TRUTH: `names` the vehicles (as many as s.p_WB), `tick` the tick number, `rejected`
/// the actuator commands rejected so far. truth_t's arrays are rectangular: num_thrusters and
/// num_joints are the largest count of any vehicle, and a vehicle with fewer has its row
/// padded with zeros (docs/ICD.md).
truth_t ToTruthMessage(const TruthValues& s, const std::vector<std::string>& names,
                       int64_t tick, int rejected);

/// <V>_FT: force and torque on the end effector, in E [N, N m].
wrench_t ToWrenchMessage(int64_t utime, const Eigen::Vector3d& force_E,
                         const Eigen::Vector3d& torque_E);

/// <V>_JOINTS of the vehicle's m arm joints (the vectors' common size): angles [rad], rates
/// [rad/s], drive torques [N m].
joint_state_t ToJointStateMessage(int64_t utime, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& qdot, const Eigen::VectorXd& tau);

/// SIM_MODEM_GEOMETRY of tick `tick` at t_k: every vehicle's modem (hull) position p_WB [m].
modem_geometry_t ToModemGeometryMessage(int64_t utime, int64_t tick,
                                        const std::vector<Eigen::Vector3d>& p_WB);

/// The modem positions of a checked SIM_MODEM_GEOMETRY (validate.h), one per modem [m].
std::vector<Eigen::Vector3d> ModemPositions(const modem_geometry_t& m);

}  // namespace uvms::bus
