/// The covariance propagation of one IMU step is P <- F P F^T + Q with F the Jacobian of the
/// nominal step with respect to the error state. Here the Jacobian is measured by central
/// finite differences of the filter's own nominal step (position, velocity and attitude
/// perturbed through Initialize, the biases through the held IMU sample: a bias b_a + h acts
/// as f_m - h) and must be the filter's documented F plus the order-dt^2 terms it leaves out;
/// and the filter's F P0 F^T, computed as two block-row operations (nav_filter.cc,
/// PropagateTo), read as P1(P0) - P1(0) (the covariance after the step from P0 less that from
/// zero, which is Q), must be the dense product F P0 F^T to rounding.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "nav/nav_filter_test_generator.h"
#include "uvms/common/rotation.h"

namespace uvms::nav::test {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct StepInput {
  Vector3d p{3.0, -2.0, 40.0}, rpy{0.1, -0.2, 0.7}, v{0.4, -0.1, 0.05};
  Vector3d f{0.3, -0.2, -9.5}, w{0.05, -0.08, 0.3};  // the held IMU sample
};

constexpr double kT0 = 10.0, kDt = 0.005;

// One IMU step from `in` with initial covariance P0: the filter after it.
NavFilter Step(const StepInput& in, const Matrix15d& P0) {
  ScenarioParams sp;
  NavFilter filter(TestConfig(sp));
  filter.Initialize(kT0, in.p, in.rpy, in.v, P0);
  sensors::ImuSample s0;
  s0.t = kT0;
  s0.specific_force_B = in.f;
  s0.angular_rate_B = in.w;
  filter.AddImu(s0);  // held, no propagation (dt = 0)
  sensors::ImuSample s1 = s0;
  s1.t = kT0 + kDt;
  filter.AddImu(s1);  // propagates over kDt with s0
  return filter;
}

// The error state of `a` relative to `b` (p, v, body attitude; biases stay zero).
Vector15d ErrorOf(const NavFilter& a, const NavFilter& b) {
  Vector15d e = Vector15d::Zero();
  e.segment<3>(kIdxP) = a.State().p_W - b.State().p_W;
  e.segment<3>(kIdxV) = a.State().v_W - b.State().v_W;
  e.segment<3>(kIdxTh) =
      math::LogSO3(b.State().q_WB.toRotationMatrix().transpose() * a.State().q_WB.toRotationMatrix());
  return e;
}

TEST(NavFilterPropagation, CovarianceStepIsTheFiniteDifferenceJacobianOfTheNominalStep) {
  const StepInput base;
  const Matrix15d zero = Matrix15d::Zero();
  const double h = 1e-6;
  Matrix15d F;
  for (int i = 0; i < kErrorDim; ++i) {
    StepInput plus = base, minus = base;
    const int block = i / 3 * 3, k = i % 3;
    auto perturb = [&](StepInput* in, double d) {
      if (block == kIdxP) in->p(k) += d;
      if (block == kIdxV) in->v(k) += d;
      if (block == kIdxTh) {
        Vector3d e = Vector3d::Zero();
        e(k) = d;
        in->rpy = math::RpyFromRotation(math::RotationFromRpy(in->rpy) * math::ExpSO3(e));
      }
      if (block == kIdxBa) in->f(k) -= d;  // bias + d, seen by the filter as f_m - d
      if (block == kIdxBg) in->w(k) -= d;
    };
    perturb(&plus, h);
    perturb(&minus, -h);
    const NavFilter fp = Step(plus, zero), fm = Step(minus, zero);
    const NavFilter f0 = Step(base, zero);
    F.col(i) = (ErrorOf(fp, f0) - ErrorOf(fm, f0)) / (2.0 * h);
  }
  // The biases are constant over a step (their rows: identity; the differences above see only
  // their effect on position, velocity and attitude).
  F.middleRows<6>(kIdxBa).setZero();
  F.block<6, 6>(kIdxBa, kIdxBa).setIdentity();

  // The filter's F (docs/NAVIGATION.md): first order in dt but for the exact attitude block.
  const Matrix3d R = math::RotationFromRpy(base.rpy);
  auto skew = [](const Vector3d& a) {
    Matrix3d S;
    S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    return S;
  };
  Matrix15d F_filter = Matrix15d::Identity();
  F_filter.block<3, 3>(kIdxP, kIdxV) = Matrix3d::Identity() * kDt;
  F_filter.block<3, 3>(kIdxV, kIdxTh) = -R * skew(base.f) * kDt;
  F_filter.block<3, 3>(kIdxV, kIdxBa) = -R * kDt;
  F_filter.block<3, 3>(kIdxTh, kIdxTh) = math::ExpSO3(base.w * kDt).transpose();
  F_filter.block<3, 3>(kIdxTh, kIdxBg) = -Matrix3d::Identity() * kDt;
  // The terms of order dt^2 that the filter's F leaves out: the nominal position also moves by
  // a dt^2 / 2, and a gyro bias error enters the attitude through the right Jacobian of SO(3),
  // J_r(w dt) = I - [w dt]x / 2 + O(dt^2). With them it is the Jacobian the differences measure.
  Matrix15d F_exact = F_filter;
  F_exact.block<3, 3>(kIdxP, kIdxTh) = -0.5 * R * skew(base.f) * kDt * kDt;
  F_exact.block<3, 3>(kIdxP, kIdxBa) = -0.5 * R * kDt * kDt;
  F_exact.block<3, 3>(kIdxTh, kIdxBg) = -(Matrix3d::Identity() - 0.5 * skew(base.w * kDt)) * kDt;
  const double jac_err = (F - F_exact).cwiseAbs().maxCoeff();
  std::printf("Jacobian: largest difference to the finite differences %.3g (dt^2 terms %.3g)\n",
              jac_err, (F_exact - F_filter).cwiseAbs().maxCoeff());
  EXPECT_LT(jac_err, 1e-7);  // central differences at h = 1e-6: ~1e-9 on these O(1) terms

  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  Matrix15d A;
  for (int r = 0; r < kErrorDim; ++r)
    for (int c = 0; c < kErrorDim; ++c) A(r, c) = n(rng);
  const Matrix15d P0 = 0.01 * A * A.transpose() + 1e-4 * Matrix15d::Identity();

  // The filter's two row operations are the dense F P0 F^T to rounding.
  const Matrix15d expected = F_filter * P0 * F_filter.transpose();
  const Matrix15d got = Step(base, P0).Covariance() - Step(base, zero).Covariance();
  const double rel = (got - expected).norm() / expected.norm();
  std::printf("F P0 F^T: the filter's against the dense product, relative difference %.3g\n", rel);
  EXPECT_LT(rel, 1e-13);
  EXPECT_NEAR((got - got.transpose()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace uvms::nav::test
