// Thruster bank: exact first-order lag, saturation, allocation matrix of the BlueROV2 Heavy
// layout, and input validation.

#include "uvms/plant/thrusters.h"

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"

namespace uvms::plant {
namespace {

using uvms::test::CompareMatrices;
using Vector6Col = Eigen::Matrix<double, 6, 1>;

ThrusterConfig Single(double tau) {
  ThrusterConfig c;
  c.position_B = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.direction_B = Eigen::Vector3d::UnitX();
  c.time_constant_s = tau;
  return c;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument thrown>";
}

TEST(ThrusterBank, LagStepResponseIsOneMinusExp) {
  constexpr double kTau = 0.08;  // [s]
  ThrusterBank bank({Single(kTau)});
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 1.0);  // unit step [N]
  double t = 0.0;
  // Uneven steps: the exact discretisation must not depend on the step pattern.
  for (int k = 0; k < 400; ++k) {
    const double dt = (k % 3 == 0) ? 1e-3 : 2.5e-3;
    bank.Step(u, dt);
    t += dt;
    ASSERT_NEAR(bank.Thrust()[0], 1.0 - std::exp(-t / kTau), 1e-12) << "t = " << t;
  }
  // Held 0.1 s controller period in one call: same answer as many small steps.
  ThrusterBank one_shot({Single(kTau)});
  one_shot.Step(Eigen::VectorXd::Constant(1, 30.0), 0.1);
  EXPECT_NEAR(one_shot.Thrust()[0], 30.0 * (1.0 - std::exp(-0.1 / kTau)), 1e-12);
}

TEST(ThrusterBank, ZeroTimeConstantIsInstantaneous) {
  ThrusterBank bank({Single(0.0)});
  bank.Step(Eigen::VectorXd::Constant(1, 12.5), 1e-3);
  EXPECT_EQ(bank.Thrust()[0], 12.5);
}

TEST(ThrusterBank, SaturatesAtPlus50AndMinus40) {
  ThrusterBank bank({Single(0.05), Single(0.05), Single(0.05)});
  Eigen::VectorXd u(3);
  u << 80.0, -100.0, 20.0;
  Eigen::VectorXd expected(3);
  expected << 50.0, -40.0, 20.0;
  EXPECT_TRUE(CompareMatrices(bank.Saturate(u), expected, 0.0));
  for (int k = 0; k < 200; ++k) {
    bank.Step(u, 0.01);  // 2 s = 40 time constants
  }
  EXPECT_TRUE(CompareMatrices(bank.Thrust(), expected, 1e-12));
}

TEST(ThrusterBank, BlueRov2AllocationColumns) {
  const ThrusterBank bank(BlueRov2HeavyThrusters());
  ASSERT_EQ(bank.size(), 8);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> b = bank.AllocationMatrix();
  const double c = std::sqrt(0.5);
  // Thruster 0 at (0.156, 0.111, 0.085), d = (c, -c, 0):
  //   r x d = (0.085 c, 0.085 c, -(0.156 + 0.111) c) = (0.0601041, 0.0601041, -0.1887975).
  Vector6Col expected0;
  expected0 << c, -c, 0.0, 0.085 * c, 0.085 * c, -0.267 * c;
  EXPECT_TRUE(CompareMatrices(b.col(0), expected0, 1e-12));
  // Thruster 4 (vertical) at (0.12, 0.218, 0), d = (0, 0, 1): r x d = (0.218, -0.12, 0).
  Vector6Col expected4;
  expected4 << 0.0, 0.0, 1.0, 0.218, -0.12, 0.0;
  EXPECT_TRUE(CompareMatrices(b.col(4), expected4, 1e-12));
  // Every column is [d; r x d] of its config.
  for (int i = 0; i < bank.size(); ++i) {
    const ThrusterConfig& t = bank.configs()[static_cast<std::size_t>(i)];
    EXPECT_TRUE(CompareMatrices(b.col(i).head<3>(), t.direction_B, 0.0)) << "thruster " << i;
    EXPECT_TRUE(CompareMatrices(b.col(i).tail<3>(), t.position_B.cross(t.direction_B), 1e-15));
    EXPECT_NEAR(t.direction_B.norm(), 1.0, 1e-15);
    EXPECT_EQ(t.max_forward_N, 50.0);
    EXPECT_EQ(t.max_reverse_N, 40.0);
  }
}

TEST(ThrusterBank, BlueRov2IsFullyActuatedAndYawsWithHorizontalsAlone) {
  const ThrusterBank bank(BlueRov2HeavyThrusters());
  const Eigen::Matrix<double, 6, Eigen::Dynamic> b = bank.AllocationMatrix();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(b);
  lu.setThreshold(1e-9);
  EXPECT_EQ(lu.rank(), 6);
  // Pure yaw from the horizontal thrusters alone: u = (-1, 1, 1, -1, 0, 0, 0, 0) N gives
  // N = 4 * 0.267 cos 45 = 0.7551900 N m and nothing else.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(8);
  u.head<4>() << -1.0, 1.0, 1.0, -1.0;
  Vector6Col pure_yaw;
  pure_yaw << 0, 0, 0, 0, 0, 4.0 * 0.267 * std::sqrt(0.5);
  EXPECT_TRUE(CompareMatrices(b * u, pure_yaw, 1e-12));
  // And a least-squares solve on the horizontal columns reaches (0, 0, 0, 0, 0, 1) exactly.
  const Eigen::MatrixXd horizontal = b.leftCols(4);
  Vector6Col target;
  target << 0, 0, 0, 0, 0, 1;
  const Eigen::VectorXd x = horizontal.colPivHouseholderQr().solve(target);
  EXPECT_TRUE(CompareMatrices(horizontal * x, target, 1e-12));
}

TEST(ThrusterBank, BodyWrenchIsAllocationTimesThrust) {
  ThrusterBank bank(BlueRov2HeavyThrusters(0.0));
  Eigen::VectorXd u(8);
  u << 10, -5, 3, 7, -20, 15, 0, 45;
  bank.Step(u, 0.01);
  EXPECT_TRUE(CompareMatrices(bank.BodyWrench(), bank.AllocationMatrix() * u, 1e-12));
  bank.Reset(Eigen::VectorXd::Zero(8));
  EXPECT_TRUE(CompareMatrices(bank.BodyWrench(), Vector6Col::Zero(), 0.0));
}

TEST(ThrusterBank, RejectsBadConfigurationsAndSetpoints) {
  ThrusterConfig bad = Single(0.05);
  bad.direction_B = Eigen::Vector3d(1.0, 1.0, 0.0);  // not unit
  const std::string m1 = MessageOf([&] { (void)ThrusterBank({Single(0.05), bad}); });
  EXPECT_NE(m1.find("thruster 1"), std::string::npos) << m1;
  EXPECT_NE(m1.find("direction_B"), std::string::npos) << m1;

  bad = Single(-0.1);
  EXPECT_THROW((void)ThrusterBank({bad}), std::invalid_argument);
  EXPECT_THROW((void)ThrusterBank(std::vector<ThrusterConfig>{}), std::invalid_argument);

  ThrusterBank bank(BlueRov2HeavyThrusters());
  Eigen::VectorXd u = Eigen::VectorXd::Zero(8);
  u[3] = std::nan("");
  const std::string m2 = MessageOf([&] { bank.Step(u, 0.01); });
  EXPECT_NE(m2.find("value 3"), std::string::npos) << m2;
  u[3] = INFINITY;
  EXPECT_THROW(bank.Step(u, 0.01), std::invalid_argument);
  EXPECT_THROW(bank.Step(Eigen::VectorXd::Zero(6), 0.01), std::invalid_argument);
  EXPECT_THROW(bank.Step(Eigen::VectorXd::Zero(8), -0.01), std::invalid_argument);
  EXPECT_THROW(bank.Reset(Eigen::VectorXd::Constant(8, 60.0)), std::invalid_argument);
  // A rejected call leaves the state untouched.
  EXPECT_TRUE(CompareMatrices(bank.Thrust(), Eigen::VectorXd::Zero(8), 0.0));
}

}  // namespace
}  // namespace uvms::plant
