// Free decay and step force of a hull (arm_model: none; acceptance criteria 2 and 3).
//
// The plant folds added mass into Bullet's scalar mass (m + max(Xu', Yv', Zw') = 32.2 kg for
// the BlueROV2) and applies the remainder (Xu' - 18.686 = -12.3 kg in surge, -11.6 kg in sway)
// from the previous step's acceleration (FoldAddedMass / FoldedHydroWrench). These tests are
// what validates that scheme: the hull must behave as (m + m_A) du/dt = -(d_lin + d_quad |u|) u
// per axis, with the full per-axis added mass, surge and sway included.
#include <cstdio>

#include <gtest/gtest.h>

#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

// A neutral hull (V = m / rho), CoB 0.01 m above the CoG, level: no restoring force or moment,
// so each axis is a decoupled 1-DoF decay (no Coriolis or Munk coupling for a motion along
// one body axis).
PlantConfig NeutralHull() {
  PlantConfig c = LoadTestConfig("hull_only.yaml");  // arm_model: none
  EXPECT_TRUE(c.hull_only);
  Trim(&c, StartQ(c, 0), 0.0);
  return c;
}

struct Axis {
  const char* name;
  int index;         // 0-2 linear (velocity_B), 3-5 angular (angular_velocity_B)
  double initial;    // initial velocity [m/s] or [rad/s]
};

class FreeDecay : public ::testing::TestWithParam<Axis> {};

// From an initial velocity, zero thrust: the body velocity at t = 1, 2, 5 s against an RK4
// integration (step 1e-5 s) of the 1-DoF decay with the full added mass, within 2%.
TEST_P(FreeDecay, FollowsTheDampedOdeWithin2Percent) {
  const Axis axis = GetParam();
  PlantConfig c = NeutralHull();
  if (axis.index < 3) {
    c.vehicles[0].velocity_B(axis.index) = axis.initial;
  } else {
    c.vehicles[0].angular_velocity_B(axis.index - 3) = axis.initial;
  }
  const HydroParams& h = c.vehicle.hydro;
  const double m_eff = axis.index < 3 ? h.mass + h.added_mass_diag(axis.index)
                                      : h.inertia_diag_G(axis.index - 3) + h.added_mass_diag(axis.index);
  Plant plant(c);
  double t_prev = 0.0;
  for (double t : {1.0, 2.0, 5.0}) {
    plant.Advance(static_cast<int>(std::llround((t - t_prev) / c.sim.physics_step_s)), nullptr);
    t_prev = t;
    const NavReading nav = plant.ReadNav(0);  // noise-free
    Vector6 nu;
    nu << nav.v_WB_B, nav.w_WB_B;
    const double ref = Rk4Decay(m_eff, h.linear_damping(axis.index), h.quadratic_damping(axis.index), 0.0,
                                axis.initial, t);
    std::printf("free decay %-5s t = %.0f s: plant %.6f, ODE %.6f, relative error %.2e\n", axis.name, t,
                nu(axis.index), ref, nu(axis.index) / ref - 1.0);
    EXPECT_NEAR(nu(axis.index) / ref, 1.0, 0.02) << axis.name << " at t = " << t;
    // Decoupled: every other component stays (numerically) zero.
    Vector6 others = nu;
    others(axis.index) = 0.0;
    EXPECT_LT(others.cwiseAbs().maxCoeff(), 1e-9) << axis.name << " at t = " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Hull, FreeDecay,
                         ::testing::Values(Axis{"surge", 0, 1.0}, Axis{"sway", 1, 0.8}, Axis{"heave", 2, 0.5},
                                           Axis{"yaw", 5, 1.0}),
                         [](const ::testing::TestParamInfo<Axis>& i) { return std::string(i.param.name); });

class StepForce : public ::testing::TestWithParam<Axis> {};

// From rest, a step body wrench (thrusters allocated exactly, no lag: time_constant_s = 0;
// damping switched off so that the inertia is isolated): the acceleration must be
// F / (m + m_A) of that axis within 2%. It is measured from the velocities at 20 ms and 100 ms:
// the lagged residual added mass converges geometrically with the factor
// (A_max - A_i) / (m + A_max) = 0.38 (surge), so after 20 steps the transient is 4e-9 of itself.
// The first step's acceleration F / (m + A_max) is printed for the record.
TEST_P(StepForce, InitialAccelerationIsForceOverMassPlusAddedMassWithin2Percent) {
  const Axis axis = GetParam();
  PlantConfig c = NeutralHull();
  for (auto& t : c.vehicle.thrusters) t.time_constant_s = 0.0;
  Vector6 w_B = Vector6::Zero();
  w_B(axis.index) = axis.initial;  // here: the step force [N] or torque [N m]
  const Eigen::VectorXd thrust = Allocate(c, w_B);
  const HydroParams& h = c.vehicle.hydro;
  const double m_eff = axis.index < 3 ? h.mass + h.added_mass_diag(axis.index)
                                      : h.inertia_diag_G(axis.index - 3) + h.added_mass_diag(axis.index);
  const double a_ref = axis.initial / m_eff;
  Plant plant(c);
  Plant::HydroSwitches sw;
  sw.damping = false;
  plant.SetHydroSwitches(sw);
  plant.SetCommand(0, thrust, Eigen::VectorXd::Zero(plant.num_joints(0)));
  auto velocity = [&](Plant& p) {
    const NavReading nav = p.ReadNav(0);
    Vector6 nu;
    nu << nav.v_WB_B, nav.w_WB_B;
    return nu(axis.index);
  };
  plant.Advance(1, nullptr);
  const double a_first = velocity(plant) / c.sim.physics_step_s;
  plant.Advance(19, nullptr);
  const double u20 = velocity(plant);
  plant.Advance(80, nullptr);
  const double u100 = velocity(plant);
  const double a = (u100 - u20) / 0.08;
  std::printf("step %-5s: acceleration %.6f, F/(m + m_A) %.6f, relative error %.2e; first step %.6f "
              "(F/(m + A_max) for a translation)\n", axis.name, a, a_ref, a / a_ref - 1.0, a_first);
  EXPECT_NEAR(a / a_ref, 1.0, 0.02) << axis.name;
}

INSTANTIATE_TEST_SUITE_P(Hull, StepForce,
                         ::testing::Values(Axis{"surge", 0, 40.0}, Axis{"sway", 1, 40.0}, Axis{"heave", 2, 40.0},
                                           Axis{"yaw", 5, 5.0}),
                         [](const ::testing::TestParamInfo<Axis>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace uvms::plant::test
