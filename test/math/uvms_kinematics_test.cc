#include "uvms/common/uvms_kinematics.h"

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

using test::kPi;
using test::kDeg;
using test::RandomVector;

using test::CompareMatrices;
using test::MatrixCompareType;

constexpr int kSamples = 50;
constexpr double kH = 1e-5;      // central differences, see euler_jacobian_test.cc
constexpr double kFdTol = 1e-6;  // relative

// q (6 + m entries) for an m-joint arm.
UvmsVector RandomConfiguration(std::mt19937* gen, int m = 4) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-60 * kDeg, 60 * kDeg);
  UvmsVector q(6 + m);
  q.head<3>() = RandomVector(gen, 20.0);
  q(3) = angle(*gen);
  q(4) = pitch(*gen);
  q(5) = angle(*gen);
  for (int j = 0; j < m; ++j) q(6 + j) = angle(*gen);
  return q;
}

UvmsVector RandomVelocity(std::mt19937* gen, int m = 4) {
  UvmsVector zeta(6 + m);
  zeta.head<3>() = RandomVector(gen, 1.0);
  zeta.segment<3>(3) = RandomVector(gen, 1.0);
  for (int j = 0; j < m; j += 3) {
    const Eigen::Vector3d r = RandomVector(gen, 1.0);
    for (int k = 0; k < 3 && j + k < m; ++k) zeta(6 + j + k) = r(k);
  }
  return zeta;
}

// An arbitrary arm of m joints (random DH, mount and tool frames) to exercise the general
// formulas.
ArmParams RandomArm(std::mt19937* gen, int m = 4) {
  std::uniform_real_distribution<double> len(-0.3, 0.3);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  ArmParams p;
  p.dh.resize(static_cast<size_t>(m));
  for (DhRow& r : p.dh) r = DhRow{len(*gen), angle(*gen), len(*gen), angle(*gen)};
  p.X_BM.linear() = ExpSO3(RandomVector(gen, 2.0));
  p.X_BM.translation() = RandomVector(gen, 0.5);
  p.X_4E.linear() = ExpSO3(RandomVector(gen, 2.0));
  p.X_4E.translation() = RandomVector(gen, 0.2);
  return p;
}

// q(t) for the motion with generalized velocity zeta, to first order in t (enough for
// central differences): p += R v t, R = R Exp(w t), q_m += qdot t.
UvmsVector Advance(const UvmsVector& q, const UvmsVector& zeta, double t) {
  const Eigen::Matrix3d R = RotationFromRpy(q.segment<3>(3));
  const auto m = q.size() - 6;
  UvmsVector out(q.size());
  out.head<3>() = q.head<3>() + R * zeta.head<3>() * t;
  out.segment<3>(3) = RpyFromRotation(R * ExpSO3(zeta.segment<3>(3) * t));
  out.tail(m) = q.tail(m) + zeta.tail(m) * t;
  return out;
}

// The arms the general tests sweep: sample i uses the Reach Alpha 5 (4 joints) for even i,
// else a random arm of 1..7 joints (m = 1 + (i / 2) % 7: every count appears).
ArmParams SampleArm(int i, std::mt19937* gen) {
  return (i % 2 == 0) ? ReachAlpha5Default() : RandomArm(gen, 1 + (i / 2) % kMaxArmJoints);
}

TEST(UvmsKinematicsTest, DhTransformIsRzTzTxRx) {
  std::mt19937 gen(41);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < kSamples; ++i) {
    const DhRow row{u(gen), u(gen), u(gen), u(gen)};
    const double q = u(gen);
    const Eigen::Isometry3d expected(
        Eigen::AngleAxisd(q + row.theta_offset, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, row.d) * Eigen::Translation3d(row.a, 0, 0) *
        Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
    EXPECT_TRUE(CompareMatrices(DhTransform(row, q).matrix(), expected.matrix(), 1e-15));
  }
}

TEST(UvmsKinematicsTest, PlanarArmHandComputed) {
  // A planar 4R arm (alpha = d = 0) mounted at the body origin: links 0.4, 0.3, 0.2, 0.1 m.
  ArmParams p;
  p.dh = {DhRow{0.4, 0, 0, 0}, DhRow{0.3, 0, 0, 0}, DhRow{0.2, 0, 0, 0}, DhRow{0.1, 0, 0, 0}};
  UvmsVector q = UvmsVector::Zero(10);
  q.head<3>() << 1, 2, 3;
  EXPECT_TRUE(CompareMatrices(ForwardKinematics(p, q).translation(), Eigen::Vector3d(2, 2, 3),
                              1e-15));
  // Joint 1 +90 deg, joint 2 -90 deg: links 2..4 back along body x: EE at (0.6, 0.4, 0) in B.
  // Vehicle yawed 90 deg: body x -> world y (east), body y -> world -x: EE at p + (-0.4, 0.6, 0).
  q.segment<3>(3) << 0, 0, kPi / 2;
  q.tail<4>() << kPi / 2, -kPi / 2, 0, 0;
  const Eigen::Isometry3d X_WE = ForwardKinematics(p, q);
  EXPECT_TRUE(CompareMatrices(X_WE.translation(), Eigen::Vector3d(0.6, 2.6, 3), 1e-15));
  EXPECT_TRUE(CompareMatrices(X_WE.linear(), RotationFromRpy(Eigen::Vector3d(0, 0, kPi / 2)),
                              1e-15));
  // Its Jacobian: joint 4 moves the EE by z x r = e_z(world) x (0.1 along world y) = -0.1 x.
  const UvmsJacobian J = GeometricJacobian(p, q);
  EXPECT_TRUE(CompareMatrices(J.col(9), (Vector6d() << -0.1, 0, 0, 0, 0, 1).finished(), 1e-15));
}

TEST(UvmsKinematicsTest, ReachAlpha5DefaultGeometry) {
  const ArmParams p = ReachAlpha5Default();
  EXPECT_NO_THROW(ValidateArmParams(p));
  EXPECT_TRUE(CompareMatrices(p.X_BM.translation(), Eigen::Vector3d(0.25, 0, 0.10), 0.0));
  // Joint 1 axis (base z) forward, base x down.
  EXPECT_TRUE(CompareMatrices(p.X_BM.linear().col(2), Eigen::Vector3d::UnitX(), 0.0));
  EXPECT_TRUE(CompareMatrices(p.X_BM.linear().col(0), Eigen::Vector3d::UnitZ(), 0.0));
  EXPECT_NEAR(p.dh[1].a, 0.15071, 0.0);
  EXPECT_NEAR(p.dh[3].d, -0.180, 0.0);
  // The documented working pose: 0.37 m forward of and 0.10 m below the mount.
  UvmsVector q = UvmsVector::Zero(10);
  q.tail<4>() << 0, 2.5, 1.5, 0;
  const UvmsFrames f = ForwardKinematicsAllFrames(p, q);
  const Eigen::Vector3d p_ME_B = f.X_WE.translation() - f.X_Wk[0].translation();
  EXPECT_NEAR(p_ME_B.x(), 0.37, 0.01);
  EXPECT_NEAR(p_ME_B.y(), 0.0, 1e-12);
  EXPECT_NEAR(p_ME_B.z(), 0.10, 0.01);
  // Reach never exceeds the sum of the DH lengths (0.417 m), and is about 0.4 m.
  std::mt19937 gen(42);
  double max_reach = 0.0;
  for (int i = 0; i < 2000; ++i) {
    UvmsVector qs = RandomConfiguration(&gen);
    const UvmsFrames fs = ForwardKinematicsAllFrames(p, qs);
    max_reach = std::max(max_reach, (fs.X_WE.translation() - fs.X_Wk[0].translation()).norm());
  }
  EXPECT_LE(max_reach, 0.020 + 0.15071 + 0.020 + 0.180 + 0.0462);
  EXPECT_GT(max_reach, 0.37);
}

TEST(UvmsKinematicsTest, AllFramesAreTheDhChain) {
  std::mt19937 gen(43);
  for (int i = 0; i < kSamples; ++i) {
    const ArmParams p = SampleArm(i, &gen);
    const UvmsVector q = RandomConfiguration(&gen, p.num_joints());
    const UvmsFrames f = ForwardKinematicsAllFrames(p, q);
    EXPECT_TRUE(CompareMatrices(f.X_WB.translation(), q.head<3>(), 0.0));
    EXPECT_TRUE(CompareMatrices(f.X_WB.linear(), RotationFromRpy(q.segment<3>(3)), 0.0));
    EXPECT_TRUE(CompareMatrices(f.X_Wk[0].matrix(), (f.X_WB * p.X_BM).matrix(), 1e-14));
    Eigen::Isometry3d X = f.X_Wk[0];
    ASSERT_EQ(f.num_joints, p.num_joints());
    for (int k = 1; k <= p.num_joints(); ++k) {
      X = X * DhTransform(p.dh[k - 1], q(5 + k));
      EXPECT_TRUE(CompareMatrices(f.X_Wk[k].matrix(), X.matrix(), 1e-13)) << "frame " << k;
    }
    EXPECT_TRUE(CompareMatrices(f.X_WE.matrix(), (X * p.X_4E).matrix(), 1e-13));
    EXPECT_TRUE(CompareMatrices(ForwardKinematics(p, q).matrix(), f.X_WE.matrix(), 0.0));
  }
}

TEST(UvmsKinematicsTest, GeometricJacobianMatchesFiniteDifferences) {
  std::mt19937 gen(44);
  for (int i = 0; i < kSamples; ++i) {
    const ArmParams p = SampleArm(i, &gen);
    const UvmsVector q = RandomConfiguration(&gen, p.num_joints());
    const UvmsVector zeta = RandomVelocity(&gen, p.num_joints());
    ASSERT_EQ(GeometricJacobian(p, q).cols(), 6 + p.num_joints());
    const Eigen::Isometry3d Xp = ForwardKinematics(p, Advance(q, zeta, kH));
    const Eigen::Isometry3d Xm = ForwardKinematics(p, Advance(q, zeta, -kH));
    Vector6d V_fd;
    V_fd << (Xp.translation() - Xm.translation()) / (2 * kH),
        LogSO3(Xp.linear() * Xm.linear().transpose()) / (2 * kH);
    EXPECT_TRUE(CompareMatrices(GeometricJacobian(p, q) * zeta, V_fd, kFdTol,
                                MatrixCompareType::relative))
        << "q = " << q.transpose() << "\nzeta = " << zeta.transpose();
  }
}

TEST(UvmsKinematicsTest, GeometricJacobianColumnsMatchFiniteDifferences) {
  // Column by column (unit zeta), so a wrong column cannot hide behind the others; for the
  // Reach Alpha 5 and for random 5- and 6-joint arms.
  std::mt19937 gen(45);
  for (const ArmParams& p : {ReachAlpha5Default(), RandomArm(&gen, 5), RandomArm(&gen, 6)}) {
    const int n = p.dofs();
    const UvmsVector q = RandomConfiguration(&gen, p.num_joints());
    const UvmsJacobian J = GeometricJacobian(p, q);
    ASSERT_EQ(J.cols(), n);
    UvmsJacobian J_fd(6, n);
    for (int j = 0; j < n; ++j) {
      const UvmsVector e = UvmsVector::Unit(n, j);
      const Eigen::Isometry3d Xp = ForwardKinematics(p, Advance(q, e, kH));
      const Eigen::Isometry3d Xm = ForwardKinematics(p, Advance(q, e, -kH));
      J_fd.col(j) << (Xp.translation() - Xm.translation()) / (2 * kH),
          LogSO3(Xp.linear() * Xm.linear().transpose()) / (2 * kH);
    }
    EXPECT_TRUE(CompareMatrices(J, J_fd, kFdTol, MatrixCompareType::relative))
        << p.num_joints() << " joints";
  }
}

TEST(UvmsKinematicsTest, GeometricJacobianDotMatchesFiniteDifferences) {
  std::mt19937 gen(46);
  for (int i = 0; i < kSamples; ++i) {
    const ArmParams p = SampleArm(i, &gen);
    const UvmsVector q = RandomConfiguration(&gen, p.num_joints());
    const UvmsVector zeta = RandomVelocity(&gen, p.num_joints());
    const UvmsJacobian Jd_fd = (GeometricJacobian(p, Advance(q, zeta, kH)) -
                                GeometricJacobian(p, Advance(q, zeta, -kH))) /
                               (2 * kH);
    const UvmsJacobian Jd = GeometricJacobianDot(p, q, zeta);
    ASSERT_EQ(Jd.cols(), p.dofs());
    EXPECT_TRUE(CompareMatrices(Jd, Jd_fd, kFdTol, MatrixCompareType::relative))
        << "q = " << q.transpose() << "\nzeta = " << zeta.transpose();
    // Not trivially zero.
    EXPECT_GT(Jd.norm(), 1e-3);
  }
}

TEST(UvmsKinematicsTest, VehicleKinematicsJacobianMatchesFiniteDifferences) {
  std::mt19937 gen(47);
  for (int i = 0; i < kSamples; ++i) {
    const UvmsVector q = RandomConfiguration(&gen);
    UvmsVector zeta = RandomVelocity(&gen);
    zeta.tail<4>().setZero();
    const UvmsVector qp = Advance(q, zeta, kH), qm = Advance(q, zeta, -kH);
    Vector6d eta_dot_fd;
    eta_dot_fd << (qp.head<3>() - qm.head<3>()) / (2 * kH),
        WrapRpy(qp.segment<3>(3) - qm.segment<3>(3)) / (2 * kH);
    EXPECT_TRUE(CompareMatrices(VehicleKinematicsJacobian(q.segment<3>(3)) * zeta.head<6>(),
                                eta_dot_fd, kFdTol, MatrixCompareType::relative));
  }
}

TEST(UvmsKinematicsTest, ErrorsNameTheProblem) {
  const ArmParams p = ReachAlpha5Default();
  UvmsVector q = UvmsVector::Zero(10);
  q(4) = 90 * kDeg;  // vehicle pitched vertical: geometric Jacobians still fine
  EXPECT_NO_THROW(GeometricJacobian(p, q));
  EXPECT_NO_THROW(GeometricJacobianDot(p, q, UvmsVector::Ones(10)));
  try {
    VehicleKinematicsJacobian(q.segment<3>(3));
    ADD_FAILURE() << "VehicleKinematicsJacobian accepted pitch = 90 deg";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("pitch"), std::string::npos) << e.what();
  }
  q(7) = std::nan("");
  try {
    ForwardKinematics(p, q);
    ADD_FAILURE() << "ForwardKinematics accepted NaN";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q_m[1]"), std::string::npos) << e.what();
  }
  UvmsVector zeta = UvmsVector::Zero(10);
  zeta(3) = INFINITY;
  EXPECT_THROW(GeometricJacobianDot(p, UvmsVector::Zero(10), zeta), std::invalid_argument);
  ArmParams bad = p;
  bad.X_BM.linear() *= 1.01;
  EXPECT_THROW(ValidateArmParams(bad), std::invalid_argument);
  // A q that is not 6 + m long (a 5-entry arm vector for the 4-joint arm) is refused, naming
  // the expected size.
  try {
    ForwardKinematics(p, UvmsVector::Zero(11));
    ADD_FAILURE() << "ForwardKinematics accepted 11 entries for a 4-joint arm";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 6 + 4"), std::string::npos) << e.what();
  }
  ArmParams none = p;
  none.dh.clear();
  EXPECT_THROW(ValidateArmParams(none), std::invalid_argument);
  ArmParams eight = p;
  eight.dh.resize(8);
  EXPECT_THROW(ValidateArmParams(eight), std::invalid_argument);
}

}  // namespace
}  // namespace math
}  // namespace uvms
