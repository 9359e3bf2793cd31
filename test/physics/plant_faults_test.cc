// Faults of the hardware as truth perturbations (truth_perturbation.faults, docs/MODEL.md
// "Truth and belief"): unmodelled Coulomb friction on a joint, a biased F/T sensor, a dead or
// weak thruster, through the real Plant.
#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "physics_test_util.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/truth_perturbation.h"

namespace uvms::plant::test {
namespace {

// Joint 0 (the arm's roll about the body's forward axis) of a free-floating UVMS in still
// water after `seconds` under a constant joint torque `tau0`, with Coulomb friction `f` on it.
double JointTravel(double tau0, double f, double seconds) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  MakeStillAndNoiseFree(&c);
  if (f > 0.0) c.vehicles[0].faults.push_back({"joint_friction", 0, f, Vector6::Zero()});
  Plant p(c);
  Eigen::Vector4d tau = Eigen::Vector4d::Zero();
  tau(0) = tau0;
  p.SetCommand(0, Eigen::VectorXd::Zero(8), tau);
  const double q0 = p.ReadJoints(0).q(0);
  p.Advance(static_cast<int>(std::lround(seconds / c.sim.physics_step_s)), nullptr);
  return p.ReadJoints(0).q(0) - q0;
}

TEST(PlantFaults, CoulombFrictionHoldsATorqueBelowItAndSubtractsItselfAbove) {
  // Joint 0 is balanced (the arm's weight lies along its axis at the start), so the commanded
  // torque alone drives it. Below the friction the joint sticks; above it, it slides as if
  // driven by the difference (Coulomb: |tau_f| = f while it slides).
  const double free_1 = JointTravel(0.5, 0.0, 1.0);
  const double stuck = JointTravel(0.5, 1.0, 1.0);
  const double sliding = JointTravel(1.5, 1.0, 1.0);
  std::printf("joint 0 travel in 1 s: free %.5f rad, stuck %.6f rad, sliding %.5f rad\n", free_1, stuck, sliding);
  ASSERT_GT(std::abs(free_1), 0.05) << "the torque must move the free joint for the test to mean anything";
  EXPECT_LT(std::abs(stuck), 0.01 * std::abs(free_1)) << "free " << free_1 << " rad, with friction " << stuck;
  // While it slides the friction is exactly f, so 1.5 N m against 1 N m is 0.5 N m free.
  EXPECT_NEAR(sliding, free_1, 1e-4 * std::abs(free_1)) << "1.5 N m - 1 N m of friction vs 0.5 N m free";
}

TEST(PlantFaults, FtBiasIsAddedToTheReadingExactly) {
  PlantConfig clean = LoadScenario("paper_4uvms.yaml");
  MakeStillAndNoiseFree(&clean);
  PlantConfig biased = clean;
  Vector6 bias;
  bias << 3.0, -1.0, 0.5, 0.1, 0.2, -0.3;
  biased.vehicles[2].faults.push_back({"ft_bias", -1, 0.0, bias});
  Plant a(clean), b(biased);
  a.Advance(200, nullptr);
  b.Advance(200, nullptr);
  for (int v = 0; v < 4; ++v) {
    const FtReading ra = a.ReadFt(v), rb = b.ReadFt(v);
    const Vector6 expected = v == 2 ? bias : Vector6::Zero();
    EXPECT_NEAR((rb.force_E - ra.force_E - expected.head<3>()).norm(), 0.0, 1e-9) << "vehicle " << v;
    EXPECT_NEAR((rb.torque_E - ra.torque_E - expected.tail<3>()).norm(), 0.0, 1e-9) << "vehicle " << v;
  }
}

TEST(PlantFaults, ThrustScaleFromTheConfigReachesTheThrusterAndTheTruthRecord) {
  const std::string yaml = std::string("include: [") + UVMS_PHYSICS_TEST_DIR +
                           "/single_uvms.yaml]\n"
                           "truth_perturbation:\n  faults:\n"
                           "    - {vehicle: UVMS0, thruster: 2, thrust_scale: 0.5}\n"
                           "    - {vehicle: UVMS0, thruster: 4, thrust_scale: 0.0}\n";
  const std::string path = std::string(UVMS_TEST_TMP_DIR) + "/thrust_scale.yaml";
  std::ofstream(path) << yaml;
  PlantConfig c = LoadPlantConfig(config::Node::LoadFile(path));
  ASSERT_TRUE(c.vehicles[0].model.has_value());
  EXPECT_EQ(c.VehicleModelOf(0).thrusters[2].efficiency, 0.5);
  EXPECT_EQ(c.VehicleModelOf(0).thrusters[4].efficiency, 0.0);
  EXPECT_EQ(c.VehicleModelOf(0).thrusters[3].efficiency, 1.0);
  const std::string json = TruthJson(c);
  EXPECT_NE(json.find("\"degraded_vehicles\": [\"UVMS0\"]"), std::string::npos) << json;
  // In the plant: thruster 2 delivers half its setpoint, thruster 4 nothing (after the lag).
  MakeStillAndNoiseFree(&c);
  Plant p(c);
  Eigen::VectorXd t = Eigen::VectorXd::Zero(8);
  t(2) = 20.0;
  t(4) = 20.0;
  p.SetCommand(0, t, Eigen::Vector4d::Zero());
  p.Advance(1000, nullptr);  // 1 s = 20 time constants of the lag
  const TruthSample s = p.Truth();
  EXPECT_NEAR(s.thrust[0](2), 10.0, 1e-6);
  EXPECT_EQ(s.thrust[0](4), 0.0);
}

TEST(PlantFaults, BadFaultsAreRefusedNamingTheKey) {
  const auto load = [](const std::string& fault) {
    const std::string path = std::string(UVMS_TEST_TMP_DIR) + "/bad_fault.yaml";
    std::ofstream(path) << "include: [" << UVMS_PHYSICS_TEST_DIR << "/single_uvms.yaml]\n"
                        << "truth_perturbation:\n  faults:\n    - " << fault << "\n";
    try {
      LoadPlantConfig(config::Node::LoadFile(path));
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(load("{vehicle: UVMS0, thruster: 8, thrust_scale: 0.0}").find("truth_perturbation.faults[0].thruster"), std::string::npos);
  EXPECT_NE(load("{vehicle: UVMS9, thruster: 1, thrust_scale: 0.0}").find("truth_perturbation.faults[0].vehicle"), std::string::npos);
  EXPECT_NE(load("{vehicle: UVMS0, thruster: 1, thrust_scale: 1.5}").find("thrust_scale"), std::string::npos);
  EXPECT_NE(load("{vehicle: UVMS0, joint: 4, coulomb_friction_nm: 1}").find("joint"), std::string::npos);
  EXPECT_NE(load("{vehicle: UVMS0, thruster: 1, joint: 1, thrust_scale: 0}").find("one fault per entry"), std::string::npos);
}

}  // namespace
}  // namespace uvms::plant::test
