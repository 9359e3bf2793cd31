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

#include <gtest/gtest.h>

#include "uvms/common/placement.h"
#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

struct EnergyRun {
  double ke0 = 0.0;          // initial kinetic energy [J]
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
  std::printf("%s: KE(0) = %.4f J, KE in [%.4f, %.4f] J, max |E - E0| = %.3e J (%.3f%% of KE0), "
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
// gearbox friction; the links neutrally buoyant so that the arm stays off its end stops, whose
// damping would dissipate).
TEST(PlantEnergy, UvmsWithFreeArmConservesMechanicalEnergyWithin0p5PercentOver60s) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  for (int j = 0; j < 4; ++j) c.arm.link_volume_m3[j] = c.arm.link_mass_kg[j] / c.water.rho_water;
  c.arm.joint_damping_nm_s.setZero();
  Trim(&c, StartQ(c, 0), 0.0);
  c.vehicles[0].velocity_B = Eigen::Vector3d(0.3, 0.1, -0.1);
  c.vehicles[0].angular_velocity_B = Eigen::Vector3d(0.1, 0.05, 0.3);
  const EnergyRun r = RunCoasting(c, 60.0);
  Report("UVMS with a free arm", r);
  EXPECT_LT(r.max_drift, 0.005 * r.ke0);
}

// Two UVMSs holding the object (closed chain, exact grasp solve with Baumgarte stabilisation),
// free arms without gearbox friction, neutral links, object and vehicles (each UVMS trimmed),
// the team pushed for 1 s (surge and yaw thrust), then coasting for 60 s.
TEST(PlantEnergy, GraspedTeamConservesMechanicalEnergyWithin0p5PercentOver60s) {
  PlantConfig c = LoadTestConfig("team_2uvms.yaml");
  c.arm.joint_damping_nm_s.setZero();
  for (int j = 0; j < 4; ++j) c.arm.link_volume_m3[j] = c.arm.link_mass_kg[j] / c.water.rho_water;
  c.object.hydro.volume = c.object.hydro.mass / c.water.rho_water;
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
  const Eigen::VectorXd thrust = Allocate(c, (Vector6() << 10.0, 0.0, 0.0, 0.0, 0.0, 1.0).finished());
  plant.SetCommand(0, thrust, Eigen::Vector4d::Zero());
  plant.SetCommand(1, thrust, Eigen::Vector4d::Zero());
  plant.Advance(1000, nullptr);
  plant.SetCommand(0, Eigen::VectorXd::Zero(8), Eigen::Vector4d::Zero());
  plant.SetCommand(1, Eigen::VectorXd::Zero(8), Eigen::Vector4d::Zero());
  const EnergySample e0 = plant.Energy();
  const double E0 = e0.kinetic + e0.potential;
  EnergyRun r;
  r.ke0 = e0.kinetic;
  for (int k = 0; k < 600; ++k) {
    plant.Advance(100, nullptr);
    const EnergySample e = plant.Energy();
    const double d = e.kinetic + e.potential - E0;
    r.max_drift = std::max(r.max_drift, std::abs(d));
    r.final_drift = d;
    r.min_ke = std::min(r.min_ke, e.kinetic);
    r.max_ke = std::max(r.max_ke, e.kinetic);
  }
  Report("grasped 2-UVMS team", r);
  std::printf("grasped 2-UVMS team: grasp error at 60 s %.2e m\n", plant.Truth().max_grasp_error);
  EXPECT_LT(r.max_drift, 0.005 * r.ke0);
}

}  // namespace
}  // namespace uvms::plant::test
