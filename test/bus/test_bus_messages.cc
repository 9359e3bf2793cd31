// The message helpers of common/bus that the mains build and read their messages with
// (plant_messages.h, command_messages.h, ctrl_messages.h, nav_messages.h, modem_messages.h,
// events.h): every value lands in its field, the built messages pass validate.h, and what is
// read back from a built message is what went in.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uvms/bus/command_messages.h"
#include "uvms/bus/ctrl_messages.h"
#include "uvms/bus/events.h"
#include "uvms/bus/modem_messages.h"
#include "uvms/bus/nav_messages.h"
#include "uvms/bus/plant_messages.h"
#include "uvms/bus/validate.h"

namespace uvms::bus {
namespace {

constexpr ActuatorCounts kHeavy{8, 4};  // BlueROV2 Heavy, 4-joint arm

TEST(BusMessages, CommandRoundTrip) {
  const actuator_cmd_t off = OffCommand(kHeavy);
  EXPECT_EQ(CheckCommand(off, "UVMS0_CMD", kHeavy), "");
  EXPECT_EQ(off.num_joint_refs, 0);
  ActuatorCommand c = ActuatorCommand::Off(kHeavy);
  for (int i = 0; i < 8; ++i) c.thrust(i) = 0.5 * i - 1.0;
  c.joint_torque << 0.1, -0.2, 0.3, -0.4;
  const actuator_cmd_t torque_mode = ToCommandMessage(c);
  EXPECT_EQ(CheckCommand(torque_mode, "UVMS0_CMD", kHeavy), "");
  EXPECT_EQ(torque_mode.num_joint_refs, 0);
  c.joint_servo = true;
  c.joint_position << 1.0, 2.0, 3.0, 4.0;
  const actuator_cmd_t m = ToCommandMessage(c);
  ASSERT_EQ(CheckCommand(m, "UVMS0_CMD", kHeavy), "");
  const ActuatorCommand back = FromCommandMessage(m);
  EXPECT_EQ(back.thrust, c.thrust);
  EXPECT_EQ(back.joint_torque, c.joint_torque);
  EXPECT_TRUE(back.joint_servo);
  EXPECT_EQ(back.joint_position, c.joint_position);
  EXPECT_FALSE(FromCommandMessage(torque_mode).joint_servo);
}

// Each vehicle's command is checked against that vehicle's own counts, and a wrong count is
// named with what was expected (channel, field, count).
TEST(BusMessages, CommandCheckedAgainstTheVehiclesOwnCounts) {
  const ActuatorCounts standard{6, 5};  // BlueROV2 standard frame, a 5-joint arm
  const actuator_cmd_t six = OffCommand(standard);
  EXPECT_EQ(six.num_thrusters, 6);
  EXPECT_EQ(six.thrust.size(), 6u);
  EXPECT_EQ(six.num_joints, 5);
  EXPECT_EQ(CheckCommand(six, "UVMS1_CMD", standard), "");
  const std::string why = CheckCommand(OffCommand(kHeavy), "UVMS1_CMD", standard);
  EXPECT_NE(why.find("UVMS1_CMD: field 'num_thrusters' is 8, expected 6 thruster setpoints"),
            std::string::npos)
      << why;
  const std::string joints = CheckCommand(OffCommand({6, 4}), "UVMS1_CMD", standard);
  EXPECT_NE(joints.find("field 'num_joints' is 4, expected 5 joint torques"), std::string::npos)
      << joints;
  actuator_cmd_t servo = six;
  servo.num_joint_refs = 4;
  servo.joint_position.assign(4, 0.0);
  EXPECT_NE(CheckCommand(servo, "UVMS1_CMD", standard).find("'num_joint_refs' is 4, expected 0 (torque mode) or 5"),
            std::string::npos);
  // A count that matches but an array that does not is refused too.
  actuator_cmd_t short_array = six;
  short_array.thrust.pop_back();
  EXPECT_NE(CheckCommand(short_array, "UVMS1_CMD", standard), "");
  // Joints: the vehicle's arm.
  const joint_state_t j5 = ToJointStateMessage(5, Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(5),
                                               Eigen::VectorXd::Zero(5));
  EXPECT_EQ(CheckJoints(j5, "UVMS1_JOINTS", 5), "");
  EXPECT_NE(CheckJoints(j5, "UVMS1_JOINTS", 4).find("field 'num_joints' is 5, expected 4 joints"),
            std::string::npos);
}

TEST(BusMessages, ModemPacketsRoundTrip) {
  ModemFrame a{1, kModemBroadcast, 100, 150, {1, 2, 3}};
  ModemFrame b{2, 0, 110, 180, {4, 5}};
  const modem_packet_t rx = ToModemPacket(200, 7, 2, {a, b});
  ASSERT_EQ(CheckModemPacket(rx, "UVMS0_MODEM_RX", true, 3), "");
  EXPECT_EQ(rx.num_frames, 2);
  EXPECT_EQ(rx.num_bytes, 5);
  const auto frames = FramesOf(rx);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].src, 2);
  EXPECT_EQ(frames[1].dst, 0);
  EXPECT_EQ(frames[1].arrival_utime, 180);
  EXPECT_EQ(frames[1].payload, (std::vector<uint8_t>{4, 5}));
  // Vehicle 0 gets the broadcast of 1 and the frame addressed to it; vehicle 1 not its own.
  EXPECT_EQ(PayloadsFor(rx, 0).size(), 2u);
  EXPECT_EQ(PayloadsFor(rx, 1).size(), 0u);
  EXPECT_EQ(PayloadsFor(rx, 2), (std::vector<std::vector<uint8_t>>{{1, 2, 3}}));

  const modem_packet_t tx = ModemTxPacket(300, 4, 3, 1, {9, 9});
  ASSERT_EQ(CheckModemPacket(tx, "UVMS1_MODEM_TX", false, 3), "");
  EXPECT_EQ(tx.src, (std::vector<int32_t>{1}));
  EXPECT_EQ(tx.dst, (std::vector<int32_t>{kModemBroadcast}));
  EXPECT_EQ(tx.send_utime, (std::vector<int64_t>{300}));
  EXPECT_EQ(tx.arrival_utime, (std::vector<int64_t>{-1}));
  const modem_packet_t empty = ModemTxPacket(300, 5, 3, 1, {});
  EXPECT_EQ(empty.num_frames, 0);
  EXPECT_EQ(CheckModemPacket(empty, "UVMS1_MODEM_TX", false, 3), "");
}

TEST(BusMessages, GeometryAndSensors) {
  const std::vector<Eigen::Vector3d> p = {{1, 2, 3}, {-4, 5.5, 6}};
  const modem_geometry_t g = ToModemGeometryMessage(1000, 1, p);
  ASSERT_EQ(CheckModemGeometry(g, "SIM_MODEM_GEOMETRY"), "");
  EXPECT_EQ(ModemPositions(g), p);
  const wrench_t w = ToWrenchMessage(5, {1, 2, 3}, {4, 5, 6});
  EXPECT_EQ(CheckWrench(w, "UVMS0_FT"), "");
  EXPECT_EQ(w.torque[2], 6.0);
  const joint_state_t j = ToJointStateMessage(5, Eigen::Vector4d(1, 2, 3, 4), Eigen::Vector4d(5, 6, 7, 8),
                                              Eigen::Vector4d(9, 10, 11, 12));
  EXPECT_EQ(CheckJoints(j, "UVMS0_JOINTS", 4), "");
  EXPECT_EQ(j.effort, (std::vector<double>{9, 10, 11, 12}));
}

TEST(BusMessages, Truth) {
  TruthValues s;
  s.t = 1.5;
  s.p_WB = {{1, 2, 3}};
  s.rpy_WB = {{0.1, 0.2, 0.3}};
  s.v_WB_B = {{0, 0, 1}};
  s.q_m = {Eigen::VectorXd(Eigen::Vector4d(1, 2, 3, 4))};
  s.thrust = {Eigen::VectorXd::Constant(8, 2.0)};
  s.vehicle_clearance = {0.7};
  s.object_clearance = 3.0;
  const truth_t m = ToTruthMessage(s, {"UVMS0"}, 15, 2);
  EXPECT_EQ(m.utime, 1500000);
  EXPECT_EQ(m.tick, 15);
  EXPECT_EQ(m.vehicle_name, (std::vector<std::string>{"UVMS0"}));
  EXPECT_EQ(m.thrust[0], std::vector<double>(8, 2.0));
  EXPECT_EQ(m.object_clearance, -1.0);  // no object
  EXPECT_EQ(m.rejected_cmd_count, 2);
  s.has_object = true;
  EXPECT_EQ(ToTruthMessage(s, {"UVMS0"}, 15, 2).object_clearance, 3.0);
}

TEST(BusMessages, StatusAndEvents) {
  CtrlStatusValues c;
  c.leader = false;
  c.u(5) = 7.0;
  c.frames_sent = 3;
  const ctrl_status_t st = ToCtrlStatusMessage(10, 1, c);
  EXPECT_EQ(st.role, ctrl_status_t::ROLE_FOLLOWER);
  EXPECT_EQ(st.u[5], 7.0);
  EXPECT_EQ(st.frames_sent, 3);

  NavStatusValues n;
  n.health = kNavHealthDegraded;
  n.position_std << 1, 2, 3;
  n.sensors.resize(5);
  n.sensors[4].last_innovation << 0.1, 0.2, 0.3;
  const nav_status_t ns = ToNavStatusMessage(20, n);
  EXPECT_EQ(ns.num_sensors, 5);
  EXPECT_EQ(ns.health, nav_status_t::HEALTH_DEGRADED);
  EXPECT_EQ(ns.position_std[2], 3.0);
  EXPECT_EQ(ns.last_innovation[4], (std::vector<double>{0.1, 0.2, 0.3}));

  const event_t ev = ToEventMessage(30, kSeverityError, "uvms_test", "CODE", "UVMS0", "text");
  EXPECT_EQ(ev.severity, event_t::SEVERITY_ERROR);
  EXPECT_EQ(ev.source, "uvms_test");
  EXPECT_EQ(ev.code, "CODE");
  EXPECT_EQ(ev.vehicle, "UVMS0");
  EXPECT_EQ(ev.text, "text");
}

}  // namespace
}  // namespace uvms::bus
