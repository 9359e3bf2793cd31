// The grasps: start placement, kinematic consistency of Bullet's arm with the DH kinematics,
// and the force/torque sensor under a static load (acceptance criterion 5): sign, frame and
// point of the reading, for both grasp solvers (the exact "direct" solve and Bullet's
// btMultiBodyFixedConstraint).
#include <cstdio>

#include <fstream>

#include <gtest/gtest.h>

#include "uvms/common/placement.h"
#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

PlantConfig PaperStill() {
  PlantConfig c = LoadScenario("paper_4uvms.yaml");
  MakeStillAndNoiseFree(&c);
  return c;
}

// At t = 0 every end effector sits on its grasp point, with the orientation the DH kinematics
// give for the start configuration: Bullet's links (built from the DH table) and common/'s
// forward kinematics agree.
TEST(PlantGrasp, StartPlacementPutsEveryEndEffectorOnItsGraspPoint) {
  const PlantConfig c = PaperStill();
  Plant plant(c);
  const TruthSample s = plant.Truth();
  EXPECT_LT(s.max_grasp_error, 1e-6);
  for (int v = 0; v < plant.num_vehicles(); ++v) {
    const Eigen::Isometry3d X_WE = plant.EndEffectorPose(v);
    const Eigen::Vector3d p_grasp = c.object.X_WO0 * c.vehicles[v].grasp_point_O;
    const Eigen::Isometry3d X_WE_dh = math::ForwardKinematics(c.arm.kinematics, plant.StartConfiguration(v));
    std::printf("UVMS%d at t = 0: |p_WE - grasp point| = %.2e m, |R_WE - R_WE(DH)| = %.2e\n", v,
                (X_WE.translation() - p_grasp).norm(), (X_WE.linear() - X_WE_dh.linear()).norm());
    EXPECT_LT((X_WE.translation() - p_grasp).norm(), 1e-6) << "vehicle " << v;
    EXPECT_LT((X_WE.linear() - X_WE_dh.linear()).norm(), 1e-9) << "vehicle " << v;
  }
}

// While the team moves (thrusts, current, 2 s), Bullet's end-effector pose stays the DH
// forward kinematics of the truth configuration (to rounding), and the grasps hold.
TEST(PlantGrasp, BulletArmMatchesDhKinematicsWhileMoving) {
  PlantConfig c = LoadScenario("paper_4uvms.yaml");  // with the paper's current
  Plant plant(c);
  Eigen::VectorXd thrust(8);
  thrust << 6.0, -3.0, 4.0, -6.0, 5.0, -5.0, 2.0, 3.0;
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetCommand(v, thrust * (1.0 + 0.2 * v), Eigen::VectorXd::Zero(plant.num_joints(v)));
  double worst_pose = 0.0, worst_grasp = 0.0;
  for (int k = 0; k < 20; ++k) {
    plant.Advance(100, nullptr);
    const TruthSample s = plant.Truth();
    worst_grasp = std::max(worst_grasp, s.max_grasp_error);
    for (int v = 0; v < plant.num_vehicles(); ++v) {
      const Eigen::Isometry3d X = plant.EndEffectorPose(v);
      const Eigen::Isometry3d X_dh = math::ForwardKinematics(c.arm.kinematics, TruthQ(s, v));
      worst_pose = std::max({worst_pose, (X.translation() - X_dh.translation()).norm(),
                             (X.linear() - X_dh.linear()).norm()});
    }
  }
  std::printf("moving team, 2 s: max |X_WE(Bullet) - X_WE(DH)| = %.2e, max grasp error %.2e m\n", worst_pose,
              worst_grasp);
  EXPECT_LT(worst_pose, 1e-9);
  EXPECT_LT(worst_grasp, 1e-4);
}

// Start-up errors are ConfigErrors that say what to change (and a Plant that throws half-built
// cleans up after itself: no crash here).
TEST(PlantGrasp, StartErrorsAreConfigErrors) {
  {
    PlantConfig c = PaperStill();
    c.world.spheres.push_back(Sphere{c.object.X_WO0.translation() + Eigen::Vector3d(0.6, 0.6, 0.0), 0.5});
    try {
      Plant plant(c);
      ADD_FAILURE() << "an obstacle on a grasp point was accepted";
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("key 'world'"), std::string::npos) << e.what();
    }
  }
  {
    // An explicit joint damper beyond its stability limit (h c / I >= 2 at the wrist).
    PlantConfig c = PaperStill();
    c.sim.joint_damper = "explicit";
    c.sim.physics_step_s = 0.001;  // the other joints' dampers are stable at 1 ms
    c.arm.servo_damping_nms_rad(3) = 50.0;
    try {
      Plant plant(c);
      ADD_FAILURE() << "an unstable joint damper was accepted";
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("servo_damping_nms_rad[3]"), std::string::npos) << e.what();
    }
  }
}

// sim.joint_damper: exponential (the default): the same damper, far beyond the explicit limit
// at the default step, is accepted and stable: over 5 s with the arms holding their joints no
// joint velocity grows and the grasps hold.
TEST(PlantGrasp, ExponentialJointDamperIsStableFarBeyondTheExplicitLimit) {
  PlantConfig c = PaperStill();
  c.sim.joint_damper = "exponential";
  c.arm.servo_damping_nms_rad(3) = 50.0;
  Plant plant(c);
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetJointServo(v, plant.StartConfiguration(v).tail(plant.num_joints(v)));
  const int per_tick = static_cast<int>(std::llround(c.sim.control_period_s / c.sim.physics_step_s));
  for (int k = 0; k < 50; ++k) plant.Advance(per_tick, nullptr);
  const TruthSample s = plant.Truth();
  EXPECT_LT(s.max_grasp_error, 1e-4);
  for (int v = 0; v < plant.num_vehicles(); ++v) {
    const Eigen::VectorXd qd = plant.ReadJoints(v).qdot;
    EXPECT_LT(qd.cwiseAbs().maxCoeff(), 0.05) << "vehicle " << v;
  }
}

// A misspelt top-level section (here `arm` for `arm_model`) is an error naming the file, the
// line and the keys that are known, not a run with the defaults.
TEST(PlantGrasp, UnknownTopLevelSectionIsRefusedNamingFileAndKey) {
  const std::string path = ::testing::TempDir() + "/misspelt_section.yaml";
  {
    std::ofstream out(path);
    out << "include:\n  - " << UVMS_SOURCE_DIR << "/config/scenarios/paper_4uvms.yaml\n"
        << "arm: {joint_torque_limit_nm: [40.0, 40.0, 40.0, 40.0]}\n";
  }
  std::string what = "no throw";
  try {
    LoadPlantConfig(config::Node::LoadFile(path));
  } catch (const config::ConfigError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find(path + ":3"), std::string::npos) << what;
  EXPECT_NE(what.find("'arm'"), std::string::npos) << what;
  EXPECT_NE(what.find("arm_model"), std::string::npos) << what;  // lists what is known
}

// Contacts: the paper's team pushed straight at the first sphere obstacle (centre x = 7 m,
// radius 1 m) with 30 N per vehicle. It reaches the sphere at t ~ 12 s at 0.42 m/s; without
// contacts the object would be at x ~ 6.6 m at t = 16 s. The world's collision chunks must
// stop it (x < 5.6 m), count the contacts, and the grasps must hold through the impact (the
// exact grasp solve runs after Bullet's contact solve).
TEST(PlantGrasp, TeamDrivenIntoAnObstacleIsStoppedAndTheGraspsHold) {
  const PlantConfig c = PaperStill();
  Plant plant(c);
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetJointServo(v, plant.StartConfiguration(v).tail(plant.num_joints(v)));
  double max_grasp = 0.0;
  for (int k = 0; k < 160; ++k) {
    const TruthSample s = plant.Truth();
    for (int v = 0; v < plant.num_vehicles(); ++v) {
      const Eigen::Matrix3d R_WB = math::RotationFromRpy(s.rpy_WB[v]);
      Vector6 w = Vector6::Zero();
      w.head<3>() = R_WB.transpose() * Eigen::Vector3d(30.0, 0.0, -2.0);
      plant.SetCommand(v, Allocate(c, w), Eigen::VectorXd::Zero(plant.num_joints(v)));
    }
    plant.Advance(static_cast<int>(std::llround(c.sim.control_period_s / c.sim.physics_step_s)), nullptr);
    max_grasp = std::max(max_grasp, plant.Truth().max_grasp_error);
  }
  const TruthSample s = plant.Truth();
  std::printf("team into an obstacle, t = %.0f s: object x = %.3f m, %d contact(s), min clearance %.3f m, max grasp "
              "error %.2e m\n", s.t, s.p_WO.x(), s.collision_count, s.min_clearance, max_grasp);
  EXPECT_GT(s.collision_count, 0);
  EXPECT_LT(s.p_WO.x(), 5.6);
  EXPECT_LT(max_grasp, 1e-5);
}

struct StaticLoadCase {
  const char* name;
  std::string grasp_solver;
  Eigen::VectorXd joints;  // the arm's m; m > 4: AddArmJoints(m - 4) first
};

class StaticLoad : public ::testing::TestWithParam<StaticLoadCase> {};

// The paper's team in still water, every UVMS trimmed so that its own net buoyancy carries a
// quarter of the object's net weight (W = (m - rho V) g = 4.78 N), arms held by their joint
// servos: the team is in equilibrium and stays (C4-symmetric: level). Each UVMS is then a free
// body at rest, so the wrench the object exerts on its end effector is exactly minus the
// restoring wrench of that UVMS (hull and links, about E), and the readings of all grasps,
// rotated to W with the DH kinematics' R_WE, sum to the object's net weight (down, +z in NED).
// Tolerances: 1% of W for the sum (the acceptance criterion); 1% of W/4 for each vehicle's
// share and for its expected force; 1% (+ 1e-3 N m) for each expected torque. Measured: 2e-5
// relative for the sum, 1e-4 for each reading (the residual of the settling, 2e-7 m/s). The
// residual motion of the settled team is checked too (its drag would be the only other force).
// A wrong impulse sign gives -W, a reading in the wrong frame a rotated vector (the rotated-arm
// case turns E about the arm's roll axis), a torque about the wrong point a lever-arm error.
TEST_P(StaticLoad, FtReadingsSumToTheObjectsNetWeightAndMatchEachVehiclesBalance) {
  const StaticLoadCase tc = GetParam();
  PlantConfig c = PaperStill();
  c.sim.grasp_solver = tc.grasp_solver;
  AddArmJoints(&c, static_cast<int>(tc.joints.size()) - c.arm.num_joints());
  ASSERT_EQ(c.arm.num_joints(), tc.joints.size());
  for (auto& v : c.vehicles) v.joints_rad = tc.joints;
  const HydroParams& ho = c.object.hydro;
  const double W = (ho.mass - c.water.rho_water * ho.volume) * c.water.g;
  ASSERT_GT(W, 4.0);  // the paper's frame: 0.49 kg heavy in water
  {
    const auto& v0 = c.vehicles[0];
    const math::UvmsVector q0 = math::PlaceOnGrasp(c.arm.kinematics, v0.joints_rad, c.object.X_WO0, v0.grasp_point_O,
                                                  math::DefaultGraspHeading(c.object.X_WO0, v0.grasp_point_O)).q;
    Trim(&c, q0, W / 4.0);
    c.vehicle.hydro.r_BB_B = Eigen::Vector3d(0.0, 0.0, -0.01);  // keep the arm's moment: a real torque
  }
  Plant plant(c);
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetJointServo(v, c.vehicles[v].joints_rad);
  // Settle: the hulls swing on their arms' joint servos (period ~2 s, damping ratio ~0.2 with
  // the default servo gains); after 10 s the residual motion is < 1e-6 m/s.
  plant.Advance(10000, nullptr);
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.ReadFt(v);  // start the averaging window
  plant.Advance(5000, nullptr);
  const TruthSample s = plant.Truth();

  Eigen::Vector3d sum_W = Eigen::Vector3d::Zero();
  double max_speed = s.v_WO_W.norm();
  for (int v = 0; v < plant.num_vehicles(); ++v) {
    const FtReading ft = plant.ReadFt(v);
    const math::UvmsVector q = TruthQ(s, v);
    const Eigen::Isometry3d X_WE = math::ForwardKinematics(c.arm.kinematics, q);
    const Eigen::Vector3d f_W = X_WE.linear() * ft.force_E;
    const Eigen::Vector3d t_W = X_WE.linear() * ft.torque_E;
    const Wrench rest = UvmsRestoringWrench(c, q, X_WE.translation());
    sum_W += f_W;
    max_speed = std::max(max_speed, s.v_WB_B[v].norm());
    std::printf("%s UVMS%d: force (W) (%+.4f, %+.4f, %+.4f) N, expected (%+.4f, %+.4f, %+.4f); torque (W) "
                "(%+.4f, %+.4f, %+.4f) N m, expected (%+.4f, %+.4f, %+.4f)\n",
                tc.name, v, f_W.x(), f_W.y(), f_W.z(), -rest.force.x(), -rest.force.y(), -rest.force.z(), t_W.x(),
                t_W.y(), t_W.z(), -rest.torque.x(), -rest.torque.y(), -rest.torque.z());
    EXPECT_LT((f_W + rest.force).norm(), 0.01 * W / 4.0) << "vehicle " << v << ": force vs its own balance";
    EXPECT_LT((f_W - Eigen::Vector3d(0, 0, W / 4.0)).norm(), 0.01 * W / 4.0) << "vehicle " << v << ": share";
    EXPECT_LT((t_W + rest.torque).norm(), 0.01 * rest.torque.norm() + 1e-3) << "vehicle " << v << ": torque";
  }
  std::printf("%s: sum of F/T forces (W) (%+.5f, %+.5f, %+.5f) N, object net weight (0, 0, %+.5f) N, "
              "relative error %.2e; max speed %.2e m/s; grasp error %.2e m\n",
              tc.name, sum_W.x(), sum_W.y(), sum_W.z(), W, (sum_W - Eigen::Vector3d(0, 0, W)).norm() / W, max_speed,
              s.max_grasp_error);
  EXPECT_LT((sum_W - Eigen::Vector3d(0, 0, W)).norm(), 0.01 * W);
  EXPECT_LT(max_speed, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    Paper4Uvms, StaticLoad,
    ::testing::Values(StaticLoadCase{"direct", "direct", Eigen::Vector4d(0.0, 2.5, 1.5, 0.0)},
                      StaticLoadCase{"direct_rotated_arm", "direct", Eigen::Vector4d(0.6, 2.5, 1.5, 0.4)},
                      StaticLoadCase{"bullet", "bullet", Eigen::Vector4d(0.0, 2.5, 1.5, 0.0)},
                      StaticLoadCase{"bullet_rotated_arm", "bullet", Eigen::Vector4d(0.6, 2.5, 1.5, 0.4)},
                      // A 5-joint arm (a wrist pitch link after joint 4): the direct grasp solve
                      // over the 11 generalized velocities of each UVMS, and Bullet's.
                      StaticLoadCase{"direct_5_joints", "direct",
                                     (Eigen::VectorXd(5) << 0.6, 2.5, 1.5, 0.4, 0.3).finished()},
                      StaticLoadCase{"bullet_5_joints", "bullet",
                                     (Eigen::VectorXd(5) << 0.6, 2.5, 1.5, 0.4, 0.3).finished()}),
    [](const ::testing::TestParamInfo<StaticLoadCase>& i) { return std::string(i.param.name); });

// The exact grasp solve and Bullet's sequential-impulse btMultiBodyFixedConstraint solve the
// same constraints: over 5 s of scripted thrusts in the paper's current, the object
// trajectories of the two agree to within the iterative solver's residual, and so do the
// averaged F/T readings.
TEST(PlantGrasp, DirectAndBulletGraspSolversAgree) {
  PlantConfig c = LoadTestConfig("team_2uvms.yaml");
  c.sim.solver_iterations = 50;
  std::vector<TruthSample> runs;
  std::vector<std::vector<FtReading>> fts;
  for (const char* solver : {"direct", "bullet"}) {
    c.sim.grasp_solver = solver;
    Plant plant(c);
    const Eigen::VectorXd thrust =
        Allocate(c, (Vector6() << 8.0, 2.0, -3.0, 0.0, 0.0, 0.5).finished());
    for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetCommand(v, thrust, Eigen::VectorXd::Zero(plant.num_joints(v)));
    plant.Advance(4000, nullptr);
    for (int v = 0; v < plant.num_vehicles(); ++v) plant.ReadFt(v);
    plant.Advance(1000, nullptr);
    runs.push_back(plant.Truth());
    fts.emplace_back();
    for (int v = 0; v < plant.num_vehicles(); ++v) fts.back().push_back(plant.ReadFt(v));
  }
  const double dp = (runs[0].p_WO - runs[1].p_WO).norm();
  std::printf("direct vs bullet grasp solver, 5 s: object position difference %.3e m (moved %.3f m); grasp "
              "errors %.2e / %.2e m\n", dp, (runs[0].p_WO - c.object.X_WO0.translation()).norm(),
              runs[0].max_grasp_error, runs[1].max_grasp_error);
  EXPECT_LT(dp, 1e-3);
  for (size_t v = 0; v < fts[0].size(); ++v) {
    const double df = (fts[0][v].force_E - fts[1][v].force_E).norm();
    std::printf("  UVMS%zu F/T force (E) direct (%+.3f, %+.3f, %+.3f) bullet (%+.3f, %+.3f, %+.3f) N, difference %.3e\n",
                v, fts[0][v].force_E.x(), fts[0][v].force_E.y(), fts[0][v].force_E.z(), fts[1][v].force_E.x(),
                fts[1][v].force_E.y(), fts[1][v].force_E.z(), df);
    EXPECT_LT(df, 0.02 * fts[0][v].force_E.norm() + 0.05);
  }
}

}  // namespace
}  // namespace uvms::plant::test
