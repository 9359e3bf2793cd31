#include "uvms/common/orientation_error.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_samples.h"
#include "uvms/common/rotation.h"

namespace uvms {
namespace math {
namespace {

using test::kPi;
using test::RandomVector;
using test::RandomRotation;

using test::CompareMatrices;
using test::MatrixCompareType;

constexpr int kSamples = 100;

TEST(OrientationErrorTest, ZeroWhenAttitudesAgree) {
  std::mt19937 gen(31);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Matrix3d R = RandomRotation(&gen);
    EXPECT_TRUE(CompareMatrices(OrientationErrorOuterProduct(R, R), Eigen::Vector3d::Zero(),
                                1e-15));
  }
}

TEST(OrientationErrorTest, HandComputedNinetyDegreesAboutZ) {
  // R = Rz(90 deg) = [n o a] with n = (0,1,0), o = (-1,0,0), a = (0,0,1); R_d = I.
  // n x n_d = (0,1,0) x (1,0,0) = (0,0,-1); o x o_d = (-1,0,0) x (0,1,0) = (0,0,-1);
  // a x a_d = 0; eps = 1/2 (0,0,-2) = (0,0,-1) = -sin(90 deg) e_z.
  Eigen::Matrix3d R;
  R << 0, -1, 0,
       1, 0, 0,
       0, 0, 1;
  EXPECT_TRUE(CompareMatrices(OrientationErrorOuterProduct(R, Eigen::Matrix3d::Identity()),
                              Eigen::Vector3d(0, 0, -1), 1e-15));
  // Swapping current and desired flips the sign.
  EXPECT_TRUE(CompareMatrices(OrientationErrorOuterProduct(Eigen::Matrix3d::Identity(), R),
                              Eigen::Vector3d(0, 0, 1), 1e-15));
}

TEST(OrientationErrorTest, SmallErrorIsMinusDeltaToSecondOrder) {
  // R = Exp(delta_W) R_d  =>  eps = -delta_W + O(|delta|^3): desired-minus-current.
  std::mt19937 gen(32);
  for (const double scale : {1e-2, 1e-3, 1e-4}) {
    for (int i = 0; i < kSamples; ++i) {
      const Eigen::Matrix3d R_d = RandomRotation(&gen);
      const Eigen::Vector3d delta = RandomVector(&gen, scale);
      const Eigen::Vector3d eps = OrientationErrorOuterProduct(ExpSO3(delta) * R_d, R_d);
      const double n = delta.norm();
      // |eps + delta| <= |delta|^2 (the true residual is |delta|^3 / 6; 1e-15 for roundoff).
      EXPECT_LE((eps + delta).norm(), n * n + 1e-15) << "delta = " << delta.transpose();
      // And it is genuinely small-angle: not equal to +delta.
      EXPECT_GT((eps - delta).norm(), 1.9 * n);
    }
  }
}

TEST(OrientationErrorTest, ExactlyMinusSineOfAngleTimesAxis) {
  // Derived in orientation_error.h: eps = -sin|delta| delta/|delta|, delta = Log(R R_d^T).
  std::mt19937 gen(33);
  std::uniform_real_distribution<double> angle(0.01, kPi - 0.01);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Matrix3d R_d = RandomRotation(&gen);
    const Eigen::Vector3d axis = RandomVector(&gen, 1.0).normalized();
    const double a = angle(gen);
    const Eigen::Vector3d eps =
        OrientationErrorOuterProduct(ExpSO3(a * axis) * R_d, R_d);
    EXPECT_TRUE(CompareMatrices(eps, -std::sin(a) * axis, 1e-14)) << "angle = " << a;
  }
}

TEST(OrientationErrorTest, PoseErrorIsCurrentMinusDesiredInBothHalves) {
  std::mt19937 gen(34);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Matrix3d R_d = RandomRotation(&gen);
    const Eigen::Vector3d p_d = RandomVector(&gen, 10.0);
    const Eigen::Vector3d dp = RandomVector(&gen, 1.0);
    const Eigen::Vector3d delta = RandomVector(&gen, 1e-3);
    const Vector6d e = PoseErrorCurrentMinusDesired(p_d + dp, ExpSO3(delta) * R_d, p_d, R_d);
    EXPECT_TRUE(CompareMatrices(e.head<3>(), dp, 1e-14));
    EXPECT_LE((e.tail<3>() - delta).norm(), delta.squaredNorm() + 1e-15);
  }
}

}  // namespace
}  // namespace math
}  // namespace uvms
