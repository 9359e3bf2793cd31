#include "uvms/common/euler_jacobian.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_samples.h"
#include "uvms/common/rotation.h"

namespace uvms {
namespace math {
namespace {

using test::kDeg;
using test::RandomVector;
using test::RandomRpy;

using test::CompareMatrices;
using test::MatrixCompareType;

constexpr double kMaxPitch = 80.0 * kDeg;  // samples stay 10 deg clear of gimbal lock
constexpr int kSamples = 100;
// Central differences: truncation ~ h^2 |f'''| ~ 1e-10 and roundoff ~ 1e-16 |f| / h ~ 1e-11,
// both far below the relative tolerance of 1e-6 (pitch kept within +-80 deg, 1/cos < 6).
constexpr double kH = 1e-5;
constexpr double kFdTol = 1e-6;

// (rpy(+h) - rpy(-h)) / 2h with the difference wrapped (roll/yaw may cross +-pi).
Eigen::Vector3d RpyRateFd(const Eigen::Matrix3d& R_plus, const Eigen::Matrix3d& R_minus) {
  return WrapRpy(RpyFromRotation(R_plus) - RpyFromRotation(R_minus)) / (2 * kH);
}

// The matrix as printed in the paper's eq. (object_Euler-vel), typo included.
Eigen::Matrix3d PaperPrintedJprime(const Eigen::Vector3d& rpy) {
  const double f = rpy(0), t = rpy(1);
  Eigen::Matrix3d J;
  J << 1, std::sin(f) * std::tan(t), std::cos(f) * std::tan(t),
       0, std::cos(f), -std::sin(t),
       0, std::sin(f) / std::cos(t), std::cos(f) / std::cos(t);
  return J;
}

TEST(EulerJacobianTest, BodyJacobianMapsBodyAngularVelocityToEulerRates) {
  std::mt19937 gen(11);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Vector3d w_B = RandomVector(&gen, 1.0);
    const Eigen::Matrix3d R = RotationFromRpy(rpy);
    // Body angular velocity: R(t) = R0 Exp(w_B t).
    const Eigen::Vector3d fd = RpyRateFd(R * ExpSO3(w_B * kH), R * ExpSO3(-w_B * kH));
    EXPECT_TRUE(CompareMatrices(EulerRateJacobianBody(rpy) * w_B, fd, kFdTol,
                                MatrixCompareType::relative));
  }
}

TEST(EulerJacobianTest, PaperPrintedEntryIsATypo) {
  // The same finite-difference check fails for the printed (2,3) entry -sin(theta): this is
  // why we implement -sin(phi). A roll-only body rate exposes the entry (rpy_dot_2 = -s_phi w_z).
  const Eigen::Vector3d rpy(0.4, 0.7, -1.0);
  const Eigen::Vector3d w_B(0.0, 0.0, 1.0);
  const Eigen::Matrix3d R = RotationFromRpy(rpy);
  const Eigen::Vector3d fd = RpyRateFd(R * ExpSO3(w_B * kH), R * ExpSO3(-w_B * kH));
  EXPECT_FALSE(CompareMatrices(PaperPrintedJprime(rpy) * w_B, fd, 1e-3,
                               MatrixCompareType::relative));
  EXPECT_TRUE(CompareMatrices(EulerRateJacobianBody(rpy) * w_B, fd, kFdTol,
                              MatrixCompareType::relative));
  // Everything else agrees with the printed matrix.
  Eigen::Matrix3d diff = EulerRateJacobianBody(rpy) - PaperPrintedJprime(rpy);
  EXPECT_NEAR(diff(1, 2), -std::sin(rpy(0)) + std::sin(rpy(1)), 1e-15);
  diff(1, 2) = 0.0;
  EXPECT_TRUE(CompareMatrices(diff, Eigen::Matrix3d::Zero(), 1e-15));
}

TEST(EulerJacobianTest, BodyInverseIsInverseAndMapsEulerRatesToBodyRate) {
  std::mt19937 gen(12);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Vector3d rpy_dot = RandomVector(&gen, 1.0);
    EXPECT_TRUE(CompareMatrices(EulerRateJacobianBody(rpy) * EulerRateJacobianBodyInverse(rpy),
                                Eigen::Matrix3d::Identity(), 1e-13));
    // w_B from R(t) = R(rpy + rpy_dot t): Log(R(-h)^T R(+h)) / 2h.
    const Eigen::Matrix3d Rp = RotationFromRpy(rpy + rpy_dot * kH);
    const Eigen::Matrix3d Rm = RotationFromRpy(rpy - rpy_dot * kH);
    const Eigen::Vector3d w_B_fd = LogSO3(Rm.transpose() * Rp) / (2 * kH);
    EXPECT_TRUE(CompareMatrices(EulerRateJacobianBodyInverse(rpy) * rpy_dot, w_B_fd, kFdTol,
                                MatrixCompareType::relative));
  }
}

TEST(EulerJacobianTest, WorldJacobianEqualsTRTransposeAndMatchesKinematics) {
  std::mt19937 gen(13);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Matrix3d R = RotationFromRpy(rpy);
    EXPECT_TRUE(CompareMatrices(EulerRateJacobianWorld(rpy),
                                EulerRateJacobianBody(rpy) * R.transpose(), 1e-13,
                                MatrixCompareType::relative));
    EXPECT_TRUE(CompareMatrices(EulerRateJacobianWorldInverse(rpy),
                                R * EulerRateJacobianBodyInverse(rpy), 1e-14));
    // World angular velocity: R(t) = Exp(w_W t) R0.
    const Eigen::Vector3d w_W = RandomVector(&gen, 1.0);
    const Eigen::Vector3d fd = RpyRateFd(ExpSO3(w_W * kH) * R, ExpSO3(-w_W * kH) * R);
    EXPECT_TRUE(CompareMatrices(EulerRateJacobianWorld(rpy) * w_W, fd, kFdTol,
                                MatrixCompareType::relative));
  }
}

TEST(EulerJacobianTest, ObjectJacobianMapsWorldVelocityToPoseRate) {
  std::mt19937 gen(14);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d p = RandomVector(&gen, 10.0);
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    Vector6d v;
    v << RandomVector(&gen, 1.0), RandomVector(&gen, 1.0);  // [pdot_W; omega_W]
    const Eigen::Matrix3d R = RotationFromRpy(rpy);
    // Move the body: p += pdot t, R = Exp(omega_W t) R0; difference x = [p; rpy].
    Vector6d xdot_fd;
    xdot_fd.head<3>() = ((p + v.head<3>() * kH) - (p - v.head<3>() * kH)) / (2 * kH);
    xdot_fd.tail<3>() =
        RpyRateFd(ExpSO3(v.tail<3>() * kH) * R, ExpSO3(-v.tail<3>() * kH) * R);
    const Matrix6d J_O = ObjectRepresentationJacobian(rpy);
    EXPECT_TRUE(CompareMatrices(J_O * v, xdot_fd, kFdTol, MatrixCompareType::relative));
    // The position block is the identity and the blocks are decoupled.
    EXPECT_TRUE(CompareMatrices(J_O.topRows<3>(), (Eigen::Matrix<double, 3, 6>() <<
                                Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero()).finished(),
                                0.0));
    EXPECT_TRUE(CompareMatrices(J_O.bottomLeftCorner<3, 3>(), Eigen::Matrix3d::Zero(), 0.0));
  }
}

TEST(EulerJacobianTest, ObjectJacobianInverseIsInverseAndMapsPoseRateToVelocity) {
  std::mt19937 gen(15);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Matrix6d J = ObjectRepresentationJacobian(rpy);
    const Matrix6d Jinv = ObjectRepresentationJacobianInverse(rpy);
    EXPECT_TRUE(CompareMatrices(Jinv * J, Matrix6d::Identity(), 1e-13));
    EXPECT_TRUE(CompareMatrices(J * Jinv, Matrix6d::Identity(), 1e-13));
    // omega_W from rpy(t) = rpy0 + rpy_dot t: Log(R(+h) R(-h)^T) / 2h.
    const Eigen::Vector3d rpy_dot = RandomVector(&gen, 1.0);
    const Eigen::Matrix3d Rp = RotationFromRpy(rpy + rpy_dot * kH);
    const Eigen::Matrix3d Rm = RotationFromRpy(rpy - rpy_dot * kH);
    Vector6d xdot;
    xdot << RandomVector(&gen, 1.0), rpy_dot;
    Vector6d v_fd;
    v_fd << xdot.head<3>(), LogSO3(Rp * Rm.transpose()) / (2 * kH);
    EXPECT_TRUE(CompareMatrices(Jinv * xdot, v_fd, kFdTol, MatrixCompareType::relative));
  }
}

TEST(EulerJacobianTest, ObjectJacobianDerivativesMatchFiniteDifferences) {
  std::mt19937 gen(16);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Vector3d rpy_dot = RandomVector(&gen, 1.0);
    const Eigen::Vector3d rp = rpy + rpy_dot * kH, rm = rpy - rpy_dot * kH;
    const Matrix6d Jdot_fd =
        (ObjectRepresentationJacobian(rp) - ObjectRepresentationJacobian(rm)) / (2 * kH);
    const Matrix6d Jinvdot_fd =
        (ObjectRepresentationJacobianInverse(rp) - ObjectRepresentationJacobianInverse(rm)) /
        (2 * kH);
    EXPECT_TRUE(CompareMatrices(ObjectRepresentationJacobianDot(rpy, rpy_dot), Jdot_fd, kFdTol,
                                MatrixCompareType::relative))
        << "rpy = " << rpy.transpose() << ", rpy_dot = " << rpy_dot.transpose();
    EXPECT_TRUE(CompareMatrices(ObjectRepresentationJacobianInverseDot(rpy, rpy_dot),
                                Jinvdot_fd, kFdTol, MatrixCompareType::relative))
        << "rpy = " << rpy.transpose() << ", rpy_dot = " << rpy_dot.transpose();
  }
}

TEST(EulerJacobianTest, EulerRateFunctionsRefuseGimbalLockInversesDoNot) {
  const Eigen::Vector3d locked(0.2, 90.0 * kDeg, -0.4);
  const Eigen::Vector3d rate(0.1, 0.2, 0.3);
  try {
    ObjectRepresentationJacobian(locked);
    ADD_FAILURE() << "ObjectRepresentationJacobian accepted pitch = 90 deg";
  } catch (const std::domain_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("pitch"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ObjectRepresentationJacobian"), std::string::npos) << msg;
  }
  EXPECT_THROW(EulerRateJacobianBody(locked), std::domain_error);
  EXPECT_THROW(EulerRateJacobianWorld(-locked), std::domain_error);
  EXPECT_THROW(ObjectRepresentationJacobianDot(locked, rate), std::domain_error);
  // The inverses are finite at every attitude (singular, not undefined, at the lock).
  EXPECT_NO_THROW(ObjectRepresentationJacobianInverse(locked));
  EXPECT_NO_THROW(ObjectRepresentationJacobianInverseDot(locked, rate));
  EXPECT_NEAR(EulerRateJacobianBodyInverse(locked).determinant(), 0.0, 1e-15);
}

}  // namespace
}  // namespace math
}  // namespace uvms
