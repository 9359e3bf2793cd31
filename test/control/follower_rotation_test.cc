// UvmsController, follower branch: the gain `estimator.angular_feedforward` on the estimated
// angular velocity in the desired velocity of the impedance law (departure 7 of
// docs/CONTROL.md). 1 is the paper's eq20: v_d follows the object's rotation. 0: v_d has no
// angular part, so the follower damps the rotation. The translational part must not change.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "uvms/common/grasp.h"
#include "uvms/common/rotation.h"
#include "controller_load_error.h"
#include "uvms/config/config.h"
#include "uvms/ctrl/controller_config.h"
#include "uvms/ctrl/momentum_observer.h"
#include "uvms/ctrl/uvms_controller.h"

namespace uvms::ctrl {
namespace {

const std::string kPaperScenario = std::string(UVMS_SOURCE_DIR) + "/config/scenarios/paper_4uvms.yaml";

struct SpinResult {
  Vector6 v_desired = Vector6::Zero();
  Vector6 v_object = Vector6::Zero();
  Vector6 pose_error = Vector6::Zero();
};

// The follower UVMS1 on a vehicle that yaws in place at `rate` with its arm at the nominal
// joints, no F/T load: the object it holds turns at `rate` about z_W and its centre moves on a
// circle. Returns the last tick's v_d and measured object velocity after `seconds`.
SpinResult Spin(double feedforward, double rate, double seconds, int axis = 2, bool hold = false) {
  ControllerConfig cfg = LoadControllerConfig(config::Node::LoadFile(kPaperScenario), "UVMS1");
  cfg.estimate_angular_feedforward = feedforward;
  cfg.hold_roll_pitch = hold;
  UvmsController ctrl(cfg);
  const double dt = cfg.control_period_s;
  ControllerInputs in;
  in.p_WB = Eigen::Vector3d(0.0, -1.0, 10.0);
  in.q_m = cfg.nominal_joints;
  in.qdot_m = math::ArmVector::Zero(cfg.nominal_joints.size());
  in.w_WB_B = Eigen::Vector3d::Zero();
  in.w_WB_B(axis) = rate;  // about one body axis; only that Euler angle changes
  SpinResult r;
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int k = 0; k <= n; ++k) {
    in.t = k * dt;
    in.rpy_WB = Eigen::Vector3d::Zero();
    in.rpy_WB(axis) = rate * in.t;
    const ControllerOutputs out = ctrl.Step(in, dt);
    r.v_desired = out.v_desired;
    r.v_object = out.v_object;
    r.pose_error = out.pose_error;
  }
  return r;
}

TEST(FollowerRotation, FeedforwardOneFollowsTheRotationAsEq20) {
  const double rate = 0.05;  // rad/s, below the estimator's 0.5 rad/s bound
  const SpinResult r = Spin(1.0, rate, 10.0);
  // The measured object rotation is the vehicle's (rigid arm at fixed joints).
  EXPECT_NEAR(r.v_object(5), rate, 1e-6);
  // After 10 s (50 filter time constants of 0.2 s), v_d tracks it: steady-state lag of a
  // constant rate through the filter and the 0.03 rad funnel is below 2% of the rate.
  EXPECT_NEAR(r.v_desired(5), rate, 0.02 * rate);
  EXPECT_NEAR((r.v_desired.head<3>() - r.v_object.head<3>()).norm(), 0.0,
              0.05 * r.v_object.head<3>().norm());
}

TEST(FollowerRotation, FeedforwardZeroDampsRotationAndKeepsTheTranslation) {
  const double rate = 0.05;
  const SpinResult paper = Spin(1.0, rate, 10.0);
  const SpinResult damp = Spin(0.0, rate, 10.0);
  EXPECT_EQ(damp.v_desired.tail<3>().norm(), 0.0);
  // The estimator is the same; only the angular part of v_d is scaled.
  EXPECT_NEAR((damp.v_desired.head<3>() - paper.v_desired.head<3>()).norm(), 0.0, 1e-12);
  EXPECT_GT(damp.v_object.head<3>().norm(), 1e-3);  // the test does exercise translation
  // A half gain halves the angular part.
  const SpinResult half = Spin(0.5, rate, 10.0);
  EXPECT_NEAR(half.v_desired(5), 0.5 * paper.v_desired(5), 1e-12);
}

TEST(FollowerRotation, HoldRollPitchResistsARollTheEstimateFollows) {
  // The vehicle (and with it the object) rolls by 0.02 rad/s for 5 s: 0.1 rad. The estimate
  // follows within its funnel (rho_inf = 0.03 rad); with hold_roll_pitch the follower's
  // desired roll stays at the first tick's, so its pose error is the whole roll.
  const double rate = 0.02, seconds = 5.0;
  const SpinResult follow = Spin(0.0, rate, seconds, 0, false);
  const SpinResult hold = Spin(0.0, rate, seconds, 0, true);
  EXPECT_LT(std::abs(follow.pose_error(3)), 0.03);
  // The object's attitude is the vehicle's times a constant rotation, so the object turns by
  // 0.1 rad about x_W too, and the held pose error is a rotation of about 0.1 rad.
  EXPECT_GT(hold.pose_error.tail<3>().norm(), 0.09);
  EXPECT_LT(hold.pose_error.tail<3>().norm(), 0.11);
  // A yaw is still followed with the hold on.
  const SpinResult yaw = Spin(0.0, 0.05, 10.0, 2, true);
  EXPECT_LT(yaw.pose_error.tail<3>().norm(), 0.03);
}

TEST(FollowerLoad, FeedsForwardItsShareOfTheObjectsNetWeightAtTheGrasp) {
  // Departure 11. A follower on a vehicle at rest, first tick: its current estimate is still
  // 0, so the feed-forward is c_i J_iO^-T n_O(0): its share of the object's net weight (4.9 N
  // for the paper's frame), moved from the CoM to its grasp point (the lever adds a torque).
  ControllerConfig cfg = LoadControllerConfig(config::Node::LoadFile(kPaperScenario), "UVMS1");
  ASSERT_TRUE(cfg.object_load_feedforward);
  UvmsController ctrl(cfg);
  ControllerInputs in;
  in.p_WB = Eigen::Vector3d(0.0, -1.0, 10.0);
  in.q_m = cfg.nominal_joints;
  in.qdot_m = math::ArmVector::Zero(cfg.nominal_joints.size());
  const ControllerOutputs out = ctrl.Step(in, cfg.control_period_s);
  const Eigen::Matrix3d R_WO = math::RotationFromRpy(out.x_object.tail<3>());
  // X_EO is O seen from E: E's origin from O is -t_EO in E, i.e. -R_WE t_EO in W.
  const Eigen::Matrix3d R_WE = R_WO * cfg.X_EO.linear().transpose();
  const Eigen::Vector3d p_OE_W = -(R_WE * cfg.X_EO.translation());
  const Vector6 expected = cfg.load_share * math::GraspJacobianInverseTranspose(p_OE_W) *
                           ObjectBiasW(cfg.object, Vector6::Zero(), R_WO);
  EXPECT_NEAR((out.object_load_feedforward - expected).norm(), 0.0, 1e-9);
  // Upward (NED: -z) by c_i times the net weight.
  EXPECT_NEAR(out.object_load_feedforward(2), -cfg.load_share * cfg.object.net_weight_N, 1e-9);
  cfg.object_load_feedforward = false;
  UvmsController off(cfg);
  EXPECT_EQ(off.Step(in, cfg.control_period_s).object_load_feedforward.norm(), 0.0);
}

// Writes `body` after an include of the paper scenario into the build directory; returns the
// path.
std::string WriteOverPaper(const std::string& name, const std::string& body) {
  const std::string path = std::string(UVMS_TEST_TMP_DIR) + "/" + name + ".yaml";
  std::ofstream out(path);
  out << "include:\n  - " << kPaperScenario << "\n" << body;
  return path;
}

// A follower on a vehicle held at rest for `seconds`, its F/T sensor reading the wrench of its
// own push `push_W` (at E, in W) on the object: lambda = -push. Returns the last tick.
ControllerOutputs HoldWithPush(const ControllerConfig& cfg, const Vector6& push_W, double seconds) {
  UvmsController ctrl(cfg);
  ControllerInputs in;
  in.p_WB = Eigen::Vector3d(0.0, -1.0, 10.0);
  in.q_m = cfg.nominal_joints;
  in.qdot_m = math::ArmVector::Zero(cfg.nominal_joints.size());
  const double dt = cfg.control_period_s;
  ControllerOutputs out = ctrl.Step(in, dt);
  const Eigen::Matrix3d R_WO = math::RotationFromRpy(out.x_object.tail<3>());
  const Eigen::Matrix3d R_WE = R_WO * cfg.X_EO.linear().transpose();
  in.force_E = -(R_WE.transpose() * push_W.head<3>());
  in.torque_E = -(R_WE.transpose() * push_W.tail<3>());
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int k = 1; k <= n; ++k) {
    in.t = k * dt;
    out = ctrl.Step(in, dt);
  }
  return out;
}

TEST(FollowerLoad, SettlesWhereItsPushIsItsShareOfTheStaticLoad) {
  // Departure 11. At rest, eq. external_estimate reads a follower's own push as everyone's: its
  // desired wrench is then its own push, and eq10c adapts until that push is zero, which leaves
  // the load to the leader. With the share in its expected load, the law is at rest (z = 0, so
  // theta_d stops moving) exactly when the follower pushes its share c_i J^-T n_O(0), and it
  // is not at rest when it pushes nothing. (Vehicle observer off: the vehicle is held still.)
  ControllerConfig cfg = LoadControllerConfig(config::Node::LoadFile(kPaperScenario), "UVMS1");
  ASSERT_TRUE(cfg.object_load_feedforward);
  cfg.current_observer = false;
  cfg.disturbance_observer_rate = 0.0;
  const Vector6 share = HoldWithPush(cfg, Vector6::Zero(), 0.0).object_load_feedforward;
  ASSERT_GT(share.head<3>().norm(), 1.0);  // 1.2 N up: a quarter of the paper frame's 4.9 N net weight
  const ControllerOutputs at_share = HoldWithPush(cfg, share, 30.0);
  const ControllerOutputs no_push = HoldWithPush(cfg, Vector6::Zero(), 30.0);
  std::printf("at rest, 30 s: |z| = %.2e pushing the share (%.2f N), %.2e pushing nothing\n",
              at_share.z.norm(), share.head<3>().norm(), no_push.z.norm());
  EXPECT_LT(at_share.z.norm(), 1e-6);
  EXPECT_GT(no_push.z.norm(), 1e-3);
  // The paper's law without the share: pushing the share is not a rest point.
  cfg.object_load_feedforward = false;
  EXPECT_GT(HoldWithPush(cfg, share, 30.0).z.norm(), 1e-3);
}

TEST(FollowerDrag, DragEntriesOfThetaAreHeldAtZeroUnlessCompensationIsOn) {
  // Departure 7: a follower's reference is the object's own (lagged) motion, so cancelling its
  // own drag removes damping from the team; controller.estimator.drag_compensation: false holds
  // theta's d and q at 0 for followers. The leader keeps the full regressor.
  const auto root = config::Node::LoadFile(kPaperScenario);
  const ControllerConfig follower = LoadControllerConfig(root, "UVMS1");
  const ControllerConfig leader = LoadControllerConfig(root, "UVMS0");
  ASSERT_FALSE(follower.follower_drag_compensation);
  for (int j = 4; j < kNumTheta; ++j) {
    EXPECT_EQ(follower.impedance.theta0(j), 0.0) << j;
    EXPECT_EQ(follower.impedance.theta_max(j), 0.0) << j;
  }
  EXPECT_GT(leader.impedance.theta0.segment<3>(4).norm(), 1.0);
  EXPECT_GT(leader.impedance.theta_max.segment<6>(4).minCoeff(), 0.0);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(follower.impedance.theta0(j), leader.impedance.theta0(j)) << j;
  const std::string on = WriteOverPaper("drag_compensation_on", "controller: {estimator: {drag_compensation: true}}\n");
  const ControllerConfig paper = LoadControllerConfig(config::Node::LoadFile(on), "UVMS1");
  EXPECT_EQ((paper.impedance.theta0 - leader.impedance.theta0).norm(), 0.0);
}

using test::LoadError;

TEST(FollowerRotation, LoaderRefusesAGainOutsideZeroToOneNamingTheKey) {
  const std::string path = WriteOverPaper("angular_feedforward_1p5",
                                          "controller: {estimator: {angular_feedforward: 1.5}}\n");
  std::string what = LoadError(path, "UVMS1");
  EXPECT_NE(what.find("angular_feedforward"), std::string::npos) << what;
  EXPECT_NE(what.find(path), std::string::npos) << what;
  // The shipped defaults (controller_defaults.yaml): followers damp rotation, hold roll and
  // pitch, and carry their share of the object's weight and current drag (departures 7, 11).
  const ControllerConfig cfg = LoadControllerConfig(config::Node::LoadFile(kPaperScenario), "UVMS1");
  EXPECT_EQ(cfg.estimate_angular_feedforward, 0.0);
  EXPECT_TRUE(cfg.hold_roll_pitch);
  EXPECT_TRUE(cfg.object_load_feedforward);
  what = LoadError(WriteOverPaper("object_load_feedforward_word",
                                  "controller: {object_load_feedforward: maybe}\n"),
                   "UVMS1");
  EXPECT_NE(what.find("object_load_feedforward"), std::string::npos) << what;
  // A leader whose goal rolls the object, while the followers hold roll and pitch: refused,
  // naming the key and the remedy.
  what = LoadError(
      WriteOverPaper("goal_rolls_the_object",
                     "vehicles:\n"
                     "  - name: UVMS0\n    role: leader\n    grasp_point_m: [0.6, 0.6, 0.0]\n"
                     "    mission: {goal_position_m: [20.0, 0.0, 10.0], goal_rpy_rad: [0.2, 0.0, 0.0],\n"
                     "              workspace: {center_m: [10.0, 0.0, 10.0], radius_m: 16.0}}\n"
                     "  - {name: UVMS1, role: follower, grasp_point_m: [0.6, -0.6, 0.0]}\n"),
      "UVMS0");
  EXPECT_NE(what.find("goal_rpy_rad"), std::string::npos) << what;
  EXPECT_NE(what.find("hold_roll_pitch"), std::string::npos) << what;
}

}  // namespace
}  // namespace uvms::ctrl
