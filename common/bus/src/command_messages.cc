#include "uvms/bus/command_messages.h"

namespace uvms::bus {

ActuatorCommand ActuatorCommand::Off(const ActuatorCounts& counts) {
  ActuatorCommand c;
  c.thrust = Eigen::VectorXd::Zero(counts.thrusters);
  c.joint_torque = Eigen::VectorXd::Zero(counts.joints);
  c.joint_position = Eigen::VectorXd::Zero(counts.joints);
  return c;
}

actuator_cmd_t OffCommand(const ActuatorCounts& counts) {
  actuator_cmd_t cmd{};
  cmd.num_thrusters = counts.thrusters;
  cmd.thrust.assign(static_cast<size_t>(counts.thrusters), 0.0);
  cmd.num_joints = counts.joints;
  cmd.joint_torque.assign(static_cast<size_t>(counts.joints), 0.0);
  return cmd;
}

actuator_cmd_t ToCommandMessage(const ActuatorCommand& c) {
  actuator_cmd_t out{};
  out.num_thrusters = static_cast<int32_t>(c.thrust.size());
  out.thrust.assign(c.thrust.data(), c.thrust.data() + c.thrust.size());
  out.num_joints = static_cast<int32_t>(c.joint_torque.size());
  out.joint_torque.assign(c.joint_torque.data(), c.joint_torque.data() + c.joint_torque.size());
  if (c.joint_servo) {
    out.num_joint_refs = static_cast<int32_t>(c.joint_position.size());
    out.joint_position.assign(c.joint_position.data(),
                              c.joint_position.data() + c.joint_position.size());
  }
  return out;
}

ActuatorCommand FromCommandMessage(const actuator_cmd_t& m) {
  ActuatorCommand c;
  c.thrust = Eigen::Map<const Eigen::VectorXd>(m.thrust.data(), static_cast<Eigen::Index>(m.thrust.size()));
  c.joint_torque = Eigen::Map<const Eigen::VectorXd>(m.joint_torque.data(),
                                                     static_cast<Eigen::Index>(m.joint_torque.size()));
  c.joint_servo = m.num_joint_refs > 0 && m.num_joint_refs == m.num_joints;
  c.joint_position = c.joint_servo
                         ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(
                               m.joint_position.data(),
                               static_cast<Eigen::Index>(m.joint_position.size())))
                         : Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.joint_torque.size()));
  return c;
}

}  // namespace uvms::bus
