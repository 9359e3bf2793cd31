// UvmsController with models other than the shipped ones: its sizes come from the config (the
// arm's DH rows, the vehicle's thruster layout), and with a rank-5 layout (the BlueROV2 standard
// frame) the part of its body-wrench request that no thrust produces is dropped and reported
// (docs/CONTROL.md, departure 15).
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uvms/config/config.h"
#include "uvms/ctrl/controller_config.h"
#include "uvms/ctrl/thruster_allocation.h"
#include "uvms/ctrl/uvms_controller.h"

namespace uvms::ctrl {
namespace {

const std::string kConfigs = std::string(UVMS_SOURCE_DIR) + "/test/scenario/configs/";

ControllerInputs AtStart(const ControllerConfig& cfg) {
  ControllerInputs in;
  in.p_WB = Eigen::Vector3d(0.0, 0.0, 9.8);
  in.q_m = cfg.nominal_joints;
  in.qdot_m = math::ArmVector::Zero(cfg.nominal_joints.size());
  return in;
}

ThrusterAllocation AllocationOf(const ControllerConfig& cfg) {
  std::vector<ThrusterGeometry> g;
  for (const auto& t : cfg.thrusters) g.push_back({t.position_B, t.direction_B, t.max_forward_N, t.max_reverse_N});
  return ThrusterAllocation(g);
}

TEST(ControllerModels, SixThrusterVehicleDropsAndReportsThePitchItCannotMake) {
  const ControllerConfig cfg =
      LoadControllerConfig(config::Node::LoadFile(kConfigs + "station_standard.yaml"), "UVMS0");
  ASSERT_EQ(cfg.thrusters.size(), 6u);
  UvmsController ctrl(cfg);
  EXPECT_EQ(ctrl.num_thrusters(), 6);
  EXPECT_EQ(ctrl.num_joints(), 4);
  const ThrusterAllocation alloc = AllocationOf(cfg);
  ASSERT_EQ(alloc.rank(), 5);
  ControllerInputs in = AtStart(cfg);
  // Pitched 0.2 rad nose down and pitching: the levelling term asks for a pitch moment.
  in.rpy_WB = Eigen::Vector3d(0.0, 0.2, 0.0);
  in.w_WB_B = Eigen::Vector3d(0.0, 0.1, 0.0);
  const ControllerOutputs out = ctrl.Step(in, cfg.control_period_s);
  ASSERT_EQ(out.thrust.size(), 6);
  EXPECT_TRUE(out.thrust.allFinite());
  ASSERT_EQ(out.joint_torque.size(), 4);
  // What was dropped lies outside range(B) (P d = 0) and is not zero here; the thrust's own
  // wrench lies inside it.
  EXPECT_GT(out.unachievable_wrench_B.norm(), 1e-3);
  EXPECT_LT((alloc.range_projector() * out.unachievable_wrench_B).norm(),
            1e-9 * (1.0 + out.unachievable_wrench_B.norm()));
  const Vector6d achieved = alloc.allocation_matrix() * out.thrust;
  EXPECT_LT(std::abs(achieved.dot(out.unachievable_wrench_B)), 1e-9 * (1.0 + achieved.norm()));
}

TEST(ControllerModels, FiveJointArmSizesEverything) {
  const ControllerConfig cfg =
      LoadControllerConfig(config::Node::LoadFile(kConfigs + "station_arm5.yaml"), "UVMS0");
  ASSERT_EQ(cfg.arm.num_joints(), 5);
  UvmsController ctrl(cfg);
  EXPECT_EQ(ctrl.num_joints(), 5);
  EXPECT_EQ(ctrl.num_thrusters(), 8);
  ControllerInputs in = AtStart(cfg);
  const ControllerOutputs out = ctrl.Step(in, cfg.control_period_s);
  EXPECT_EQ(out.joint_torque.size(), 5);
  EXPECT_TRUE(out.joint_torque.allFinite());
  EXPECT_EQ(out.thrust.size(), 8);
  EXPECT_LT(out.unachievable_wrench_B.norm(), 1e-9);  // the Heavy: rank 6
  // Joint readings of another count are refused, naming the expected one.
  in.q_m = Eigen::Vector4d::Zero();
  in.qdot_m = Eigen::Vector4d::Zero();
  try {
    ctrl.Step(in, cfg.control_period_s);
    ADD_FAILURE() << "4 joint readings accepted for a 5-joint arm";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected the arm's 5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uvms::ctrl
