// Still water, zero thrust (acceptance criterion 1):
//  - a neutrally trimmed UVMS (weight = buoyancy of hull + arm, restoring moment zero, CoB
//    0.01 m above the hull's CoG, arm held by its gravity-compensation torques) stays put;
//  - a positively buoyant hull rises at the terminal speed its heave damping predicts.
#include <cstdio>

#include <gtest/gtest.h>

#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

// Every torque, force and position of the trimmed UVMS comes from the configuration and the DH
// kinematics of common/; the plant builds the same bodies with Bullet. Any inconsistency
// (a link COM in the wrong place, a buoyancy at the wrong point, a joint axis sign, a spurious
// force from the lagged added mass or the solver) shows as motion. The bound: 1 mm in 60 s.
TEST(PlantStillWater, NeutrallyTrimmedUvmsMovesLessThan1mmIn60s) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  const math::UvmsVector q0 = StartQ(c, 0);
  Trim(&c, q0, /*net_buoyancy_N=*/0.0);
  const Eigen::VectorXd tau_hold = GravityCompensation(c, q0);
  // The trim is exact: the whole UVMS's restoring wrench is zero at the start.
  const Wrench w0 = UvmsRestoringWrench(c, q0, q0.head<3>());
  ASSERT_LT(w0.force.norm(), 1e-9);
  ASSERT_LT(w0.torque.norm(), 1e-9);

  Plant plant(c);
  plant.SetCommand(0, Eigen::VectorXd::Zero(plant.num_thrusters(0)), tau_hold);
  const TruthSample s0 = plant.Truth();
  double max_move = 0.0, max_joint = 0.0, max_rot = 0.0;
  for (int k = 0; k < 60; ++k) {
    plant.Advance(1000, nullptr);
    const TruthSample s = plant.Truth();
    max_move = std::max(max_move, (s.p_WB[0] - s0.p_WB[0]).norm());
    max_joint = std::max(max_joint, (s.q_m[0] - s0.q_m[0]).cwiseAbs().maxCoeff());
    max_rot = std::max(max_rot, (s.rpy_WB[0] - s0.rpy_WB[0]).cwiseAbs().maxCoeff());
  }
  std::printf("neutral UVMS, 60 s: max hull displacement %.3e m, max joint change %.3e rad, "
              "max attitude change %.3e rad\n", max_move, max_joint, max_rot);
  EXPECT_LT(max_move, 1e-3);
  EXPECT_LT(max_joint, 1e-3);
  EXPECT_LT(max_rot, 1e-3);
}

// The same UVMS with its arm NOT held (zero joint torque) must move: the arm's net weight
// (0.32 kg in water) folds it down. This guards the test above against a plant that ignores
// link restoring forces altogether.
TEST(PlantStillWater, UnheldArmSags) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  Trim(&c, StartQ(c, 0), 0.0);
  Plant plant(c);
  const TruthSample s0 = plant.Truth();
  plant.Advance(2000, nullptr);
  const TruthSample s = plant.Truth();
  EXPECT_GT((s.q_m[0] - s0.q_m[0]).cwiseAbs().maxCoeff(), 1e-2);
}

// A hull without arm (arm_model: none), 5 N positively buoyant, level (CoB above CoG): it rises
// vertically, and its speed settles where the heave damping balances the net buoyancy,
// 33 w + 190 w^2 = 5 N (TerminalHeaveSpeed, closed form). The heave time constant is
// (m + Zw') / (d_lin + 2 d_quad |w|) = 0.46 s, so after 15 s the transient is e^-30 of itself.
// With the arm the closed form is ambiguous (each link's quadratic drag is per axis of the
// link, so a vertical motion also gets horizontal drag and a pitching moment): hull only.
TEST(PlantStillWater, BuoyantHullRisesAtTerminalHeaveSpeedWithin3Percent) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  c.hull_only = true;
  Trim(&c, StartQ(c, 0), /*net_buoyancy_N=*/5.0);
  const double w_ref = TerminalHeaveSpeed(c.vehicle.hydro, c.water);
  ASSERT_LT(w_ref, 0.0);  // NED: rising
  Plant plant(c);
  plant.Advance(15000, nullptr);
  const TruthSample s15 = plant.Truth();
  plant.Advance(5000, nullptr);
  const TruthSample s20 = plant.Truth();
  const double w_mean = (s20.p_WB[0].z() - s15.p_WB[0].z()) / 5.0;  // NED heave velocity [m/s]
  const double w_end = (Eigen::Matrix3d(math::RotationFromRpy(s20.rpy_WB[0])) * s20.v_WB_B[0]).z();
  std::printf("buoyant hull: terminal heave speed %.6f m/s (mean over 15-20 s), %.6f m/s at 20 s, "
              "closed form %.6f m/s, error %.3e\n", w_mean, w_end, w_ref, std::abs(w_mean / w_ref - 1.0));
  EXPECT_NEAR(w_mean / w_ref, 1.0, 0.03);
  EXPECT_NEAR(w_end / w_ref, 1.0, 0.03);
  // It rises straight up: no horizontal drift, no rotation.
  EXPECT_LT((s20.p_WB[0] - s15.p_WB[0]).head<2>().norm(), 1e-6);
  EXPECT_LT(s20.rpy_WB[0].head<2>().cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace uvms::plant::test
