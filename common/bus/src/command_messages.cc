#include "uvms/bus/command_messages.h"

namespace uvms::bus {

actuator_cmd_t OffCommand() {
  actuator_cmd_t cmd{};
  cmd.num_thrusters = 8;
  cmd.thrust.assign(8, 0.0);
  cmd.num_joints = 4;
  cmd.joint_torque.assign(4, 0.0);
  return cmd;
}

actuator_cmd_t ToCommandMessage(const ActuatorCommand& c) {
  actuator_cmd_t out = OffCommand();
  for (int i = 0; i < 8; ++i) out.thrust[static_cast<size_t>(i)] = c.thrust(i);
  for (int i = 0; i < 4; ++i) out.joint_torque[static_cast<size_t>(i)] = c.joint_torque(i);
  if (c.joint_servo) {
    out.num_joint_refs = 4;
    out.joint_position.assign(c.joint_position.data(), c.joint_position.data() + 4);
  }
  return out;
}

ActuatorCommand FromCommandMessage(const actuator_cmd_t& m) {
  ActuatorCommand c;
  for (int i = 0; i < 8; ++i) c.thrust(i) = m.thrust[static_cast<size_t>(i)];
  for (int i = 0; i < 4; ++i) c.joint_torque(i) = m.joint_torque[static_cast<size_t>(i)];
  c.joint_servo = m.num_joint_refs == 4;
  if (c.joint_servo) {
    for (int i = 0; i < 4; ++i) c.joint_position(i) = m.joint_position[static_cast<size_t>(i)];
  }
  return c;
}

}  // namespace uvms::bus
