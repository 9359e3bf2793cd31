#include "uvms/ctrl/navigation_function.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "control/paper_like_world.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/thrown_message.h"
#include "uvms/common/constants.h"

namespace uvms {
namespace ctrl {
namespace {

using test::ThrownMessage;

using test::CompareMatrices;
using ::uvms::math::kPi;

using test_world::PaperLikeWorld;

// Uniform free points of `nf` in the ball B(center, radius) with clearance >= min_clearance.
std::vector<Eigen::Vector3d> RandomFreePoints(const NavigationFunction& nf,
                                              const Eigen::Vector3d& center, double radius,
                                              double min_clearance, int count,
                                              std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector3d offset(u(*rng), u(*rng), u(*rng));
    if (offset.norm() > 1.0) continue;
    const Eigen::Vector3d x = center + radius * offset;
    if (nf.Clearance(x) >= min_clearance) points.push_back(x);
  }
  return points;
}

TEST(NavigationFunctionTest, PhiAndVelocityVanishAtGoalAndPhiIsInUnitInterval) {
  const NavigationFunction nf(PaperLikeWorld());
  const Eigen::Vector3d goal = nf.config().p_W_goal;
  EXPECT_EQ(nf.Phi(goal), 0.0);
  EXPECT_EQ(nf.Direction(goal).norm(), 0.0);
  EXPECT_EQ(nf.DesiredVelocity(goal).norm(), 0.0);
  EXPECT_EQ(nf.DesiredAcceleration(goal).norm(), 0.0);
  std::mt19937_64 rng(1);
  int rounded_to_one = 0;
  for (const auto& x : RandomFreePoints(nf, nf.config().p_W_workspace_center, 15.0, 1e-6, 2000,
                                        &rng)) {
    const double phi = nf.Phi(x);
    const double complement = nf.PhiComplement(x);
    EXPECT_GT(phi, 0.0);
    EXPECT_LE(phi, 1.0);
    // 1 - phi is in (0, 1] even where phi itself rounds to 1.
    EXPECT_GT(complement, 0.0);
    EXPECT_LE(complement, 1.0);
    EXPECT_NEAR(phi + complement, 1.0, 4e-16);
    rounded_to_one += (phi == 1.0) ? 1 : 0;
  }
  // The flat-phi trap: for k = 12 most of the workspace has phi == 1.0 in double precision.
  EXPECT_GT(rounded_to_one, 1000);
  // phi -> 1 at an obstacle boundary (beta -> 0): just outside grown obstacle 0.
  const Eigen::Vector3d near_obstacle =
      nf.config().obstacles[0].p_W_center - Eigen::Vector3d(2.0 + 1e-9, 0.0, 0.0);
  EXPECT_GT(nf.Phi(near_obstacle), 0.99);
}

TEST(NavigationFunctionTest, GradPhiMatchesCentralDifferencesNearGoal) {
  const NavigationFunction nf(PaperLikeWorld());
  std::mt19937_64 rng(2);
  // For k = 12 the gradient is usable only close to the goal, where gamma^k is not >> beta:
  // already at 5 m |grad phi| ~ 1e-10 1/m and phi = 1 - 1e-10. Points within 4 m of the goal
  // where |grad phi| > 1e-4 1/m: there the central difference with h = 1e-5 m has round-off
  // ~1e-16/h = 1e-11 (relative <= 1e-7) and truncation ~h^2 |d3 phi|, both below the 1e-6
  // relative tolerance.
  const double h = 1e-5;
  int checked = 0;
  for (const auto& x : RandomFreePoints(nf, nf.config().p_W_goal, 4.0, 0.1, 500, &rng)) {
    const Eigen::Vector3d grad = nf.GradPhi(x);
    if (grad.norm() <= 1e-4) continue;
    Eigen::Vector3d fd;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d dx = h * Eigen::Vector3d::Unit(i);
      fd(i) = (nf.Phi(x + dx) - nf.Phi(x - dx)) / (2.0 * h);
    }
    EXPECT_LE((fd - grad).norm(), 1e-6 * grad.norm())
        << "x = " << x.transpose() << "\nfd = " << fd.transpose() << "\ngrad = " << grad.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(NavigationFunctionTest, DirectionIsPositiveMultipleOfGradPhi) {
  const NavigationFunction nf(PaperLikeWorld());
  std::mt19937_64 rng(3);
  // Over the whole free space (where GradPhi may be ~1e-25 but is still a normal double).
  for (const auto& x : RandomFreePoints(nf, nf.config().p_W_workspace_center, 15.0, 1e-3, 2000,
                                        &rng)) {
    const Eigen::Vector3d grad = nf.GradPhi(x);
    const Eigen::Vector3d d = nf.Direction(x);
    ASSERT_GT(grad.norm(), 1e-300);
    const double cosine = grad.dot(d) / (grad.norm() * d.norm());
    EXPECT_GT(cosine, 1.0 - 1e-9) << "x = " << x.transpose();
    // The factor of the proof in navigation_function.cc: grad phi = c d, c = 2 beta D^(-1-1/k).
    const double c = nf.DirectionFactor(x);
    EXPECT_GT(c, 0.0);
    EXPECT_LE((grad - c * d).norm(), 1e-9 * grad.norm()) << "x = " << x.transpose();
  }
}

TEST(NavigationFunctionTest, GradPhiUnderflowsFarFromGoalButDirectionDoesNot) {
  const NavigationFunction nf(PaperLikeWorld());
  // 16 m from the goal, in free space (docs/CONTROL.md departure 6, vanishing gradient).
  const Eigen::Vector3d x(4.0, 0.0, 5.0);
  ASSERT_NEAR((x - nf.config().p_W_goal).norm(), 16.0, 1e-12);
  ASSERT_GT(nf.Clearance(x), 0.1);
  const double raw_speed = nf.config().k_nf * nf.GradPhi(x).norm();
  EXPECT_LT(nf.GradPhi(x).norm(), 1e-15);
  // At that speed the object would need > 1e14 s to move 1 cm.
  EXPECT_GT(0.01 / raw_speed, 1e14);
  EXPECT_GT(nf.Direction(x).norm(), 1.0);
  EXPECT_NEAR(nf.DesiredVelocity(x).norm(), nf.config().v_max, 1e-12);
}

TEST(NavigationFunctionTest, VelocityIsSaturatedAlongMinusDirection) {
  const NavigationFunction nf(PaperLikeWorld());
  std::mt19937_64 rng(4);
  int saturated = 0, unsaturated = 0;
  // The unsaturated region is |d| <= v_max / K_NF = 0.6 m, about the goal: sample both.
  std::vector<Eigen::Vector3d> points =
      RandomFreePoints(nf, nf.config().p_W_workspace_center, 15.0, 1e-3, 1000, &rng);
  for (const auto& x : RandomFreePoints(nf, nf.config().p_W_goal, 0.7, 1e-3, 300, &rng)) {
    points.push_back(x);
  }
  for (const auto& x : points) {
    const Eigen::Vector3d v = nf.DesiredVelocity(x);
    const Eigen::Vector3d raw = -nf.config().k_nf * nf.Direction(x);
    EXPECT_LE(v.norm(), nf.config().v_max * (1.0 + 1e-12));
    EXPECT_GT(v.dot(raw), (1.0 - 1e-12) * v.norm() * raw.norm());
    if (raw.norm() > nf.config().v_max) {
      ++saturated;
    } else {
      ++unsaturated;
      EXPECT_TRUE(CompareMatrices(v, raw, 1e-15));
    }
  }
  // Both branches are exercised.
  EXPECT_GT(saturated, 100);
  EXPECT_GT(unsaturated, 100);
  // Near the goal the law is the linear -K_NF (x - x_d) to first order.
  const Eigen::Vector3d dx(1e-4, -2e-4, 1e-4);
  EXPECT_TRUE(CompareMatrices(nf.DesiredVelocity(nf.config().p_W_goal + dx),
                              -nf.config().k_nf * dx, 1e-9));
}

TEST(NavigationFunctionTest, VelocityJacobianAndAccelerationMatchFiniteDifferences) {
  const NavigationFunction nf(PaperLikeWorld());
  std::mt19937_64 rng(5);
  const double h = 1e-6;  // m
  int checked = 0;
  std::vector<Eigen::Vector3d> points =
      RandomFreePoints(nf, nf.config().p_W_workspace_center, 15.0, 0.05, 1000, &rng);
  for (const auto& x : RandomFreePoints(nf, nf.config().p_W_goal, 0.7, 0.05, 300, &rng)) {
    points.push_back(x);  // the unsaturated region about the goal
  }
  int unsaturated = 0;
  for (const auto& x : points) {
    // Skip the saturation kink, where dv/dx is discontinuous.
    const double raw_speed = nf.config().k_nf * nf.Direction(x).norm();
    if (std::abs(raw_speed - nf.config().v_max) < 1e-3) continue;
    unsaturated += (raw_speed < nf.config().v_max) ? 1 : 0;
    Eigen::Matrix3d fd;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d dx = h * Eigen::Vector3d::Unit(i);
      fd.col(i) = (nf.DesiredVelocity(x + dx) - nf.DesiredVelocity(x - dx)) / (2.0 * h);
    }
    const Eigen::Matrix3d jac = nf.DesiredVelocityJacobian(x);
    // Round-off of the difference ~ 1e-16 * |v| / h ~ 1e-11 1/s; truncation ~ h^2 |v'''|.
    EXPECT_TRUE(CompareMatrices(jac, fd, 1e-7, 1e-6)) << "x = " << x.transpose();
    // The acceleration along the flow, as a directional difference of the field with a step
    // of h along u = v/|v|: a = |v| (v(x + h u) - v(x - h u)) / (2h).
    const Eigen::Vector3d v = nf.DesiredVelocity(x);
    const Eigen::Vector3d u = v.normalized();
    const Eigen::Vector3d a_fd =
        v.norm() * (nf.DesiredVelocity(x + h * u) - nf.DesiredVelocity(x - h * u)) / (2.0 * h);
    EXPECT_TRUE(CompareMatrices(nf.DesiredAcceleration(x), a_fd, 1e-8, 1e-6))
        << "x = " << x.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 1200);
  EXPECT_GT(unsaturated, 100);
}

TEST(NavigationFunctionTest, QueryOutsideFreeSpaceThrowsNamingConstraint) {
  const NavigationFunction nf(PaperLikeWorld());
  // 1.5 m from obstacle 1's centre: outside the obstacle itself (1 m) but inside it grown by
  // R = 1 m, so the team would touch it.
  const Eigen::Vector3d inside = nf.config().obstacles[1].p_W_center + Eigen::Vector3d(0, 1.5, 0);
  for (const auto& query : std::vector<std::function<void()>>{
           [&] { nf.Phi(inside); }, [&] { nf.GradPhi(inside); }, [&] { nf.Direction(inside); },
           [&] { nf.DesiredVelocity(inside); }, [&] { nf.DesiredAcceleration(inside); }}) {
    const std::string msg = ThrownMessage(query);
    EXPECT_NE(msg.find("domain_error"), std::string::npos) << msg;
    EXPECT_NE(msg.find("obstacles[1]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("penetration 0.5 m"), std::string::npos) << msg;
  }
  // Outside the workspace shrunk by R (radius 15 m about (10, 0, 5)): 0.2 m beyond.
  const Eigen::Vector3d outside(10.0, 15.2, 5.0);
  const std::string msg = ThrownMessage([&] { nf.Phi(outside); });
  EXPECT_NE(msg.find("domain_error"), std::string::npos) << msg;
  EXPECT_NE(msg.find("workspace"), std::string::npos) << msg;
  EXPECT_NE(msg.find("penetration 0.2 m"), std::string::npos) << msg;
  // Exactly on a grown boundary beta = 0 is not free either.
  const Eigen::Vector3d on_boundary =
      nf.config().obstacles[0].p_W_center + Eigen::Vector3d(0, 0, 2.0);
  EXPECT_THROW(nf.Phi(on_boundary), std::domain_error);
  const Eigen::Vector3d nan_point(std::nan(""), 0, 0);
  EXPECT_THROW(nf.Direction(nan_point), std::domain_error);
  // Clearance never throws: it is the signed distance to the nearest grown boundary.
  EXPECT_NEAR(nf.Clearance(inside), -0.5, 1e-12);
  EXPECT_NEAR(nf.Clearance(outside), -0.2, 1e-12);
}

TEST(NavigationFunctionTest, BadConfigThrowsNamingField) {
  struct Case {
    std::function<void(NavigationFunctionConfig*)> mutate;
    std::vector<std::string> expected;  // substrings of the message
  };
  const std::vector<Case> cases = {
      {[](auto* c) { c->k = 1.0; }, {"NavigationFunctionConfig.k:", "> 1"}},
      {[](auto* c) { c->k_nf = 0.0; }, {"NavigationFunctionConfig.k_nf:"}},
      {[](auto* c) { c->v_max = -0.1; }, {"NavigationFunctionConfig.v_max:"}},
      {[](auto* c) { c->team_radius = -1.0; }, {"team_radius", ">= 0"}},
      {[](auto* c) { c->workspace_radius = 0.5; }, {"workspace_radius"}},
      {[](auto* c) { c->p_W_workspace_center.x() = std::nan(""); }, {"p_W_workspace_center"}},
      {[](auto* c) { c->obstacles[1].radius = -1.0; }, {"obstacles[1].radius", "> 0"}},
      {[](auto* c) { c->obstacles[2].p_W_center.y() = INFINITY; },
       {"obstacles[2].p_W_center", "not finite"}},
      // Goal 1.5 m from obstacle 0: outside it, inside it grown by R.
      {[](auto* c) { c->p_W_goal = c->obstacles[0].p_W_center + Eigen::Vector3d(1.5, 0, 0); },
       {"p_W_goal", "inside obstacles[0]", "penetration 0.5"}},
      {[](auto* c) { c->p_W_goal = Eigen::Vector3d(25.5, 0.0, 5.0); },
       {"p_W_goal", "outside the workspace"}},
      // Obstacle 2 moved to 3.5 m from obstacle 0: the grown spheres (2 m) overlap by 0.5 m.
      {[](auto* c) { c->obstacles[2].p_W_center = c->obstacles[0].p_W_center + Eigen::Vector3d(0, 3.5, 0); },
       {"obstacles[2]", "intersects obstacles[0]", "overlap 0.5"}},
      {[](auto* c) { c->obstacles[1].p_W_center = Eigen::Vector3d(10.0, 13.5, 5.0); },
       {"obstacles[1]", "not strictly inside the workspace"}},
  };
  ASSERT_NO_THROW(NavigationFunction{PaperLikeWorld()});
  for (std::size_t i = 0; i < cases.size(); ++i) {
    NavigationFunctionConfig c = PaperLikeWorld();
    cases[i].mutate(&c);
    const std::string msg = ThrownMessage([&] { NavigationFunction nf(c); });
    EXPECT_NE(msg.find("invalid_argument"), std::string::npos) << "case " << i << ": " << msg;
    for (const auto& s : cases[i].expected) {
      EXPECT_NE(msg.find(s), std::string::npos) << "case " << i << ": '" << s << "' not in: " << msg;
    }
  }
}

// Integrates the saturated field with the leader's propagator (0.1 s period, RK4 sub-steps of
// 0.01 s) from a grid of starts and checks the paper's claims: every run reaches x_d (within
// 1 cm), never leaves the free space, and phi never increases.
TEST(NavigationFunctionTest, FlowFromStartGridReachesGoalSafely) {
  const NavigationFunction nf(PaperLikeWorld());
  const auto& cfg = nf.config();
  const double dt = 0.1;
  // Straight-line path ~20 m at 0.3 m/s = 67 s, detours around the obstacles, then an
  // exponential tail at rate K_NF from ~v_max/K_NF = 0.6 m to 1 cm: ln(60)/0.5 = 8 s.
  const double t_max = 200.0;
  LeaderTrajectoryConfig lt_cfg;
  // Starts: a 2 x 5 x 3 grid about the origin, plus hard starts 1 cm from each grown
  // obstacle on its far side from the goal, 10 and 60 degrees off the goal-obstacle axis (on
  // the axis itself lies the stable manifold of the saddle behind the obstacle: a set of
  // measure zero that no navigation function avoids).
  std::vector<Eigen::Vector3d> starts;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-3.0, -1.5, 0.0, 1.5, 3.0}) {
      for (double sz : {3.0, 5.0, 7.0}) starts.emplace_back(sx, sy, sz);
    }
  }
  const std::size_t grid_starts = starts.size();
  for (const auto& o : cfg.obstacles) {
    const Eigen::Vector3d u = (cfg.p_W_goal - o.p_W_center).normalized();
    const Eigen::Vector3d side = Eigen::Vector3d(-u.y(), u.x(), 0.0).normalized();  // horizontal
    for (double degrees : {10.0, 60.0}) {
      const double a = degrees * kPi / 180.0;
      starts.push_back(o.p_W_center + (o.radius + cfg.team_radius + 0.01) *
                                          (-std::cos(a) * u + std::sin(a) * side));
    }
  }
  int runs = 0, blocked_straight_lines = 0;
  double worst_time = 0.0, worst_clearance = 1e9;
  for (std::size_t run = 0; run < starts.size(); ++run) {
    const Eigen::Vector3d start = starts[run];
    ASSERT_GT(nf.Clearance(start), 0.0);
    if (run >= grid_starts) {
      ASSERT_NEAR(nf.Clearance(start), 0.01, 1e-9);  // the hard starts are where intended
    }
    // Does the straight segment start -> goal hit a grown obstacle? (1000 samples, ~2 cm)
    bool blocked = false;
    for (double s = 0.0; s <= 1.0; s += 1e-3) {
      if (nf.Clearance(start + s * (cfg.p_W_goal - start)) <= 0.0) blocked = true;
    }
    if (run < grid_starts) blocked_straight_lines += blocked ? 1 : 0;
    Vector6d pose0;
    pose0 << start, 0.0, 0.0, 0.0;
    LeaderTrajectory leader(nf, lt_cfg, pose0, 0.0);
    double phi_prev = nf.Phi(start);
    double complement_prev = nf.PhiComplement(start);
    double min_clearance = nf.Clearance(start);
    double t_reach = -1.0;
    while (leader.time() < t_max) {
      const LeaderTrajectorySample s = leader.Step(dt);
      min_clearance = std::min(min_clearance, s.clearance);
      // Workspace and obstacles separately, as distances to the grown boundaries.
      const Eigen::Vector3d p = s.pose.head<3>();
      ASSERT_LT((p - cfg.p_W_workspace_center).norm(), cfg.workspace_radius - cfg.team_radius);
      for (const auto& o : cfg.obstacles) {
        ASSERT_GT((p - o.p_W_center).norm() - (o.radius + cfg.team_radius), 0.0);
      }
      // phi is a Lyapunov function of the flow: non-increasing up to integration error.
      // Far from the goal phi rounds to 1, so compare 1 - phi there (computed accurately).
      const double complement = nf.PhiComplement(p);
      if (s.phi < 0.5 && phi_prev < 0.5) {
        EXPECT_LE(s.phi, phi_prev * (1.0 + 1e-9)) << "start " << start.transpose() << " t " << s.t;
      } else {
        EXPECT_GE(complement, complement_prev * (1.0 - 1e-9))
            << "start " << start.transpose() << " t " << s.t;
      }
      phi_prev = s.phi;
      complement_prev = complement;
      if ((p - cfg.p_W_goal).norm() < 0.01) {
        t_reach = s.t;
        break;
      }
    }
    EXPECT_GT(t_reach, 0.0) << "start " << start.transpose() << " did not reach the goal in "
                            << t_max << " s; ended at " << leader.Current().pose.head<3>().transpose();
    EXPECT_GT(min_clearance, 0.0) << "start " << start.transpose();
    worst_time = std::max(worst_time, t_reach);
    worst_clearance = std::min(worst_clearance, min_clearance);
    ++runs;
  }
  EXPECT_EQ(runs, 36);
  // The obstacles really are in the way (the test would be vacuous otherwise).
  EXPECT_GE(blocked_straight_lines, 5);
  RecordProperty("worst_time_to_goal_s", std::to_string(worst_time));
  RecordProperty("worst_clearance_m", std::to_string(worst_clearance));
}

TEST(LeaderTrajectoryTest, OrientationConvergesAcrossPiTheShortWay) {
  const NavigationFunction nf(PaperLikeWorld());
  LeaderTrajectoryConfig cfg;
  cfg.rpy_goal = Eigen::Vector3d(0.0, 0.0, 3.0);
  cfg.max_angular_rate = 0.1;
  Vector6d pose0;
  pose0 << 0.0, 0.0, 5.0, 0.2, -0.1, -3.0;
  LeaderTrajectory leader(nf, cfg, pose0, 0.0);
  // The short way from yaw -3.0 to +3.0 is through +-pi (0.283 rad), not through 0 (6 rad).
  double min_abs_yaw = 10.0;
  for (int i = 0; i < 400; ++i) {
    const LeaderTrajectorySample s = leader.Step(0.1);
    min_abs_yaw = std::min(min_abs_yaw, std::abs(s.pose(5)));
    EXPECT_LE(s.velocity.tail<3>().norm(), cfg.max_angular_rate * (1.0 + 1e-12));
    EXPECT_GT(s.pose(5), -kPi);
    EXPECT_LE(s.pose(5), kPi);
  }
  EXPECT_GT(min_abs_yaw, 2.99);
  const LeaderTrajectorySample end = leader.Current();
  // After 40 s: the saturated phase is ~0.37 rad / 0.1 rad/s ~ 3.7 s, then exp(-0.5 t)
  // from |e| = 0.2: 0.2 exp(-0.5 * 36) ~ 3e-9 rad.
  EXPECT_TRUE(CompareMatrices(end.pose.tail<3>(), cfg.rpy_goal, 1e-6));
}

TEST(LeaderTrajectoryTest, AccelerationMatchesTimeDerivativeOfVelocity) {
  const NavigationFunction nf(PaperLikeWorld());
  LeaderTrajectoryConfig cfg;
  cfg.rpy_goal = Eigen::Vector3d(0.1, -0.05, 1.0);
  cfg.max_angular_rate = 0.2;
  Vector6d pose0;
  // 6.2 m from the goal, past obstacles 1 and 2: saturated for ~19 s, then the linear tail.
  pose0 << 14.0, 1.0, 6.0, 0.0, 0.0, 0.0;
  LeaderTrajectory leader(nf, cfg, pose0, 0.0);
  // Small steps so that a central difference of the velocity output in time approximates its
  // derivative: truncation dt^2 |jerk| / 6 <= 1e-8 (dt = 1 ms; the largest jerk is the
  // orientation's K_NF^3 |e| ~ 0.05 rad/s^3), round-off ~1e-16 |v| / dt ~ 1e-13, the RK4 state
  // error is far smaller. Tolerance 3e-8 against accelerations of up to ~1e-2.
  const double dt = 1e-3;
  std::vector<LeaderTrajectorySample> samples;
  for (int i = 0; i < 30000; ++i) samples.push_back(leader.Step(dt));
  int checked_saturated = 0, checked_unsaturated = 0;
  double max_acc = 0.0;
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    const auto& a = samples[i - 1];
    const auto& b = samples[i];
    const auto& c = samples[i + 1];
    // Skip the kinks where a saturation switches on or off.
    if (a.position_saturated != c.position_saturated ||
        a.orientation_saturated != c.orientation_saturated) {
      continue;
    }
    const Vector6d fd = (c.velocity - a.velocity) / (2.0 * dt);
    EXPECT_TRUE(CompareMatrices(b.acceleration, fd, 3e-8)) << "t = " << b.t;
    max_acc = std::max(max_acc, b.acceleration.head<3>().norm());
    (b.position_saturated ? checked_saturated : checked_unsaturated) += 1;
  }
  // Both branches of the field, and a path that really turns (not a zero signal).
  EXPECT_GT(checked_saturated, 10000);
  EXPECT_GT(checked_unsaturated, 5000);
  EXPECT_GT(max_acc, 1e-3);
}

TEST(LeaderTrajectoryTest, RejectsBadInputs) {
  const NavigationFunction nf(PaperLikeWorld());
  LeaderTrajectoryConfig cfg;
  Vector6d inside;
  inside << nf.config().obstacles[0].p_W_center + Eigen::Vector3d(1.5, 0, 0), 0, 0, 0;
  EXPECT_THROW(LeaderTrajectory(nf, cfg, inside, 0.0), std::domain_error);
  Vector6d pose0;
  pose0 << 0.0, 0.0, 5.0, 0.0, 0.0, 0.0;
  LeaderTrajectory leader(nf, cfg, pose0, 0.0);
  EXPECT_THROW(leader.Step(0.0), std::invalid_argument);
  EXPECT_THROW(leader.Step(std::nan("")), std::invalid_argument);
  cfg.max_angular_rate = 0.0;
  const std::string msg = ThrownMessage([&] { LeaderTrajectory l(nf, cfg, pose0, 0.0); });
  EXPECT_NE(msg.find("max_angular_rate"), std::string::npos) << msg;
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms
