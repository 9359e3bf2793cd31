#pragma once
/// <V>_CMD (actuator_cmd_t, docs/ICD.md) to and from plain values: what a controller sends
/// and what the plant applies.
#include <Eigen/Core>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/bus/validate.h"

namespace uvms::bus {

/// One vehicle's actuator setpoints: n thrusters [N], m joint torques [N m] (feed-forward in
/// servo mode) and, in joint-servo mode, the arm's m joint angle references [rad]; n and m are
/// the vehicle's (its thruster layout, its arm's DH rows), the vectors' sizes.
struct ActuatorCommand {
  Eigen::VectorXd thrust;
  Eigen::VectorXd joint_torque;
  bool joint_servo = false;
  Eigen::VectorXd joint_position;  ///< m entries in servo mode
  /// All off for a vehicle with `counts`: zero thrust and torque, torque mode.
  static ActuatorCommand Off(const ActuatorCounts& counts);
};

/// The all-off command of a vehicle with `counts`: its thrusters and joint torques at zero,
/// torque mode; utime and tick 0 (the lockstep client stamps them).
actuator_cmd_t OffCommand(const ActuatorCounts& counts);

/// The command as a message (utime and tick 0, as OffCommand); its counts are the vectors'
/// sizes (joint_position must have joint_torque's size in servo mode).
actuator_cmd_t ToCommandMessage(const ActuatorCommand& c);

/// The setpoints of a checked command (validate.h CheckCommand: the vehicle's counts, 0 or
/// num_joints joint references).
ActuatorCommand FromCommandMessage(const actuator_cmd_t& m);

}  // namespace uvms::bus
