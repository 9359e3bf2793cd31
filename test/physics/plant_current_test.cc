// A uniform constant current, zero thrust (acceptance criterion 4): the vehicle drifts with
// the water. Fossen's model is written on the velocity relative to the current, so the
// relative velocity decays like a free decay and the vehicle's velocity converges to the
// current's.
#include <cstdio>

#include <gtest/gtest.h>

#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

// The full UVMS (hull and arm), trimmed neutral with its arm held (as in the still-water test),
// starts at rest in a current of 0.29 m/s at 0.3 rad from its heading. Tolerance: 2% of |v_c|
// after 60 s. The slowest mode is sway, which has no linear damping: the relative sway
// velocity decays only like v0 / (1 + Yq v0 t / (m + Yv')) (Yq = 217 N s^2/m^2), from
// v0 = |v_c| sin(0.3 - 0.54) = 0.07 m/s to 1.6e-3 m/s = 0.55% of |v_c| at 60 s; the arm's drag
// weathervanes the vehicle a little. 2% bounds that with margin while still failing for a
// plant that, e.g., lets the current act on the hull only (the arm would then drag the
// vehicle to a different speed) or forgets the current's rotation term.
TEST(PlantCurrent, UvmsVelocityConvergesToTheCurrentWithin2PercentIn60s) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  const math::UvmsVector q0 = StartQ(c, 0);
  Trim(&c, q0, 0.0);
  const Eigen::Vector3d v_c(0.25, 0.15, 0.0);
  c.current.constant_v_W = v_c;
  Plant plant(c);
  plant.SetCommand(0, Eigen::VectorXd::Zero(plant.num_thrusters(0)), GravityCompensation(c, q0));
  plant.Advance(60000, nullptr);
  const TruthSample s = plant.Truth();
  const Eigen::Vector3d v_W = math::RotationFromRpy(s.rpy_WB[0]) * s.v_WB_B[0];
  const double err = (v_W - v_c).norm() / v_c.norm();
  std::printf("UVMS in a constant current after 60 s: v_W = (%.5f, %.5f, %.5f) m/s, current (%.2f, %.2f, "
              "%.2f), |v - v_c| / |v_c| = %.2e; heading change %.3f rad\n",
              v_W.x(), v_W.y(), v_W.z(), v_c.x(), v_c.y(), v_c.z(), err, s.rpy_WB[0].z() - q0(5));
  EXPECT_LT(err, 0.02);
}

// A hull heading along the current: the relative surge velocity u_r = u - v_c obeys the free
// decay (m + Xu') du_r/dt = -(Xu + Xuu |u_r|) u_r from u_r(0) = -v_c; the body velocity at
// t = 1, 2, 5 s against RK4, within 2% of v_c (the velocity itself starts at 0).
TEST(PlantCurrent, HullSpinUpInAnAlignedCurrentFollowsTheOde) {
  PlantConfig c = LoadTestConfig("single_uvms.yaml");
  c.hull_only = true;
  c.vehicles[0].heading_rad = 0.0;
  Trim(&c, StartQ(c, 0), 0.0);
  const double v_c = 0.3;
  c.current.constant_v_W = Eigen::Vector3d(v_c, 0.0, 0.0);
  const HydroParams& h = c.vehicle.hydro;
  Plant plant(c);
  double t_prev = 0.0;
  for (double t : {1.0, 2.0, 5.0}) {
    plant.Advance(static_cast<int>(std::llround((t - t_prev) / c.sim.physics_step_s)), nullptr);
    t_prev = t;
    const double u = plant.ReadNav(0).v_WB_B.x();
    const double u_ref = v_c + Rk4Decay(h.mass + h.added_mass_diag(0), h.linear_damping(0), h.quadratic_damping(0),
                                        0.0, -v_c, t);
    std::printf("hull in a current, t = %.0f s: u = %.6f m/s, ODE %.6f m/s, error %.2e of v_c\n", t, u, u_ref,
                (u - u_ref) / v_c);
    EXPECT_NEAR(u, u_ref, 0.02 * v_c) << "t = " << t;
  }
}

}  // namespace
}  // namespace uvms::plant::test
