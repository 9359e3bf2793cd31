#pragma once
/// <V>_CMD (actuator_cmd_t, docs/ICD.md) to and from plain values: what a controller sends
/// and what the plant applies.
#include <Eigen/Core>

#include "uvms/actuator_cmd_t.hpp"

namespace uvms::bus {

/// One vehicle's actuator setpoints: 8 thrusters [N], 4 joint torques [N m] (feed-forward in
/// servo mode) and, in joint-servo mode, the arm's joint angle references [rad].
struct ActuatorCommand {
  Eigen::VectorXd thrust = Eigen::VectorXd::Zero(8);
  Eigen::Vector4d joint_torque = Eigen::Vector4d::Zero();
  bool joint_servo = false;
  Eigen::Vector4d joint_position = Eigen::Vector4d::Zero();
};

/// The all-off command: 8 thrusters and 4 joint torques at zero, torque mode; utime and tick
/// 0 (the lockstep client stamps them).
actuator_cmd_t OffCommand();

/// The command as a message (utime and tick 0, as OffCommand).
actuator_cmd_t ToCommandMessage(const ActuatorCommand& c);

/// The setpoints of a checked command (validate.h CheckCommand: 8 thrusters, 4 joints, 0 or
/// 4 joint references).
ActuatorCommand FromCommandMessage(const actuator_cmd_t& m);

}  // namespace uvms::bus
