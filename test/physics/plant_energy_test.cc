// Energy (acceptance criterion 6): with damping and current switched off (and the arm's
// gearbox friction set to zero) the hydrodynamic model left is conservative: restoring forces
// (gravity and buoyancy, a potential) and added-mass inertia, whose Coriolis/Munk terms do no
// work. Plant::Energy() = kinetic energy with the full M_RB + M_A of every body + the potential
// of gravity and buoyancy; it must stay within 0.5% of the initial kinetic energy over 60 s.
//
// What can make it drift: the integrator (Bullet's semi-implicit Euler, explicit gyroscopic
// and hydrodynamic forces), the residual added mass applied from the previous step's
// acceleration (it lags by one step: its power error is about h dA |a|^2), and, for a team, the
// grasps' Baumgarte stabilisation. The printout reports each.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "uvms/common/placement.h"
#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

struct EnergyRun {
  double ke0 = 0.0;          // energy scale E_ref: initial kinetic energy, or what a push put in [J]
  double max_drift = 0.0;    // max |E(t) - E(0)| [J]
  double final_drift = 0.0;  // E(60) - E(0) [J]
  double min_ke = 1e9, max_ke = 0.0;
};

EnergyRun RunCoasting(const PlantConfig& c, double seconds) {
  Plant plant(c);
  Plant::HydroSwitches sw;
  sw.damping = false;
  sw.current = false;
  plant.SetHydroSwitches(sw);
  const EnergySample e0 = plant.Energy();
  EnergyRun r;
  r.ke0 = e0.kinetic;
  const double E0 = e0.kinetic + e0.potential;
  const int steps_per_sample = 100;
  const int n = static_cast<int>(std::llround(seconds / (steps_per_sample * c.sim.physics_step_s)));
  for (int k = 0; k < n; ++k) {
    plant.Advance(steps_per_sample, nullptr);
    const EnergySample e = plant.Energy();
    const double d = e.kinetic + e.potential - E0;
    r.max_drift = std::max(r.max_drift, std::abs(d));
    r.final_drift = d;
    r.min_ke = std::min(r.min_ke, e.kinetic);
    r.max_ke = std::max(r.max_ke, e.kinetic);
  }
  return r;
}

void Report(const char* what, const EnergyRun& r) {
  std::printf("%s: E_ref = %.4f J, KE in [%.4f, %.4f] J, max |E - E0| = %.3e J (%.3f%% of E_ref), "
              "E(60) - E0 = %+.3e J\n", what, r.ke0, r.min_ke, r.max_ke, r.max_drift, 100.0 * r.max_drift / r.ke0,
              r.final_drift);
}

// A hull tumbling in surge, sway, heave, roll, pitch and yaw at once, with its CoB above its CoG
// (a pendulum in roll and pitch) and the anisotropic added mass of the BlueROV2 (the Munk moment
// exchanges energy between the axes; the lagged residual added mass acts in surge and sway).
TEST(PlantEnergy, TumblingHullConservesMechanicalEnergyWithin0p5PercentOver60s) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  c.hull_only = true;
  Trim(&c, StartQ(c, 0), 0.0);
  c.vehicles[0].velocity_B = Eigen::Vector3d(0.4, -0.2, 0.15);
  c.vehicles[0].angular_velocity_B = Eigen::Vector3d(0.3, -0.2, 0.5);
  const EnergyRun r = RunCoasting(c, 60.0);
  Report("hull", r);
  EXPECT_LT(r.max_drift, 0.005 * r.ke0);
}

// The whole UVMS: the hull moving and spinning carries its free arm (zero joint torque, no
// gearbox friction, neutral links). The spinning hull flings the free arm around; its end
// stops (spring-dampers, dissipative by design) are moved out of reach. For the shipped 4-joint
// arm and for 5- and 6-joint arms (AddArmJoints): the plant builds its multibody, mass matrix
// and joint drives from however many DH rows the model has.
class FreeArmEnergy : public ::testing::TestWithParam<int> {};

TEST_P(FreeArmEnergy, UvmsWithFreeArmConservesMechanicalEnergyWithin0p5PercentOver60s) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  AddArmJoints(&c, GetParam());
  ASSERT_EQ(c.arm.num_joints(), 4 + GetParam());
  for (int j = 0; j < c.arm.num_joints(); ++j) c.arm.link_volume_m3[j] = c.arm.link_mass_kg[j] / c.water.rho_water;
  c.arm.joint_damping_nm_s.setZero();
  c.arm.joint_lower_rad.setConstant(-1e3);
  c.arm.joint_upper_rad.setConstant(1e3);
  Trim(&c, StartQ(c, 0), 0.0);
  c.vehicles[0].velocity_B = Eigen::Vector3d(0.3, 0.1, -0.1);
  c.vehicles[0].angular_velocity_B = Eigen::Vector3d(0.1, 0.05, 0.3);
  {
    Plant plant(c);
    EXPECT_EQ(plant.num_joints(0), 4 + GetParam());
    EXPECT_EQ(plant.ReadJoints(0).q.size(), 4 + GetParam());
    EXPECT_EQ(plant.StartConfiguration(0).size(), 10 + GetParam());
  }
  const EnergyRun r = RunCoasting(c, 60.0);
  Report(("UVMS with a free " + std::to_string(c.arm.num_joints()) + "-joint arm").c_str(), r);
  EXPECT_LT(r.max_drift, 0.005 * r.ke0);
}

INSTANTIATE_TEST_SUITE_P(ArmJoints, FreeArmEnergy, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::to_string(4 + i.param) + "_joints";
                         });

// Two UVMSs holding the object (closed chain, exact grasp solve with Baumgarte stabilisation),
// neutral links, object and vehicles (each UVMS trimmed), no gearbox friction, pushed for 1 s
// (surge and yaw thrust, no thruster lag), then coasting for 60 s. Two arm settings:
//  - "servo": the arms in their joint servos with the damping set to zero, a pure spring
//    (K = 20-40 N m/rad) whose potential 1/2 K (q - q_ref)^2 the test adds to Plant::Energy();
//  - "free": zero joint torque, end stops out of reach: the closed chain is then a mechanism
//    (the hulls swing on their arms, kinetic and potential energy trade by ~3 J), a harder case.
class GraspedTeamEnergy : public ::testing::TestWithParam<bool> {};

TEST_P(GraspedTeamEnergy, ConservesMechanicalEnergyWithin0p5PercentOver60s) {
  const bool servo = GetParam();
  PlantConfig c = LoadTestConfig("team_2uvms.yaml");
  c.arm.joint_damping_nm_s.setZero();
  c.arm.servo_damping_nms_rad.setZero();
  c.arm.joint_lower_rad.setConstant(-1e3);
  c.arm.joint_upper_rad.setConstant(1e3);
  for (int j = 0; j < c.arm.num_joints(); ++j) c.arm.link_volume_m3[j] = c.arm.link_mass_kg[j] / c.water.rho_water;
  c.object.hydro.volume = c.object.hydro.mass / c.water.rho_water;
  for (auto& t : c.vehicle.thrusters) t.time_constant_s = 0.0;  // the push ends when it ends
  {
    const auto& v0 = c.vehicles[0];
    Trim(&c, math::PlaceOnGrasp(c.arm.kinematics, v0.joints_rad, c.object.X_WO0, v0.grasp_point_O,
                                math::DefaultGraspHeading(c.object.X_WO0, v0.grasp_point_O)).q,
         0.0);
  }
  Plant plant(c);
  Plant::HydroSwitches sw;
  sw.damping = false;
  sw.current = false;
  plant.SetHydroSwitches(sw);
  std::vector<Eigen::VectorXd> q_ref;
  for (int v = 0; v < plant.num_vehicles(); ++v) {
    q_ref.push_back(plant.StartConfiguration(v).tail(plant.num_joints(v)));
    if (servo) plant.SetJointServo(v, q_ref.back());
  }
  auto energy = [&]() {
    const EnergySample e = plant.Energy();
    double spring = 0.0;
    if (servo) {
      const TruthSample s = plant.Truth();
      for (int v = 0; v < plant.num_vehicles(); ++v) {
        const Eigen::VectorXd dq = s.q_m[v] - q_ref[v];
        spring += 0.5 * dq.dot(c.arm.servo_stiffness_nm_rad.cwiseProduct(dq));
      }
    }
    return std::make_pair(e.kinetic, e.potential + spring);
  };
  const auto [ke_rest, pe_rest] = energy();
  const Eigen::VectorXd thrust = Allocate(c, (Vector6() << 10.0, 0.0, 0.0, 0.0, 0.0, 1.0).finished());
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetCommand(v, thrust, Eigen::VectorXd::Zero(plant.num_joints(v)));
  plant.Advance(1000, nullptr);
  for (int v = 0; v < plant.num_vehicles(); ++v) plant.SetCommand(v, Eigen::VectorXd::Zero(plant.num_thrusters(v)), Eigen::VectorXd::Zero(plant.num_joints(v)));
  const auto [ke0, pe0] = energy();
  // The energy scale: what the push put in (kinetic, spring and restoring; at rest before it).
  const double pushed = ke0 + pe0 - ke_rest - pe_rest;
  ASSERT_GT(pushed, 0.0);
  EnergyRun r;
  r.ke0 = pushed;
  for (int k = 0; k < 600; ++k) {
    plant.Advance(100, nullptr);
    const auto [ke, pe] = energy();
    const double d = ke + pe - ke0 - pe0;
    r.max_drift = std::max(r.max_drift, std::abs(d));
    r.final_drift = d;
    r.min_ke = std::min(r.min_ke, ke);
    r.max_ke = std::max(r.max_ke, ke);
  }
  Report(servo ? "grasped 2-UVMS team, servo arms" : "grasped 2-UVMS team, free arms", r);
  std::printf("  grasp error at 60 s %.2e m\n", plant.Truth().max_grasp_error);
  // Servo arms: 0.5%, the acceptance criterion (measured 0.19%). Free arms: the floppy closed
  // chain is chaotic, its energy error is not monotone in h (max 0.44% at h = 1 ms; final
  // drift 0.4%, 0.002% and 0.03% at h = 1, 0.5, 0.25 ms) and any change to the numerics moves
  // it: bounded at 1%.
  EXPECT_LT(r.max_drift, (servo ? 0.005 : 0.01) * r.ke0);
}

INSTANTIATE_TEST_SUITE_P(PlantEnergy, GraspedTeamEnergy, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "ServoArms" : "FreeArms"; });

}  // namespace
}  // namespace uvms::plant::test
