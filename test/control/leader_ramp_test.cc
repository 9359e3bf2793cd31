// The leader's start-up ramp (LeaderTrajectoryConfig.ramp_time, navigation_function.h): the
// desired velocity is s(t) v(x) with s = sin^2(pi/2 (t - t0)/T) for t - t0 < T and 1 after, a
// positive scalar on the field, so the team is not asked for a velocity step at t0 and the
// path (integral curve) is the unramped one.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "control/paper_like_world.h"
#include "test_utilities/eigen_compare.h"
#include "uvms/common/constants.h"
#include "uvms/ctrl/navigation_function.h"

namespace uvms {
namespace ctrl {
namespace {

using test::CompareMatrices;
using ::uvms::math::kPi;
constexpr double kRamp = 10.0;  // T [s]
constexpr double kT0 = 3.0;     // start time, not 0: the ramp is measured from Reset [s]

using test_world::PaperLikeWorld;

// Start: 20 m from the goal (the field is saturated, |v| = v_max, all the way in these
// tests), yaw 0.15 rad from the goal yaw (unsaturated orientation law: K_NF 0.15 = 0.075 < 0.1 rad/s).
Vector6d StartPose() {
  Vector6d p;
  p << 0.0, 0.3, 5.0, 0.0, 0.0, 0.1;
  return p;
}

LeaderTrajectoryConfig TrajectoryConfig(double ramp_time) {
  LeaderTrajectoryConfig c;
  c.rpy_goal = Eigen::Vector3d(0.0, 0.0, 0.25);
  c.max_angular_rate = 0.1;
  c.ramp_time = ramp_time;
  return c;
}

double RampFactor(double t) {
  const double tau = (t - kT0) / kRamp;
  if (tau >= 1.0) return 1.0;
  const double s = std::sin(0.5 * kPi * std::max(0.0, tau));
  return s * s;
}

std::vector<LeaderTrajectorySample> Sample(LeaderTrajectory* traj, double dt, int steps) {
  std::vector<LeaderTrajectorySample> out{traj->Current()};
  for (int i = 0; i < steps; ++i) out.push_back(traj->Step(dt));
  return out;
}

// Cumulative arc length of the sampled positions [m].
std::vector<double> ArcLength(const std::vector<LeaderTrajectorySample>& s) {
  std::vector<double> a{0.0};
  for (size_t i = 1; i < s.size(); ++i) {
    a.push_back(a.back() + (s[i].pose.head<3>() - s[i - 1].pose.head<3>()).norm());
  }
  return a;
}

TEST(LeaderRampTest, SpeedStartsAtZeroRisesMonotonicallyAndReachesTheFieldAfterT) {
  const NavigationFunction nf(PaperLikeWorld());
  LeaderTrajectory ramped(nf, TrajectoryConfig(kRamp), StartPose(), kT0);
  const double dt = 0.1;
  const auto s = Sample(&ramped, dt, 200);  // 20 s: the ramp and 10 s after it

  // At t0: no velocity and no acceleration (s(t0) = 0 and s'(t0) = 0).
  EXPECT_EQ(s[0].t, kT0);
  EXPECT_EQ(s[0].velocity.norm(), 0.0);
  EXPECT_EQ(s[0].acceleration.norm(), 0.0);

  const double v_max = nf.config().v_max;
  for (size_t i = 1; i < s.size(); ++i) {
    const double speed = s[i].velocity.head<3>().norm();
    ASSERT_TRUE(s[i].position_saturated) << "t = " << s[i].t;
    // The documented ramp shape on the saturated field: |v| = s(t) v_max.
    EXPECT_NEAR(speed, RampFactor(s[i].t) * v_max, 1e-12) << "t = " << s[i].t;
    if (s[i].t <= kT0 + kRamp + 1e-9) {
      EXPECT_GT(speed, s[i - 1].velocity.head<3>().norm()) << "not rising at t = " << s[i].t;
    } else {
      // After T: exactly the unramped law at the same state (a fresh unramped trajectory
      // started there).
      const LeaderTrajectory plain(nf, TrajectoryConfig(0.0), s[i].pose, s[i].t);
      const LeaderTrajectorySample p = plain.Current();
      EXPECT_TRUE(CompareMatrices(s[i].velocity, p.velocity, 1e-14)) << "t = " << s[i].t;
      EXPECT_TRUE(CompareMatrices(s[i].acceleration, p.acceleration, 1e-14)) << "t = " << s[i].t;
    }
  }
}

TEST(LeaderRampTest, RampedPathIsTheUnrampedPath) {
  const NavigationFunction nf(PaperLikeWorld());
  LeaderTrajectory ramped(nf, TrajectoryConfig(kRamp), StartPose(), kT0);
  LeaderTrajectory plain(nf, TrajectoryConfig(0.0), StartPose(), kT0);
  const double dt = 0.05;
  const int steps = 800;  // 40 s: past the first obstacle, 12 m along the path
  const auto a = Sample(&ramped, dt, steps);
  const auto b = Sample(&plain, dt, steps);
  const auto arc_a = ArcLength(a), arc_b = ArcLength(b);

  // Same curve: the point of the ramped path at arc length L is the point of the unramped path
  // at arc length L (linear interpolation between samples 15 mm apart: < 1e-4 m of chord error
  // for the curvatures here).
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double L = arc_a[i];
    const auto it = std::upper_bound(arc_b.begin(), arc_b.end(), L);
    ASSERT_NE(it, arc_b.end());
    const size_t j = static_cast<size_t>(it - arc_b.begin());  // arc_b[j-1] <= L < arc_b[j]
    const double w = (L - arc_b[j - 1]) / (arc_b[j] - arc_b[j - 1]);
    const Eigen::Vector3d pb = (1.0 - w) * b[j - 1].pose.head<3>() + w * b[j].pose.head<3>();
    worst = std::max(worst, (a[i].pose.head<3>() - pb).norm());
  }
  std::printf("worst distance between the paths at equal arc length: %.2e m\n", worst);
  EXPECT_LT(worst, 1e-4) << "the ramped path leaves the unramped one";
  // The path turned (so the comparison is not trivially along a straight line).
  const Eigen::Vector3d d0 = (b[1].pose.head<3>() - b[0].pose.head<3>()).normalized();
  double min_cos = 1.0;
  for (size_t i = 1; i < b.size(); ++i) {
    min_cos = std::min(min_cos, d0.dot(b[i].velocity.head<3>().normalized()));
  }
  std::printf("largest turn of the path from its start direction: %.3f rad\n",
              std::acos(min_cos));
  EXPECT_LT(min_cos, std::cos(0.2));

  // The ramp only delays: both run at v_max after T, and the ramped one is behind by
  // v_max int_0^T (1 - s) dt = v_max T / 2 = 1.5 m.
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].position_saturated && b[i].position_saturated);
  }
  std::printf("unramped lead after %.0f s: %.6f m\n", steps * dt, arc_b.back() - arc_a.back());
  EXPECT_NEAR(arc_b.back() - arc_a.back(), nf.config().v_max * kRamp / 2.0, 1e-3);
}

TEST(LeaderRampTest, AccelerationIsTheDerivativeOfVelocityThroughTheRamp) {
  const NavigationFunction nf(PaperLikeWorld());
  LeaderTrajectory ramped(nf, TrajectoryConfig(kRamp), StartPose(), kT0);
  const double h = 0.01;
  const auto s = Sample(&ramped, h, static_cast<int>(std::lround((kRamp + 3.0) / h)));
  double worst = 0.0, largest = 0.0;
  for (size_t i = 1; i + 1 < s.size(); ++i) {
    // At t0 + T the ramp's s'' jumps (from -(pi/T)^2/2 to 0), so the velocity's second
    // derivative does and a central difference straddling it is off by ~h |jump| / 4 (4e-5
    // here): skip that one stencil; continuity of the acceleration there is checked below.
    if (std::abs(s[i].t - (kT0 + kRamp)) < 1.5 * h) continue;
    const Vector6d fd = (s[i + 1].velocity - s[i - 1].velocity) / (2.0 * h);
    EXPECT_TRUE(CompareMatrices(s[i].acceleration, fd, 1e-6)) << "t = " << s[i].t;
    worst = std::max(worst, (s[i].acceleration - fd).cwiseAbs().maxCoeff());
    largest = std::max(largest, s[i].acceleration.cwiseAbs().maxCoeff());
  }
  // Continuous acceleration through the end of the ramp (s'(T) = 0): consecutive samples
  // differ by at most h times the largest jerk (v_max (pi/T)^2 / 2 = 0.015 m/s^3, plus the
  // field's own), nowhere by a step.
  for (size_t i = 1; i < s.size(); ++i) {
    EXPECT_LT((s[i].acceleration - s[i - 1].acceleration).norm(), 0.03 * h) << "t = " << s[i].t;
  }
  // The ramp's own term rdot v is the dominant acceleration (v_max pi/(2T) = 0.047 m/s^2),
  // four orders of magnitude above the tolerance.
  std::printf("acceleration vs central difference: worst %.2e, largest entry %.3f m/s^2\n",
              worst, largest);
  EXPECT_GT(largest, 0.04);
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms
