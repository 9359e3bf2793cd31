#include "uvms/common/rotation.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_samples.h"

namespace uvms {
namespace math {
namespace {

using test::kPi;
using test::kDeg;
using test::RandomVector;
using test::RandomRpy;

using test::CompareMatrices;
using test::MatrixCompareType;

constexpr double kMaxPitch = 89.0 * kDeg;  // just outside the 0.5 deg refusal margin
constexpr int kSamples = 200;

// Random rpy with roll, yaw in (-pi, pi) and pitch at least 1 deg away from +-90 deg.
TEST(RotationTest, GimbalLockConstantIsSinHalfDegree) {
  EXPECT_NEAR(kGimbalLockCos, std::sin(kGimbalLockMarginDeg * kDeg), 1e-17);
}

TEST(RotationTest, SkewIsCrossProductAndUnskewInverts) {
  std::mt19937 gen(1);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d a = RandomVector(&gen, 2.0), b = RandomVector(&gen, 2.0);
    EXPECT_TRUE(CompareMatrices(Skew(a) * b, a.cross(b), 1e-15, MatrixCompareType::absolute));
    EXPECT_TRUE(CompareMatrices(Skew(a).transpose(), -Skew(a), 0.0));
    EXPECT_TRUE(CompareMatrices(Unskew(Skew(a)), a, 0.0));
  }
}

TEST(RotationTest, MatchesPaperEquationEntryByEntryAndZyxProduct) {
  // R = Rz(psi) Ry(theta) Rx(phi), built independently from Eigen's AngleAxis.
  std::mt19937 gen(2);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Matrix3d R_expected =
        (Eigen::AngleAxisd(rpy(2), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(rpy(1), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy(0), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_TRUE(CompareMatrices(RotationFromRpy(rpy), R_expected, 1e-15));
  }
  // A hand-checked case in NED: yaw 90 deg turns body x (forward) to world y (east).
  const Eigen::Matrix3d R = RotationFromRpy(Eigen::Vector3d(0, 0, kPi / 2));
  EXPECT_TRUE(CompareMatrices(R * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 1e-15));
  // Pitch +30 deg (nose up) sends body x to north and up (negative z in NED).
  const Eigen::Matrix3d Rp = RotationFromRpy(Eigen::Vector3d(0, 30 * kDeg, 0));
  EXPECT_TRUE(CompareMatrices(Rp * Eigen::Vector3d::UnitX(),
                              Eigen::Vector3d(std::cos(30 * kDeg), 0, -0.5), 1e-15));
}

TEST(RotationTest, RotationIsOrthonormalWithUnitDeterminant) {
  std::mt19937 gen(3);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Matrix3d R = RotationFromRpy(RandomRpy(&gen, kMaxPitch));
    EXPECT_TRUE(CompareMatrices(R.transpose() * R, Eigen::Matrix3d::Identity(), 1e-14));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(RotationTest, RpyRotationRoundTrip) {
  std::mt19937 gen(4);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Vector3d back = RpyFromRotation(RotationFromRpy(rpy));
    // Within 1 deg of gimbal lock roll/yaw lose ~2 digits: 1e-12 is still far below use.
    EXPECT_TRUE(CompareMatrices(back, rpy, 1e-12)) << "rpy = " << rpy.transpose();
  }
}

TEST(RotationTest, RpyFromRotationCanonicalisesAndWrapsMinusPi) {
  // Pitch beyond 90 deg comes back as the equivalent triple with |pitch| <= 90 deg.
  const Eigen::Vector3d rpy(0.1, 100 * kDeg, 0.2);
  const Eigen::Vector3d back = RpyFromRotation(RotationFromRpy(rpy));
  EXPECT_LE(std::abs(back(1)), kPi / 2);
  EXPECT_TRUE(CompareMatrices(RotationFromRpy(back), RotationFromRpy(rpy), 1e-14));
  // Yaw of exactly -pi is reported as +pi.
  const Eigen::Vector3d y = RpyFromRotation(RotationFromRpy(Eigen::Vector3d(0, 0, -kPi)));
  EXPECT_GT(y(2), 0.0);
}

TEST(RotationTest, RpyQuaternionRoundTrip) {
  std::mt19937 gen(5);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d rpy = RandomRpy(&gen, kMaxPitch);
    const Eigen::Quaterniond q = QuaternionFromRpy(rpy);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_TRUE(CompareMatrices(q.toRotationMatrix(), RotationFromRpy(rpy), 1e-14));
    EXPECT_TRUE(CompareMatrices(RpyFromQuaternion(q), rpy, 1e-12));
    // q and -q are the same rotation.
    const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_TRUE(CompareMatrices(RpyFromQuaternion(minus_q), rpy, 1e-12));
  }
}

TEST(RotationTest, ExpSO3MatchesAngleAxisAndLogInverts) {
  std::mt19937 gen(6);
  std::uniform_real_distribution<double> log_angle(-12.0, std::log10(kPi));
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d axis = RandomVector(&gen, 1.0).normalized();
    const double angle = std::pow(10.0, log_angle(gen));  // 1e-12 .. pi
    const Eigen::Vector3d w = angle * axis;
    const Eigen::Matrix3d R = ExpSO3(w);
    EXPECT_TRUE(CompareMatrices(R, Eigen::AngleAxisd(angle, axis).toRotationMatrix(), 1e-15));
    EXPECT_TRUE(CompareMatrices(R.transpose() * R, Eigen::Matrix3d::Identity(), 1e-15));
    if (angle < kPi - 1e-6) {
      EXPECT_TRUE(CompareMatrices(LogSO3(R), w, 1e-14 * std::max(1.0, angle)))
          << "angle = " << angle;
    }
  }
  EXPECT_TRUE(CompareMatrices(ExpSO3(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity(), 0.0));
  EXPECT_TRUE(CompareMatrices(LogSO3(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero(), 0.0));
  // At exactly pi the axis sign is free, but the rotation must be reproduced.
  const Eigen::Vector3d w_pi = kPi * Eigen::Vector3d(1, 2, 2) / 3.0;
  EXPECT_TRUE(CompareMatrices(ExpSO3(LogSO3(ExpSO3(w_pi))), ExpSO3(w_pi), 1e-14));
  EXPECT_NEAR(LogSO3(ExpSO3(w_pi)).norm(), kPi, 1e-12);
}

TEST(RotationTest, GimbalLockIsRefusedWithAHelpfulMessage) {
  for (const double pitch_deg : {90.0, -90.0, 89.7, -89.9}) {
    const Eigen::Matrix3d R = RotationFromRpy(Eigen::Vector3d(0.3, pitch_deg * kDeg, -0.2));
    try {
      RpyFromRotation(R);
      ADD_FAILURE() << "RpyFromRotation accepted pitch = " << pitch_deg << " deg";
    } catch (const std::domain_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("pitch"), std::string::npos) << msg;
      EXPECT_NE(msg.find("deg"), std::string::npos) << msg;
      EXPECT_NE(msg.find("singular"), std::string::npos) << msg;
      EXPECT_NE(msg.find("RpyFromRotation"), std::string::npos) << msg;
    }
    EXPECT_THROW(RpyFromQuaternion(QuaternionFromRpy(Eigen::Vector3d(0, pitch_deg * kDeg, 0))),
                 std::domain_error);
  }
  // Just outside the band is accepted.
  EXPECT_NO_THROW(RpyFromRotation(RotationFromRpy(Eigen::Vector3d(0.3, 89.4 * kDeg, -0.2))));
  EXPECT_NO_THROW(ThrowIfNearGimbalLock(-89.4 * kDeg, "test"));
  EXPECT_THROW(ThrowIfNearGimbalLock(90.4 * kDeg, "test"), std::domain_error);
}

TEST(RotationTest, WrapAngleProperties) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> big(-100.0, 100.0);
  for (int i = 0; i < kSamples; ++i) {
    const double a = big(gen);
    const double w = WrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    // Same angle modulo 2 pi: an integer number of turns apart.
    const double turns = (a - w) / (2 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
  // Identity on (-pi, pi], and the boundary goes to +pi.
  for (const double a : {0.0, 1.0, -1.0, 3.14, -3.14, kPi}) EXPECT_EQ(WrapAngle(a), a);
  EXPECT_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(2 * kPi + 0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(-2 * kPi - 0.5), -0.5, 1e-15);
  EXPECT_THROW(WrapAngle(std::nan("")), std::domain_error);
  EXPECT_THROW(WrapAngle(INFINITY), std::domain_error);
  EXPECT_TRUE(CompareMatrices(WrapRpy(Eigen::Vector3d(2 * kPi + 0.1, -2 * kPi - 0.2, 7.0)),
                              Eigen::Vector3d(0.1, -0.2, 7.0 - 2 * kPi), 1e-14));
}

}  // namespace
}  // namespace math
}  // namespace uvms
