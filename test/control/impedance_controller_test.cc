// Closed-loop tests of the adaptive impedance law (paper eq32-eq38, eq10a-eq10c) and of its
// gain checks. The loop is closed in the test: a single rigid body stands for "robot i plus its
// share of the object", sampled at the paper's 0.1 s with the command held between samples
// (zero-order hold) and integrated with RK4 at 1 ms. No Bullet, no LCM.
#include "uvms/ctrl/impedance_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "uvms/common/constants.h"
#include "uvms/common/grasp.h"
#include "uvms/config/config.h"
#include "uvms/ctrl/controller_config.h"

namespace uvms {
namespace ctrl {
namespace {

using test::CompareMatrices;
using ::uvms::math::kPi;
constexpr double kControlPeriod = 0.1;  // paper Sec. IV [s]
constexpr double kPlantStep = 1e-3;     // RK4 step of the simulated body [s]

// The gains the controllers run with: the paper scenario's controller section
// (config/params/controller_defaults.yaml), as loaded for a follower.
ImpedanceGains ConfiguredGains() {
  const auto root = config::Node::LoadFile(std::string(UVMS_SOURCE_DIR) +
                                           "/config/scenarios/paper_4uvms.yaml");
  // The leader's gains: the full regressor of eq10a (a follower's drag entries are held at 0
  // by controller.estimator.drag_compensation: false, departure 7).
  return LoadControllerConfig(root, "UVMS0").impedance;
}

// The true body: robot i plus its share of the object, in object coordinates. Its dynamics are
// taken from the controller's own model class (Property 2 and Assumption 1 of the paper): with
// the regressors of impedance_controller.h evaluated at the TRUE motion,
//   Omega_i(l_i, w_O, v_O, vdot_O) theta + Delta_i(l_i) theta_d = J_iO^T (u + lambda),
// i.e. M_i vdot_O + C_i v_O + D_i v_O + g_i + d_i = J_iO^T u (eq. UVMS_object_fram) with
// lambda = 0. Omega_i is affine in vdot_O, so M_i and the rest are read off it exactly. For
// the regressor of impedance_controller.cc, M_i = J^T M_E J and C_i = J^T M_E Jdot (M_E
// diagonal at E), so Mdot_i - 2 C_i is skew (Property 1): the loop meets the theorem's
// assumptions, and what the test measures is the law and its 10 Hz discretisation (held
// command, Euler update of eq10b/eq10c). Entries of theta0 that are 0 stay 0 in the truth.
struct TrueBody {
  Vector10 theta;   // true theta_i
  Vector6 theta_d;  // true theta_d,i (a constant wrench at E: current, net weight)
};

// theta0 of the config, 40% wrong: entries alternately 1.4 and 0.6 times the configured
// initial estimate; the disturbance 1.4 times theta_d0 plus a steady current at E.
TrueBody WrongByFortyPercent(const ImpedanceGains& g) {
  TrueBody b;
  for (int j = 0; j < kNumTheta; ++j) b.theta(j) = g.theta0(j) * (j % 2 == 0 ? 1.4 : 0.6);
  Vector6 current;
  current << 15.0, -10.0, 8.0, 2.0, -3.0, 1.0;  // [N; N m]
  b.theta_d = 1.4 * g.theta_d0 + current;
  return b;
}

// State: object CoM position p_O (W), attitude q, and v_O = [pdot_O; w_O] in W.
struct BodyState {
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Vector6 v_O = Vector6::Zero();
};

struct BodyRate {
  Eigen::Vector3d pdot;
  Eigen::Vector4d qdot;  // (w, x, y, z) coefficient rates
  Vector6 vdot;
};

// Grasp point relative to the object CoM, in O (a corner of the paper scenario's object).
const Eigen::Vector3d kGraspO(0.6, -0.6, 0.0);

// M_i = J^T M_E J at the state s: Omega_i is affine in vdot_O, and with v_O = 0 the only term
// left is the inertia one, so column j is Omega_i(l, w, 0, e_j) theta.
Matrix6 InertiaAt(const TrueBody& body, const BodyState& s) {
  const Eigen::Vector3d l_W = s.q.toRotationMatrix() * kGraspO;
  Matrix6 M;
  for (int j = 0; j < 6; ++j) {
    M.col(j) = ImpedanceController::Regressor(l_W, s.v_O.tail<3>(), Vector6::Zero(),
                                              Vector6::Unit(j)) *
               body.theta;
  }
  return M;
}

// The state derivative under the held wrench u at the end effector. `M` is M_i at the start of
// the 1 ms RK4 step (it depends on the state only through l_i = R l_O, which turns by < 1e-4
// rad in 1 ms); the rest of the dynamics is evaluated at every RK4 stage.
BodyRate Rate(const TrueBody& body, const Matrix6& M, const BodyState& s, const Vector6& u) {
  BodyRate r;
  r.pdot = s.v_O.head<3>();
  // World-frame angular velocity: qdot = 1/2 [0; w] (x) q.
  const Eigen::Quaterniond w(0.0, s.v_O(3), s.v_O(4), s.v_O(5));
  const Eigen::Quaterniond qd = w * s.q;
  r.qdot << 0.5 * qd.w(), 0.5 * qd.x(), 0.5 * qd.y(), 0.5 * qd.z();
  const Eigen::Vector3d l_W = s.q.toRotationMatrix() * kGraspO;
  // C_i v + D_i v + g_i + d_i: Omega_i at vdot_O = 0, plus Delta_i theta_d.
  const Vector6 bias =
      ImpedanceController::Regressor(l_W, s.v_O.tail<3>(), s.v_O, Vector6::Zero()) *
          body.theta +
      ImpedanceController::DisturbanceRegressor(l_W) * body.theta_d;
  const Vector6 generalized_force = math::GraspJacobian(l_W).transpose() * u;  // J_iO^T u
  r.vdot = M.ldlt().solve(generalized_force - bias);
  return r;
}

BodyState Advance(const BodyState& s, const BodyRate& r, double h) {
  BodyState n;
  n.p_O = s.p_O + h * r.pdot;
  n.q = Eigen::Quaterniond(s.q.w() + h * r.qdot(0), s.q.x() + h * r.qdot(1),
                           s.q.y() + h * r.qdot(2), s.q.z() + h * r.qdot(3));
  n.v_O = s.v_O + h * r.vdot;
  return n;
}

// Holds u over one control period; classic RK4 at kPlantStep.
BodyState HoldAndIntegrate(const TrueBody& body, BodyState s, const Vector6& u) {
  const int n = static_cast<int>(std::lround(kControlPeriod / kPlantStep));
  for (int i = 0; i < n; ++i) {
    const double h = kPlantStep;
    const Matrix6 M = InertiaAt(body, s);
    const BodyRate k1 = Rate(body, M, s, u);
    const BodyRate k2 = Rate(body, M, Advance(s, k1, 0.5 * h), u);
    const BodyRate k3 = Rate(body, M, Advance(s, k2, 0.5 * h), u);
    const BodyRate k4 = Rate(body, M, Advance(s, k3, h), u);
    BodyRate k;
    k.pdot = (k1.pdot + 2.0 * k2.pdot + 2.0 * k3.pdot + k4.pdot) / 6.0;
    k.qdot = (k1.qdot + 2.0 * k2.qdot + 2.0 * k3.qdot + k4.qdot) / 6.0;
    k.vdot = (k1.vdot + 2.0 * k2.vdot + 2.0 * k3.vdot + k4.vdot) / 6.0;
    s = Advance(s, k, h);
    s.q.normalize();
  }
  return s;
}

// Desired object motion: a smooth sinusoid in every position axis and a rotation about a
// fixed world axis, R_d = AngleAxis(alpha(t), a), so w_d = alphadot a and wdot_d = alphaddot a.
struct Desired {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  Vector6 v, vdot;
};

Desired DesiredAt(double t) {
  const Eigen::Vector3d center(2.0, -1.0, 10.0);
  const Eigen::Vector3d amp(1.0, 0.6, 0.3);                      // [m]
  const Eigen::Vector3d om(2 * kPi / 40, 2 * kPi / 25, 2 * kPi / 30);  // [rad/s]
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 3.0).normalized();
  const double a_amp = 0.2, a_om = 2 * kPi / 35;  // [rad], [rad/s]
  Desired d;
  for (int j = 0; j < 3; ++j) {
    d.p(j) = center(j) + amp(j) * std::sin(om(j) * t);
    d.v(j) = amp(j) * om(j) * std::cos(om(j) * t);
    d.vdot(j) = -amp(j) * om(j) * om(j) * std::sin(om(j) * t);
  }
  const double alpha = a_amp * std::sin(a_om * t);
  d.R = Eigen::AngleAxisd(alpha, axis).toRotationMatrix();
  d.v.tail<3>() = a_amp * a_om * std::cos(a_om * t) * axis;
  d.vdot.tail<3>() = -a_amp * a_om * a_om * std::sin(a_om * t) * axis;
  return d;
}

struct RunResult {
  double z_initial = 0.0;          // |z| at the first sample
  double z_max_late = 0.0;         // max |z| over the last 100 s
  double z_rms_late = 0.0;         // rms |z| over the last 100 s
  double z_rms_middle = 0.0;       // rms |z| over the 100 s before
  double pos_err_max_late = 0.0;   // max |p_O - p_d| over the last 100 s [m]
  double rot_err_max_late = 0.0;   // max |orientation error| over the last 100 s [-]
  bool estimates_in_bounds = true; // theta_hat, theta_d_hat finite and inside the boxes
  std::string first_violation;
  Vector10 theta_hat;
  Vector6 theta_d_hat;
};

// Runs the closed loop for `duration` seconds (>= 200 s) from a pose error of (0.3, -0.2, 0.1)
// m and 0.1 rad about z, at rest. lambda = 0 (a free robot), M_Oi = 0, n_Oi = 0,
// lambda_ei = 0: all dynamics are left to the adaptive terms.
RunResult RunClosedLoop(const ImpedanceGains& gains, const TrueBody& body, double duration) {
  ImpedanceController ctrl(gains);
  const Desired d0 = DesiredAt(0.0);
  BodyState s;
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) * d0.R);
  s.p_O = d0.p + Eigen::Vector3d(0.3, -0.2, 0.1);

  RunResult r;
  const int steps = static_cast<int>(std::lround(duration / kControlPeriod));
  const int window = static_cast<int>(std::lround(100.0 / kControlPeriod));
  double sum_late = 0.0, sum_middle = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * kControlPeriod;
    const Desired d = DesiredAt(t);
    const Eigen::Matrix3d R = s.q.toRotationMatrix();
    ImpedanceInputs in;
    in.p_O = s.p_O;
    in.R_WO = R;
    in.v_O = s.v_O;
    in.p_d = d.p;
    in.R_d = d.R;
    in.v_d = d.v;
    in.vdot_d = d.vdot;
    in.lambda.setZero();
    in.p_OE_W = R * kGraspO;
    in.M_Oi.setZero();
    in.n_Oi.setZero();
    in.lambda_ei.setZero();
    const ImpedanceOutputs out = ctrl.Step(in, kControlPeriod);
    const double zn = out.z.norm();
    if (k == 0) r.z_initial = zn;
    if (k >= steps - window) {
      sum_late += zn * zn;
      r.z_max_late = std::max(r.z_max_late, zn);
      r.pos_err_max_late = std::max(r.pos_err_max_late, out.pose_error.head<3>().norm());
      r.rot_err_max_late = std::max(r.rot_err_max_late, out.pose_error.tail<3>().norm());
    } else if (k >= steps - 2 * window) {
      sum_middle += zn * zn;
    }
    const Vector10& th = ctrl.theta_hat();
    const Vector6& thd = ctrl.theta_d_hat();
    for (int i = 0; i < kNumTheta && r.estimates_in_bounds; ++i) {
      if (!std::isfinite(th(i)) || th(i) < gains.theta_min(i) || th(i) > gains.theta_max(i)) {
        r.estimates_in_bounds = false;
        r.first_violation = "theta_hat(" + std::to_string(i) + ") = " + std::to_string(th(i)) +
                            " at t = " + std::to_string(t);
      }
    }
    for (int i = 0; i < kNumThetaD && r.estimates_in_bounds; ++i) {
      if (!std::isfinite(thd(i)) || thd(i) < gains.theta_d_min(i) ||
          thd(i) > gains.theta_d_max(i)) {
        r.estimates_in_bounds = false;
        r.first_violation = "theta_d_hat(" + std::to_string(i) + ") = " +
                            std::to_string(thd(i)) + " at t = " + std::to_string(t);
      }
    }
    s = HoldAndIntegrate(body, s, out.u);
  }
  r.z_rms_late = std::sqrt(sum_late / window);
  r.z_rms_middle = std::sqrt(sum_middle / window);
  r.theta_hat = ctrl.theta_hat();
  r.theta_d_hat = ctrl.theta_d_hat();
  return r;
}

void PrintRun(const char* name, const RunResult& r) {
  std::printf("%s: |z(0)| = %.4f; last 100 s: max |z| = %.2e, rms %.2e (previous 100 s: rms "
              "%.2e), max |e_p| = %.2e m, max |e_R| = %.2e\n",
              name, r.z_initial, r.z_max_late, r.z_rms_late, r.z_rms_middle, r.pos_err_max_late,
              r.rot_err_max_late);
}

// The 10 Hz floor. With exact parameters the only error left is the sampling: the law computes
// the wrench for the sample instant and holds it for T_s = 0.1 s, while the wrench the
// trajectory needs drifts at about d/dt (M a + D v) ~ M A w^3 + D A w^2 ~ 45 kg * 1 m *
// (2 pi/40 s)^3 + 46 N s/m * 1 m * (2 pi/40 s)^2 ~ 1.3 N/s, so it lags by ~1.3 N/s * T_s/2
// ~ 0.07 N; divided by K (120 N s/m at E) that is ~6e-4 m/s in z. The held position loop
// adds to it through z = v~ + F e~: measured floors 3e-4 (F = 1 1/s), 1.8e-3 (F = 3, the
// configured translational F) and 4.2e-3 (F = 5). Bound: 3e-3.
constexpr double kSamplingFloor = 3e-3;

// With the configured (paper) adaptation gains Gamma = Gamma_d = 10 the estimates of masses and
// drag learn slowly: their regressor columns are a ~ 0.03 m/s^2 and v ~ 0.2 m/s, so
// theta~ decays at about Gamma |v|^2 / (K + D) ~ 10 * 0.04 / 100 ~ 4e-3 1/s, a time
// constant of minutes. After 300 s mass errors of ~10 kg (x 0.03 m/s^2) and drag errors of
// ~6-13 N s/m (x 0.16 m/s) remain, ~1.3 N, i.e. |z| ~ 1.3 N / (K + D ~ 100 N s/m) ~ 0.013
// (measured: 0.0135). Bound: 0.03, 13 times below |z(0)| and far below what the law leaves
// without adaptation (0.8, measured).
constexpr double kAdaptedBound = 0.03;

TEST(ImpedanceControllerTest, ExactParametersLeaveOnlyTheSamplingFloor) {
  ImpedanceGains gains = ConfiguredGains();
  const TrueBody body = WrongByFortyPercent(gains);
  gains.theta0 = body.theta;
  gains.theta_d0 = body.theta_d;
  const RunResult r = RunClosedLoop(gains, body, 300.0);
  PrintRun("exact parameters", r);
  EXPECT_GT(r.z_initial, 0.3);
  EXPECT_LT(r.z_max_late, kSamplingFloor);
  EXPECT_TRUE(r.estimates_in_bounds) << r.first_violation;
}

TEST(ImpedanceControllerTest, AdaptiveLawDrivesZToZeroFromWrongParametersWithBoundedEstimates) {
  const ImpedanceGains gains = ConfiguredGains();
  const TrueBody body = WrongByFortyPercent(gains);
  const RunResult r = RunClosedLoop(gains, body, 300.0);
  PrintRun("configured gains, 300 s", r);
  EXPECT_GT(r.z_initial, 0.3);  // the run starts far from z = 0
  EXPECT_LT(r.z_max_late, kAdaptedBound) << "|z| did not decay";
  // lambda^d = 0 here gives f = 0, z = v~ + F e~ with the configured F >= 1 1/s on every axis:
  // the pose error is bounded by the same residual.
  EXPECT_LT(r.pos_err_max_late, kAdaptedBound);
  EXPECT_LT(r.rot_err_max_late, kAdaptedBound);
  EXPECT_TRUE(r.estimates_in_bounds) << r.first_violation;

  // z -> 0, not merely bounded: 600 s more and the residual is smaller still (measured: rms
  // 0.75 times the 300 s value; the sampling floor is an order of magnitude lower).
  const RunResult longer = RunClosedLoop(gains, body, 900.0);
  PrintRun("configured gains, 900 s", longer);
  EXPECT_LT(longer.z_rms_late, 0.9 * r.z_rms_late);
  EXPECT_TRUE(longer.estimates_in_bounds) << longer.first_violation;
}

TEST(ImpedanceControllerTest, WithoutAdaptationTheSameLoopKeepsALargeResidual) {
  // The control for the test above: the same loop with the adaptation switched off
  // (Gamma, Gamma_d ~ 0) is a plain damper on the wrong model and holds |z| near
  // |model error + current| / (K + D): nothing integrates the current.
  ImpedanceGains gains = ConfiguredGains();
  const TrueBody body = WrongByFortyPercent(gains);
  gains.Gamma = Vector10::Constant(1e-12);
  gains.Gamma_d = Vector6::Constant(1e-12);
  const RunResult r = RunClosedLoop(gains, body, 300.0);
  PrintRun("no adaptation", r);
  EXPECT_GT(r.z_max_late, 5.0 * kAdaptedBound);
}

TEST(ImpedanceControllerTest, EstimatesStayInsideTheProjectionBoxUnderAPersistentPush) {
  // A current beyond what theta_d may represent (theta_d_max + 40 N along x): the estimate
  // saturates on its bound instead of running away, and everything stays finite.
  const ImpedanceGains gains = ConfiguredGains();
  TrueBody body = WrongByFortyPercent(gains);
  body.theta_d(0) = gains.theta_d_max(0) + 40.0;
  const RunResult r = RunClosedLoop(gains, body, 300.0);
  PrintRun("push beyond theta_d_max", r);
  EXPECT_TRUE(r.estimates_in_bounds) << r.first_violation;
  EXPECT_DOUBLE_EQ(r.theta_d_hat(0), gains.theta_d_max(0));
  EXPECT_TRUE(std::isfinite(r.z_max_late));
}

TEST(ImpedanceControllerTest, WhileTheActuatorsSaturateEstimatesOnlyStepBackTowardsTheirStart) {
  // Anti-windup (docs/CONTROL.md, departure 9). A body displaced by 0.1 m along x with the
  // desired pose at rest: z has a constant x part, and eq10c moves theta_d(0) every step.
  const ImpedanceGains gains = ConfiguredGains();
  ImpedanceInputs in;
  in.p_O = Eigen::Vector3d(0.1, 0.0, 0.0);
  in.p_OE_W = Eigen::Vector3d(0.6, 0.6, 0.0);
  in.M_Oi = Matrix6::Identity() * 5.0;
  const double dt = 0.1;
  ImpedanceController free_run(gains);
  for (int k = 0; k < 20; ++k) free_run.Step(in, dt);
  const Vector6 moved = free_run.theta_d_hat() - gains.theta_d0;
  ASSERT_GT(moved.cwiseAbs().maxCoeff(), 1e-3);  // free: the estimate moves away from theta_d0
  // Saturated from the start: the same steps all lead away from theta_d0, so none is taken.
  in.actuators_free = false;
  ImpedanceController held(gains);
  for (int k = 0; k < 20; ++k) held.Step(in, dt);
  EXPECT_TRUE(CompareMatrices(held.theta_d_hat(), gains.theta_d0.cwiseMax(gains.theta_d_min)
                                                     .cwiseMin(gains.theta_d_max), 0.0));
  EXPECT_TRUE(CompareMatrices(held.theta_hat(), gains.theta0.cwiseMax(gains.theta_min)
                                                   .cwiseMin(gains.theta_max), 0.0));
  // Wound up, then saturated with the error reversed: the steps lead back and are taken, and
  // every component ends no further from theta_d0 than where it started.
  in.actuators_free = true;
  ImpedanceController back(gains);
  for (int k = 0; k < 20; ++k) back.Step(in, dt);
  const Vector6 wound = back.theta_d_hat() - gains.theta_d0;
  in.p_O = -in.p_O;
  in.actuators_free = false;
  for (int k = 0; k < 5; ++k) back.Step(in, dt);
  const Vector6 after = back.theta_d_hat() - gains.theta_d0;
  EXPECT_LT(after.cwiseAbs().maxCoeff(), wound.cwiseAbs().maxCoeff());
  for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(after(j)), std::abs(wound(j)) + 1e-15) << j;
}

TEST(ImpedanceControllerTest, FAndYSolveTheFactorisation) {
  // A case with distinct roots: M_d = 1, D_d = 5, K_d = 6 -> K_g = 5, K_p = 6: F = 3, Y = 2.
  ImpedanceGains g;
  g.M_d = Vector6::Ones();
  g.D_d = Vector6::Constant(5.0);
  g.K_d = Vector6::Constant(6.0);
  const ImpedanceController c(g);
  EXPECT_TRUE(CompareMatrices(c.F(), Vector6::Constant(3.0), 1e-12));
  EXPECT_TRUE(CompareMatrices(c.Y(), Vector6::Constant(2.0), 1e-12));
  // The other root as F on the rotational axes: F = 2, Y = 3 there, the same factorisation.
  g.F_smaller_root = {false, false, false, true, true, true};
  const ImpedanceController cs(g);
  EXPECT_TRUE(CompareMatrices(cs.F(), (Vector6() << 3, 3, 3, 2, 2, 2).finished(), 1e-12));
  EXPECT_TRUE(CompareMatrices(cs.Y(), (Vector6() << 2, 2, 2, 3, 3, 3).finished(), 1e-12));

  // The configured gains, per axis: F + Y = K_g = D_d/M_d and F Y = K_p = K_d/M_d.
  const ImpedanceGains cfg = ConfiguredGains();
  const ImpedanceController cc(cfg);
  const Vector6 Kg = cfg.D_d.cwiseQuotient(cfg.M_d), Kp = cfg.K_d.cwiseQuotient(cfg.M_d);
  EXPECT_TRUE(CompareMatrices(cc.F() + cc.Y(), Kg, 1e-9));
  EXPECT_TRUE(CompareMatrices(cc.F().cwiseProduct(cc.Y()), Kp, 1e-9));
  EXPECT_GT(cc.F().minCoeff(), 0.0);
  EXPECT_GT(cc.Y().minCoeff(), 0.0);
}

std::string ConstructionError(const ImpedanceGains& g) {
  try {
    ImpedanceController c(g);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no throw";
}

TEST(ImpedanceControllerTest, RefusesTheUnfactorisablePaperGainsNamingTheAxis) {
  // The paper's Table I: M_d = D_d = K_d = I gives s^2 - s + 1, no real F, Y.
  ImpedanceGains g;
  g.M_d = g.D_d = g.K_d = Vector6::Ones();
  const std::string all = ConstructionError(g);
  EXPECT_NE(all.find("axis 0"), std::string::npos) << all;
  EXPECT_NE(all.find("K_g^2"), std::string::npos) << all;

  // Only axis 4 (pitch) under-damped: the message names axis 4.
  ImpedanceGains h;
  h.M_d = Vector6::Ones();
  h.K_d = Vector6::Ones();
  h.D_d = Vector6::Constant(2.0);  // critically damped: accepted
  h.D_d(4) = 1.0;
  const std::string one = ConstructionError(h);
  EXPECT_NE(one.find("axis 4"), std::string::npos) << one;

  h.D_d(4) = 2.0;
  EXPECT_EQ(ConstructionError(h), "no throw");
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms
