#include "uvms/ctrl/prescribed_performance_estimator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/thrown_message.h"
#include "uvms/common/constants.h"

namespace uvms {
namespace ctrl {
namespace {

using test::ThrownMessage;

using test::CompareMatrices;
using ::uvms::math::kPi;

double Wrap(double a) {
  double r = std::remainder(a, 2.0 * kPi);
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

// A smooth object trajectory with the paper's magnitudes (speeds up to ~0.35 m/s, slow
// attitude changes): ramps and sinusoids. x = [p (m); roll, pitch, yaw (rad)], yaw unwrapped.
struct Reference {
  // Position, velocity, acceleration and jerk of each axis at time t.
  Vector6d X(double t) const {
    Vector6d x;
    x << 0.3 * t, 2.0 * std::sin(w1 * t), 5.0 + 0.1 * t + 0.5 * std::sin(0.3 * t),
        0.1 * std::sin(0.5 * t), 0.05 * std::cos(0.4 * t) - 0.05,
        yaw0 + yaw_rate * t + 0.3 * std::sin(0.2 * t);
    return x;
  }
  Vector6d V(double t) const {
    Vector6d v;
    v << 0.3, 2.0 * w1 * std::cos(w1 * t), 0.1 + 0.15 * std::cos(0.3 * t),
        0.05 * std::cos(0.5 * t), -0.02 * std::sin(0.4 * t), yaw_rate + 0.06 * std::cos(0.2 * t);
    return v;
  }
  Vector6d A(double t) const {
    Vector6d a;
    a << 0.0, -2.0 * w1 * w1 * std::sin(w1 * t), -0.045 * std::sin(0.3 * t),
        -0.025 * std::sin(0.5 * t), -0.008 * std::cos(0.4 * t), -0.012 * std::sin(0.2 * t);
    return a;
  }
  // Bounds over all t of |acceleration| and |jerk| per axis.
  Vector6d MaxA() const {
    Vector6d a;
    a << 0.0, 2.0 * w1 * w1, 0.045, 0.025, 0.008, 0.012;
    return a;
  }
  Vector6d MaxV() const {
    Vector6d v;
    v << 0.3, 2.0 * w1, 0.25, 0.05, 0.02, yaw_rate + 0.06;
    return v;
  }
  Vector6d MaxJerk() const {
    Vector6d j;
    j << 0.0, 2.0 * w1 * w1 * w1, 0.0135, 0.0125, 0.0032, 0.0024;
    return j;
  }
  // What a navigation filter publishes: angles wrapped to (-pi, pi].
  Vector6d Measured(double t) const {
    Vector6d x = X(t);
    for (int j = 3; j < 6; ++j) x(j) = Wrap(x(j));
    return x;
  }
  double w1 = 2.0 * kPi / 30.0;  // rad/s
  double yaw0 = 0.0;             // rad
  double yaw_rate = 0.05;        // rad/s
};

// The steady error of eq12 on a velocity v is e = rho tanh(v / 2k); while rho still shrinks it
// moves at tanh(|v|/2k) |rho_dot|, which shows up as a velocity error of xhat_dot. Its bound
// at time t per axis [unit/s].
Vector6d ShrinkTerm(const PrescribedPerformanceConfig& cfg, const Vector6d& max_v, double t) {
  Vector6d shrink;
  for (int j = 0; j < 6; ++j) {
    const double rho_dot = cfg.lambda * (cfg.rho_0(j) - cfg.rho_inf(j)) * std::exp(-cfg.lambda * t);
    shrink(j) = std::tanh(max_v(j) / (2.0 * cfg.k(j))) * rho_dot;
  }
  return shrink;
}

Vector6d WrappedError(const Vector6d& x, const Vector6d& xhat) {
  Vector6d e = x - xhat;
  for (int j = 3; j < 6; ++j) e(j) = Wrap(e(j));
  return e;
}

struct RunStats {
  bool left_funnel = false;          // |e_true| >= rho at some sample
  double max_ratio = 0.0;            // max |e_true / rho| over samples and axes
  Vector6d max_abs_e_after_10s = Vector6d::Zero();  // m, rad
  Vector6d max_vel_err_after_10s = Vector6d::Zero();  // |xhat_dot - xdot|
  Vector6d max_acc_err_after_10s = Vector6d::Zero();  // |xhat_ddot_mean - xddot|
  std::int64_t clamps = 0;
};

// Runs the estimator on the sampled reference at period dt for duration T; the true error
// is measured against the reference at each output time.
RunStats RunOnReference(const PrescribedPerformanceConfig& cfg, const Reference& ref, double dt, double T) {
  PrescribedPerformanceEstimator ppe(cfg);
  ppe.Reset(ref.Measured(0.0), 0.0);
  RunStats st;
  const int steps = static_cast<int>(std::lround(T / dt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const PrescribedPerformanceOutput out = ppe.Step(ref.Measured(t), ref.V(t), dt);
    const double t1 = (k + 1) * dt;
    const Vector6d e = WrappedError(ref.X(t1), out.xhat);
    const Vector6d rho = ppe.Rho(t1);
    for (int j = 0; j < 6; ++j) {
      if (!(std::abs(e(j)) < rho(j))) st.left_funnel = true;
      st.max_ratio = std::max(st.max_ratio, std::abs(e(j)) / rho(j));
      if (t1 >= 10.0) {
        st.max_abs_e_after_10s(j) = std::max(st.max_abs_e_after_10s(j), std::abs(e(j)));
        st.max_vel_err_after_10s(j) =
            std::max(st.max_vel_err_after_10s(j), std::abs(out.xhat_dot(j) - ref.V(t1)(j)));
        st.max_acc_err_after_10s(j) =
            std::max(st.max_acc_err_after_10s(j), std::abs(out.xhat_ddot_mean(j) - ref.A(t1)(j)));
      }
    }
  }
  st.clamps = ppe.clamp_count();
  return st;
}

TEST(PrescribedPerformanceEstimatorTest, RhoIsThePerformanceFunction) {
  PrescribedPerformanceEstimator ppe{PrescribedPerformanceConfig{}};
  ppe.Reset(Vector6d::Zero(), 2.0);  // rho is measured from the Reset time
  Vector6d rho_0;
  rho_0 << 5, 4, 4, 1, 1, 1;
  EXPECT_TRUE(CompareMatrices(ppe.Rho(2.0), rho_0, 1e-15));
  EXPECT_TRUE(CompareMatrices(ppe.Rho(2.0 + 50.0), Vector6d::Constant(0.03), 1e-15));
  // rho(1 s) = 4.97 e^-1 + 0.03 for axis 1.
  EXPECT_NEAR(ppe.Rho(3.0)(0), 4.97 * std::exp(-1.0) + 0.03, 1e-14);
  const double h = 1e-6;
  for (double t : {2.0, 2.5, 4.0, 9.0}) {
    const Vector6d fd = (ppe.Rho(t + h) - ppe.Rho(t - h)) / (2.0 * h);
    EXPECT_TRUE(CompareMatrices(ppe.RhoDot(t), fd, 1e-8)) << "t = " << t;
  }
}

// eq13 is the time derivative of eq12 along any smooth e(t), rho(t).
TEST(PrescribedPerformanceEstimatorTest, Eq13IsTheTimeDerivativeOfEq12) {
  PrescribedPerformanceEstimator ppe{PrescribedPerformanceConfig{}};
  auto rho = [](double t) { return 2.0 * std::exp(-t) + 0.05; };
  auto rho_dot = [](double t) { return -2.0 * std::exp(-t); };
  auto e = [&](double t) { return 0.9 * rho(t) * std::sin(3.0 * t); };  // |e/rho| <= 0.9
  auto e_dot = [&](double t) {
    return 0.9 * (rho_dot(t) * std::sin(3.0 * t) + 3.0 * rho(t) * std::cos(3.0 * t));
  };
  const double h = 1e-6;
  for (double t = 0.0; t < 6.0; t += 0.01) {
    const double fd =
        (ppe.Eq12(0, e(t + h), rho(t + h), nullptr) - ppe.Eq12(0, e(t - h), rho(t - h), nullptr)) /
        (2.0 * h);
    const double a = ppe.Eq13(0, e(t), e_dot(t), rho(t), rho_dot(t));
    // Truncation ~ h^2 f''' and round-off ~ 1e-16 |f| / h stay below 1e-6 relative.
    EXPECT_NEAR(a, fd, 1e-6 * std::max(1.0, std::abs(a))) << "t = " << t;
  }
  // The clamp: at |e| >= rho eq12 stays finite and reports it.
  bool clamped = false;
  const double v = ppe.Eq12(0, 2.0, 1.0, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_NEAR(v, 1.2 * std::log((2.0 - 1e-9) / 1e-9), 1e-6);
  ppe.Eq12(0, 0.5, 1.0, &clamped);
  EXPECT_FALSE(clamped);
}

TEST(PrescribedPerformanceEstimatorTest, TracksSmoothTrajectoryInsideFunnelAtPaperPeriod) {
  const Reference ref;
  const PrescribedPerformanceConfig cfg;  // paper Table II, RK4 sub-steps of 0.02 s
  const double dt = 0.1;                  // the paper's sampling time
  const RunStats st = RunOnReference(cfg, ref, dt, 60.0);
  // eq11 at every sample and never a clamp.
  EXPECT_FALSE(st.left_funnel) << "max |e/rho| = " << st.max_ratio;
  EXPECT_EQ(st.clamps, 0);
  // After 10 s rho(t) <= 0.03 + 4.97 e^-10 = 0.0302 and the error is inside rho_inf itself.
  // The steady error of a ramp with speed v is rho tanh(v / 2k) ~ 0.12 rho at 0.3 m/s.
  for (int j = 0; j < 6; ++j) {
    EXPECT_LE(st.max_abs_e_after_10s(j), cfg.rho_inf(j)) << "axis " << j;
  }
  // xhat_dot: within a step the first-order hold moves at the velocity measured at the start,
  // which eq12 tracks with a time constant ~rho/2k = 12.5 ms << dt. The output at t + dt
  // therefore lags the true velocity by one period: |xddot| dt + |jerk| dt^2 / 2, plus a
  // transient decayed by exp(-2k dt / rho_inf) = exp(-8). On top of that the steady error
  // still shrinks with rho (ShrinkTerm, 2.8e-5 m/s on the 0.3 m/s ramp at 10 s). Bound with a
  // 25 % margin and a 1e-7 floor; for the ramp (axis 0) only the shrink term is left.
  const Vector6d shrink = ShrinkTerm(cfg, ref.MaxV(), 10.0);
  const Vector6d tol = 1.25 * (ref.MaxA() * dt + ref.MaxJerk() * dt * dt / 2.0 + shrink) +
                       Vector6d::Constant(1e-7);
  for (int j = 0; j < 6; ++j) {
    EXPECT_LE(st.max_vel_err_after_10s(j), tol(j)) << "axis " << j;
  }
  // Not vacuous: the one-period lag is really there on the sinusoidal axis.
  EXPECT_GT(st.max_vel_err_after_10s(1), 0.5 * tol(1));
  // The period mean of eq13 (tick-to-tick difference of eq12) is then the mean acceleration
  // over [t - dt, t], i.e. a(t - dt/2), compared here with a(t + dt): a lag of 1.5 periods,
  // 1.5 |jerk| dt, plus the exp(-8) transient of the velocity jump |xddot| dt divided by dt,
  // plus the derivative lambda * ShrinkTerm. 25 % margin and a 1e-7 floor.
  const Vector6d acc_tol = 1.25 * (1.5 * ref.MaxJerk() * dt + std::exp(-8.0) * ref.MaxA() +
                                   cfg.lambda * shrink) +
                           Vector6d::Constant(1e-7);
  for (int j = 0; j < 6; ++j) {
    EXPECT_LE(st.max_acc_err_after_10s(j), acc_tol(j)) << "axis " << j;
  }
}

// docs/CONTROL.md departure 7: the linearised gain of eq12 is 2k/rho_inf = 80 1/s, so one Euler step of
// 0.1 s per control period (gain * h = 8 > 2) is unstable once rho has shrunk.
TEST(PrescribedPerformanceEstimatorTest, OneEulerStepPerPeriodLeavesFunnel) {
  const Reference ref;
  PrescribedPerformanceConfig cfg;
  cfg.integrator = PpeIntegrator::kExplicitEuler;
  cfg.max_substep = 0.1;
  const RunStats trap = RunOnReference(cfg, ref, 0.1, 30.0);
  EXPECT_GT(trap.clamps, 0);
  EXPECT_TRUE(trap.left_funnel);
  // RK4 with one 0.1 s step is no better (stability limit 2.79 / 80 = 0.035 s).
  cfg.integrator = PpeIntegrator::kRk4;
  const RunStats rk4 = RunOnReference(cfg, ref, 0.1, 30.0);
  EXPECT_GT(rk4.clamps, 0);
  // The same Euler scheme with 0.02 s sub-steps (gain * h = 1.6 < 2) stays inside.
  cfg.integrator = PpeIntegrator::kExplicitEuler;
  cfg.max_substep = 0.02;
  const RunStats ok = RunOnReference(cfg, ref, 0.1, 30.0);
  EXPECT_EQ(ok.clamps, 0);
  EXPECT_FALSE(ok.left_funnel);
}

// Continuous-time setting: measurement at 1 kHz, eq13 evaluated with the exact measurement
// (Evaluate), compared with the central difference in time of eq12 (Evaluate's xhat_dot).
TEST(PrescribedPerformanceEstimatorTest, Eq13MatchesDerivativeOfEq12InContinuousTime) {
  const Reference ref;
  const PrescribedPerformanceConfig cfg;
  PrescribedPerformanceEstimator ppe(cfg);
  ppe.Reset(ref.Measured(0.0), 0.0);
  const double dt = 1e-3;
  const int steps = 20000;
  std::vector<PrescribedPerformanceOutput> out;
  out.reserve(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    out.push_back(ppe.Evaluate(ref.Measured(t), ref.V(t)));
    ppe.Step(ref.Measured(t), ref.V(t), dt);
  }
  EXPECT_EQ(ppe.clamp_count(), 0);
  // Sources of mismatch: (i) the integrator sees the first-order hold, which differs from
  // x(t) by <= |xddot| dt^2 / 2; eq12's gain G = 2k/(rho(1-r^2)) turns that into a velocity
  // error G |xddot| dt^2/2, and eq13 multiplies a velocity error by G again:
  // G^2 |xddot| dt^2 / 2, with G = 85 1/s at rho_inf and |r| <= 0.25 (the largest ratio of
  // this trajectory). (ii) the central difference's truncation dt^2 |d^3 xhat_dot / dt^3| / 6,
  // negligible at dt = 1 ms. Floor 1e-6 for the ramp axis.
  const double G = 85.0;
  const Vector6d tol = G * G * ref.MaxA() * dt * dt / 2.0 + Vector6d::Constant(1e-6);
  Vector6d worst = Vector6d::Zero();
  for (int k = 1; k < steps; ++k) {
    const Vector6d fd = (out[k + 1].xhat_dot - out[k - 1].xhat_dot) / (2.0 * dt);
    worst = worst.cwiseMax((out[k].xhat_ddot - fd).cwiseAbs());
  }
  for (int j = 0; j < 6; ++j) EXPECT_LE(worst(j), tol(j)) << "axis " << j;
  // In continuous time eq13 is the object's acceleration after the transient, lagged by the
  // filter time constant ~1/G' with G' = 2k/rho >= 2k/0.0302 ~ 79 1/s: error |jerk| / G',
  // plus lambda * ShrinkTerm(10 s) (the funnel still closing). 50 % margin, 1e-7 floor.
  Vector6d acc_err = Vector6d::Zero();
  for (int k = 10000; k <= steps; ++k) {
    acc_err = acc_err.cwiseMax((out[k].xhat_ddot - ref.A(k * dt)).cwiseAbs());
  }
  const Vector6d acc_tol =
      1.5 * (ref.MaxJerk() / 79.0 + cfg.lambda * ShrinkTerm(cfg, ref.MaxV(), 10.0)) +
      Vector6d::Constant(1e-7);
  for (int j = 0; j < 6; ++j) EXPECT_LE(acc_err(j), acc_tol(j)) << "axis " << j;
}

TEST(PrescribedPerformanceEstimatorTest, YawCrossingPiDoesNotJump) {
  Reference ref;
  ref.yaw0 = 2.4;      // rad; with 0.05 rad/s and the sinusoid, yaw crosses +pi at ~t = 12 s
  ref.yaw_rate = 0.05;
  const PrescribedPerformanceConfig cfg;
  PrescribedPerformanceEstimator ppe(cfg);
  ppe.Reset(ref.Measured(0.0), 0.0);
  const double dt = 0.1;
  int crossings = 0;
  double prev_meas = ref.Measured(0.0)(5);
  double prev_rate = 0.0;
  double max_rate_jump = 0.0;
  for (int k = 0; k < 600; ++k) {
    const double t = k * dt;
    const Vector6d x = ref.Measured(t);
    if (std::abs(x(5) - prev_meas) > kPi) ++crossings;
    prev_meas = x(5);
    const PrescribedPerformanceOutput out = ppe.Step(x, ref.V(t), dt);
    EXPECT_LT(std::abs(out.e(5)), out.rho(5)) << "t = " << t;
    EXPECT_GT(out.xhat(5), -kPi);
    EXPECT_LE(out.xhat(5), kPi);
    const double true_err = Wrap(ref.X(t + dt)(5) - out.xhat(5));
    EXPECT_LT(std::abs(true_err), ppe.Rho(t + dt)(5)) << "t = " << t;
    if (t > 5.0) {
      max_rate_jump = std::max(max_rate_jump, std::abs(out.xhat_dot(5) - prev_rate));
    }
    prev_rate = out.xhat_dot(5);
  }
  EXPECT_GE(crossings, 1);
  EXPECT_EQ(ppe.clamp_count(), 0);
  // eq12 follows the held yaw rate, which changes by <= |yaw_ddot| dt = 1.2e-3 rad/s per
  // period; a 2 pi error in e would instead drive eq12 into the clamp (~25 rad/s). 2x margin.
  EXPECT_LT(max_rate_jump, 2.0 * ref.MaxA()(5) * dt);
}

// A measurement far outside the funnel (e.g. a navigation jump) saturates eq12 at the clamp
// and is counted: one count per axis per eq12 evaluation (4 RK4 stages + the output).
TEST(PrescribedPerformanceEstimatorTest, ClampFiresAndIsCountedOnAJump) {
  const PrescribedPerformanceConfig cfg;
  PrescribedPerformanceEstimator ppe(cfg);
  ppe.Reset(Vector6d::Zero(), 0.0);
  for (int k = 0; k < 200; ++k) ppe.Step(Vector6d::Zero(), Vector6d::Zero(), 0.1);
  ASSERT_EQ(ppe.clamp_count(), 0);
  Vector6d jump = Vector6d::Zero();
  jump(0) = 2.0;  // m, >> rho(20 s) = 0.03 m
  // dt = max_substep: one RK4 sub-step. eq12 moves xhat by at most 25.7 m/s * 0.02 s =
  // 0.51 m, so every stage and the output still see e > 1.4 m > rho: exactly 5 clamps.
  const PrescribedPerformanceOutput out = ppe.Step(jump, Vector6d::Zero(), 0.02);
  EXPECT_EQ(ppe.clamp_count(), 5);
  EXPECT_TRUE(out.clamped[0]);
  for (int j = 1; j < 6; ++j) EXPECT_FALSE(out.clamped[static_cast<std::size_t>(j)]);
  EXPECT_GT(out.ratio(0), 40.0);  // reported unclamped
  const double limit = cfg.k(0) * std::log((1.0 + cfg.ratio_limit) / (1.0 - cfg.ratio_limit));
  EXPECT_NEAR(out.xhat_dot(0), limit, 1e-9 * limit);
  EXPECT_NEAR(limit, 25.7, 0.05);
  ppe.ResetClampCount();
  EXPECT_EQ(ppe.clamp_count(), 0);
}

TEST(PrescribedPerformanceEstimatorTest, RejectsBadParametersNamingThem) {
  struct Case {
    std::function<void(PrescribedPerformanceConfig*)> mutate;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](auto* c) { c->rho_0(2) = 0.03; }, "rho_0(2)"},
      {[](auto* c) { c->rho_inf(4) = 0.0; }, "rho_inf(4)"},
      {[](auto* c) { c->rho_inf(0) = -1.0; }, "rho_inf(0)"},
      {[](auto* c) { c->k(5) = 0.0; }, "k(5)"},
      {[](auto* c) { c->k(1) = std::nan(""); }, "k(1)"},
      {[](auto* c) { c->lambda = -1.0; }, "lambda"},
      {[](auto* c) { c->max_substep = 0.0; }, "max_substep"},
      {[](auto* c) { c->ratio_limit = 1.0; }, "ratio_limit"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    PrescribedPerformanceConfig c;
    cases[i].mutate(&c);
    const std::string msg = ThrownMessage([&] { PrescribedPerformanceEstimator p(c); });
    EXPECT_NE(msg.find("invalid_argument: PrescribedPerformanceConfig." + cases[i].expected),
              std::string::npos)
        << "case " << i << ": " << msg;
  }
  PrescribedPerformanceEstimator ppe{PrescribedPerformanceConfig{}};
  const std::string msg =
      ThrownMessage([&] { ppe.Step(Vector6d::Zero(), Vector6d::Zero(), 0.1); });
  EXPECT_NE(msg.find("logic_error"), std::string::npos) << msg;
  ppe.Reset(Vector6d::Zero(), 0.0);
  EXPECT_THROW(ppe.Step(Vector6d::Zero(), Vector6d::Zero(), 0.0), std::invalid_argument);
  EXPECT_THROW(ppe.Step(Vector6d::Constant(std::nan("")), Vector6d::Zero(), 0.1),
               std::invalid_argument);
}

TEST(PrescribedPerformanceEstimatorTest, ResetStartsAtZeroError) {
  PrescribedPerformanceEstimator ppe{PrescribedPerformanceConfig{}};
  Vector6d x0;
  x0 << 1, 2, 3, 0.1, 0.2, 3.5;  // yaw given unwrapped: stored wrapped
  ppe.Reset(x0, 7.0);
  EXPECT_EQ(ppe.time(), 7.0);
  EXPECT_NEAR(ppe.xhat()(5), 3.5 - 2.0 * kPi, 1e-15);
  const PrescribedPerformanceOutput out = ppe.Evaluate(x0, Vector6d::Zero());
  EXPECT_TRUE(CompareMatrices(out.e, Vector6d::Zero(), 1e-15));
  EXPECT_TRUE(CompareMatrices(out.xhat_dot, Vector6d::Zero(), 1e-15));
  // Sub-steps: dt = 0.1 with max_substep 0.02 is split into 5 RK4 sub-steps; the state only
  // moves by the integral, the time by dt.
  ppe.Step(x0, Vector6d::Zero(), 0.1);
  EXPECT_NEAR(ppe.time(), 7.1, 1e-12);
  EXPECT_TRUE(CompareMatrices(ppe.xhat(), out.xhat, 1e-15));
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms
