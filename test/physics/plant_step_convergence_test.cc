// Step convergence (acceptance criterion 7): the object's trajectory at a physics step stays
// within 1 cm of the one at a 4x finer step over 60 s of scripted commands: 1 ms with explicit
// joint dampers (the default before issue 22) against 0.25 ms, and the default now, 2.5 ms with
// the dampers exact per joint (sim.joint_damper: exponential), against 0.625 ms. The 2-UVMS team (test/physics/team_2uvms.yaml: the paper's object frame held at two
// opposite sides, the paper's sinusoidal current) stands in for the 4-UVMS scene to keep the
// 0.25 ms run short (240 000 steps); the scene's bodies, grasps and hydrodynamics are the same.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

// Commands: every vehicle holds small constant body-frame thrusts (a few N of surge, sway and
// heave, a yaw torque), re-sent every control period as a controller would; the arms hold
// their start joints in servo mode. Sampled once per second.
std::vector<TruthSample> RunTeam(double h, const std::string& joint_damper = "explicit") {
  PlantConfig c = LoadTestConfig("team_2uvms.yaml");
  c.sim.physics_step_s = h;
  c.sim.joint_damper = joint_damper;
  Plant plant(c);
  const std::array<Vector6, 2> wrench = {(Vector6() << 3.0, 1.0, -1.5, 0.0, 0.0, 0.3).finished(),
                                         (Vector6() << -2.0, 1.5, -1.0, 0.0, 0.0, -0.2).finished()};
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetJointServo(v, plant.StartConfiguration(v).tail(plant.num_joints(v)));
  const int per_tick = static_cast<int>(std::llround(c.sim.control_period_s / h));
  std::vector<TruthSample> out;
  for (int k = 0; k < 600; ++k) {
    for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetCommand(v, Allocate(c, wrench[v]), Eigen::VectorXd::Zero(plant.num_joints(v)));
    plant.Advance(per_tick, nullptr);
    if ((k + 1) % 10 == 0) out.push_back(plant.Truth());
  }
  return out;
}

// Fails unless the two runs stay within 1 cm of each other at every sample.
void Compare(const std::vector<TruthSample>& coarse, const std::vector<TruthSample>& fine, const char* hc,
             const char* hf) {
  ASSERT_EQ(coarse.size(), fine.size());
  double worst = 0.0, worst_t = 0.0, worst_rot = 0.0;
  for (size_t i = 0; i < coarse.size(); ++i) {
    ASSERT_NEAR(coarse[i].t, fine[i].t, 1e-9);
    const double d = (coarse[i].p_WO - fine[i].p_WO).norm();
    if (d > worst) {
      worst = d;
      worst_t = coarse[i].t;
    }
    const Eigen::Matrix3d dR = math::RotationFromRpy(coarse[i].rpy_WO).transpose() * math::RotationFromRpy(fine[i].rpy_WO);
    worst_rot = std::max(worst_rot, Eigen::AngleAxisd(dR).angle());
  }
  const TruthSample& end = fine.back();
  std::printf("step convergence, 60 s: object moved %.2f m; max |p_WO(%s) - p_WO(%s)| = %.3e m at t = %.0f s, "
              "max orientation difference %.3e rad; grasp errors %.1e / %.1e m\n",
              (end.p_WO - Eigen::Vector3d(0.0, 0.0, 30.0)).norm(), hc, hf, worst, worst_t, worst_rot,
              coarse.back().max_grasp_error, end.max_grasp_error);
  EXPECT_LT(worst, 0.01);
  // The team must really move, or the comparison says nothing.
  EXPECT_GT((end.p_WO - Eigen::Vector3d(0.0, 0.0, 30.0)).norm(), 1.0);
}

TEST(PlantStepConvergence, ObjectTrajectoryAt1msStaysWithin1cmOfThe0p25msOneOver60s) {
  Compare(RunTeam(0.001), RunTeam(0.00025), "1 ms", "0.25 ms");
}

// The scenarios' default (config/params/sim_defaults.yaml): h = 2.5 ms with the joint dampers
// integrated exactly per joint (sim.joint_damper: exponential), against 0.625 ms.
TEST(PlantStepConvergence, ObjectTrajectoryAtTheDefault2p5msStaysWithin1cmOfThe0p625msOneOver60s) {
  Compare(RunTeam(0.0025, "exponential"), RunTeam(0.000625, "exponential"), "2.5 ms", "0.625 ms");
}

}  // namespace
}  // namespace uvms::plant::test
