#include "uvms/common/grasp.h"

#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_samples.h"
#include "uvms/common/rotation.h"

namespace uvms {
namespace math {
namespace {

using test::RandomVector;
using test::RandomRotation;

using test::CompareMatrices;
using test::MatrixCompareType;

constexpr int kSamples = 100;
constexpr double kH = 1e-5;      // central differences, see euler_jacobian_test.cc
constexpr double kFdTol = 1e-6;  // relative

TEST(GraspTest, GraspJacobianMatchesRigidBodyMotionOfTheGraspPoint) {
  std::mt19937 gen(21);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d p_WO = RandomVector(&gen, 10.0);
    const Eigen::Matrix3d R_WO = RandomRotation(&gen);
    const Eigen::Vector3d p_OE_O = RandomVector(&gen, 1.0);  // fixed on the object
    Vector6d v_O;
    v_O << RandomVector(&gen, 1.0), RandomVector(&gen, 1.0);  // [pdot_WO; w_WO] in W
    // Move the object over +-h: p_WO += pdot t, R_WO = Exp(w t) R_WO.
    auto grasp_pose = [&](double t) {
      const Eigen::Vector3d p = p_WO + v_O.head<3>() * t;
      const Eigen::Matrix3d R = ExpSO3(v_O.tail<3>() * t) * R_WO;
      return std::make_pair(Eigen::Vector3d(p + R * p_OE_O), R);
    };
    const auto [p_plus, R_plus] = grasp_pose(kH);
    const auto [p_minus, R_minus] = grasp_pose(-kH);
    Vector6d v_E_fd;
    v_E_fd << (p_plus - p_minus) / (2 * kH), LogSO3(R_plus * R_minus.transpose()) / (2 * kH);
    const Eigen::Vector3d p_OE_W = R_WO * p_OE_O;
    EXPECT_TRUE(CompareMatrices(GraspJacobian(p_OE_W) * v_O, v_E_fd, kFdTol,
                                MatrixCompareType::relative));
  }
}

TEST(GraspTest, GraspJacobianDotMatchesFiniteDifferences) {
  std::mt19937 gen(22);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Matrix3d R_WO = RandomRotation(&gen);
    const Eigen::Vector3d p_OE_O = RandomVector(&gen, 1.0);
    const Eigen::Vector3d w_W = RandomVector(&gen, 1.0);
    // p_OE_W(t) = Exp(w t) R_WO p_OE_O.
    const Matrix6d fd = (GraspJacobian(ExpSO3(w_W * kH) * R_WO * p_OE_O) -
                         GraspJacobian(ExpSO3(-w_W * kH) * R_WO * p_OE_O)) /
                        (2 * kH);
    EXPECT_TRUE(CompareMatrices(GraspJacobianDot(R_WO * p_OE_O, w_W), fd, kFdTol,
                                MatrixCompareType::relative));
  }
}

TEST(GraspTest, InverseAndInverseTransposeAreExact) {
  std::mt19937 gen(23);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d l = RandomVector(&gen, 2.0);
    const Matrix6d J = GraspJacobian(l);
    EXPECT_TRUE(CompareMatrices(GraspJacobianInverse(l) * J, Matrix6d::Identity(), 1e-15));
    EXPECT_TRUE(CompareMatrices(J * GraspJacobianInverse(l), Matrix6d::Identity(), 1e-15));
    EXPECT_TRUE(CompareMatrices(GraspJacobianInverseTranspose(l) * J.transpose(),
                                Matrix6d::Identity(), 1e-15));
    EXPECT_TRUE(CompareMatrices(GraspJacobianInverseTranspose(l),
                                GraspJacobianInverse(l).transpose(), 0.0));
  }
}

TEST(GraspTest, GraspMatrixTransposeSumsWrenchesAboutTheCentreOfMass) {
  // Hand case: two grasp points at +-1 m along world x; equal and opposite vertical forces
  // make a pure torque 2 * (1 x (0,0,1)) = (0, -2, 0) about O.
  const std::vector<Eigen::Vector3d> l = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)};
  const Eigen::MatrixXd G = GraspMatrix(l);
  ASSERT_EQ(G.rows(), 12);
  ASSERT_EQ(G.cols(), 6);
  Eigen::VectorXd lambda(12);
  lambda << 0, 0, 1, 0, 0, 0,    // leader: +1 N down at +x
            0, 0, -1, 0, 0, 0;  // follower: 1 N up at -x
  Vector6d expected;
  expected << 0, 0, 0, 0, -2, 0;
  EXPECT_TRUE(CompareMatrices(G.transpose() * lambda, expected, 1e-15));

  // Random case: force sum and torque sum tau_i + l_i x f_i, against an independent formula.
  std::mt19937 gen(24);
  std::vector<Eigen::Vector3d> li;
  Eigen::VectorXd lam(18);
  Vector6d sum = Vector6d::Zero();
  for (int i = 0; i < 3; ++i) {
    li.push_back(RandomVector(&gen, 1.0));
    const Eigen::Vector3d f = RandomVector(&gen, 10.0), tau = RandomVector(&gen, 2.0);
    lam.segment<3>(6 * i) = f;
    lam.segment<3>(6 * i + 3) = tau;
    sum.head<3>() += f;
    sum.tail<3>() += tau + li.back().cross(f);
  }
  const Eigen::MatrixXd G3 = GraspMatrix(li);
  EXPECT_TRUE(CompareMatrices(G3.transpose() * lam, sum, 1e-13));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(CompareMatrices(G3.middleRows<6>(6 * i), GraspJacobian(li[i]), 0.0));
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(G3);
  EXPECT_EQ(lu.rank(), 6);  // full column rank
  EXPECT_THROW(GraspMatrix({}), std::invalid_argument);
}

}  // namespace
}  // namespace math
}  // namespace uvms
