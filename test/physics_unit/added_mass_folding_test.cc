// The added-mass trap (docs/MODEL.md section 3): folding M_A into a scalar-mass rigid body plus
// FoldedHydroWrench reproduces Fossen's model, and is stable with a lagged acceleration, while
// "-M_A * lagged acceleration" on the rigid mass diverges.

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "uvms/plant/current_model.h"
#include "uvms/plant/hydrodynamics.h"

namespace uvms::plant {
namespace {

using uvms::test::CompareMatrices;

HydroParams BlueRov2() {
  HydroParams p;
  p.mass = 13.5;
  p.volume = 0.0134;
  p.r_BB_B = Eigen::Vector3d(0.0, 0.0, -0.01);
  p.added_mass_diag << 6.357, 7.121, 18.686, 0.186, 0.135, 0.222;
  p.linear_damping << 13.7, 0.0, 33.0, 0.0, 0.8, 0.0;
  p.quadratic_damping << 141.0, 217.0, 190.0, 1.19, 0.47, 1.50;
  p.inertia_diag_G = Eigen::Vector3d(0.26, 0.23, 0.37);
  return p;
}

Vector6 Six(double a, double b, double c, double d, double e, double f) {
  Vector6 v;
  v << a, b, c, d, e, f;
  return v;
}

Eigen::Matrix3d RotationRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// What a rigid-body engine with scalar mass m_s and diagonal inertia I_s adds, beyond the true
// rigid body (m, I), as an applied wrench: -(m_s - m)(vdot + w x v), -(A22 wdot + w x A22 w).
Vector6 EngineFoldedInertiaWrench(const HydroParams& p, const AddedMassFolding& f,
                                  const Vector6& nu, const Vector6& nudot) {
  const Eigen::Vector3d v = nu.head<3>(), w = nu.tail<3>();
  const Eigen::Vector3d a22 = p.added_mass_diag.tail<3>();
  Vector6 out;
  out.head<3>() = -(f.mass_sim - p.mass) * (nudot.head<3>() + w.cross(v));
  out.tail<3>() = -(a22.cwiseProduct(nudot.tail<3>()) + w.cross(a22.cwiseProduct(w)));
  return out;
}

TEST(FoldAddedMass, BlueRov2Values) {
  const AddedMassFolding f = FoldAddedMass(BlueRov2());
  EXPECT_NEAR(f.mass_sim, 13.5 + 18.686, 1e-12);
  EXPECT_TRUE(CompareMatrices(f.inertia_sim_G, Eigen::Vector3d(0.446, 0.365, 0.592), 1e-12));
  EXPECT_TRUE(
      CompareMatrices(f.residual_added_mass_B, Eigen::Vector3d(-12.329, -11.565, 0.0), 1e-12));
}

TEST(FoldAddedMass, RejectsOriginAwayFromCentreOfGravity) {
  HydroParams p = BlueRov2();
  p.r_BG_B = Eigen::Vector3d(0.0, 0.0, 0.02);
  EXPECT_THROW(FoldAddedMass(p), std::invalid_argument);
}

// (engine's folded inertia) + FoldedHydroWrench == Fossen's -M_A nu_dot + TotalHydroWrench, for
// any state and acceleration, when the acceleration given to FoldedHydroWrench is exact.
TEST(FoldedHydroWrench, EngineInertiaPlusResidualEqualsFossen) {
  const HydroParams p = BlueRov2();
  const HydroEnvironment env;
  const AddedMassFolding f = FoldAddedMass(p);
  const Matrix6 m_a = AddedMassMatrix(p);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    BodyState body;
    body.R_WB = RotationRpy(u(rng), u(rng), 3.0 * u(rng));
    body.nu = Six(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
    CurrentState c;
    c.v_WC_W = 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    c.a_WC_W = 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Vector6 nudot = Six(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
    // Inertial acceleration of Bo in B: vdot + w x v.
    const Eigen::Vector3d a_WB_B = nudot.head<3>() + body.nu.tail<3>().cross(body.nu.head<3>());
    const Vector6 fossen = TotalHydroWrench(p, env, body, c) - m_a * nudot;
    const Vector6 folded = FoldedHydroWrench(p, env, f, body, c, a_WB_B) +
                           EngineFoldedInertiaWrench(p, f, body.nu, nudot);
    EXPECT_TRUE(CompareMatrices(folded, fossen, 1e-12)) << "trial " << trial;
  }
}

// The discrete loop of a lagged residual: a body held at zero velocity under a constant force.
TEST(FoldedHydroWrench, LaggedResidualLoopConvergesAndNaiveLoopDiverges) {
  const HydroParams p = BlueRov2();
  const HydroEnvironment env;
  const AddedMassFolding f = FoldAddedMass(p);
  const BodyState body;  // at rest, zero attitude
  const CurrentState still;
  const Eigen::Vector3d force(10.0, -5.0, 8.0);  // thrust [N]
  const Eigen::Vector3d restoring = RestoringWrench(p, env, body.R_WB).head<3>();
  const Eigen::Vector3d a11 = p.added_mass_diag.head<3>();
  const Eigen::Vector3d expected =
      (force + restoring).cwiseQuotient(Eigen::Vector3d::Constant(p.mass) + a11);
  const Eigen::Vector3d eigenvalue =
      (Eigen::Vector3d::Constant(a11.maxCoeff()) - a11) / f.mass_sim;  // (A_max - A_i)/(m + A_max)

  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_error = a - expected;
  for (int k = 0; k < 60; ++k) {
    const Vector6 w = FoldedHydroWrench(p, env, f, body, still, a);
    a = (force + w.head<3>()) / f.mass_sim;
    const Eigen::Vector3d error = a - expected;
    if (k < 5) {
      for (int i = 0; i < 2; ++i) {  // surge, sway: error shrinks by the eigenvalue
        EXPECT_NEAR(error[i] / previous_error[i], eigenvalue[i], 1e-9);
      }
    }
    previous_error = error;
  }
  EXPECT_TRUE(CompareMatrices(a, expected, 1e-12));
  EXPECT_NEAR(a[2], expected[2], 1e-15);  // heave folds exactly: no lag at all

  // Naive: rigid mass m, -M_A a_{k-1} applied as a force. Heave eigenvalue -18.686/13.5.
  a.setZero();
  for (int k = 0; k < 60; ++k) {
    a = (force + restoring - a11.cwiseProduct(a)) / p.mass;
  }
  EXPECT_GT(std::abs(a[2] - expected[2]), 1e6);
}

// Free 6-DoF motion under thrust in the paper's current, integrated two ways:
//  reference: RK4 of (M_RB + M_A) nu_dot + C_RB(nu) nu = TotalHydroWrench + tau (exact M_A);
//  engine-like: semi-implicit Euler of a scalar-mass body (world-frame translation, Euler's
//  equations for rotation, as Bullet does) with the folded inertia, FoldedHydroWrench and the
//  previous step's acceleration.
class FreeMotion : public ::testing::Test {
 protected:
  struct State {
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
    Vector6 nu = Vector6::Zero();
  };

  static Vector6 Tau() { return Six(20.0, 10.0, -5.0, 0.5, 0.3, 1.0); }

  CurrentState CurrentAt(double t) const {
    CurrentState c;
    c.v_WC_W = current_.VelocityW(t);
    c.a_WC_W = current_.AccelerationW(t);
    return c;
  }

  // Derivative of (p_W, q coefficients, nu) for the reference model.
  void Derivative(double t, const State& s, Eigen::Vector3d* pdot, Eigen::Vector4d* qdot,
                  Vector6* nudot) const {
    BodyState body;
    body.R_WB = s.q_WB.normalized().toRotationMatrix();
    body.nu = s.nu;
    const Eigen::Vector3d v = s.nu.head<3>(), w = s.nu.tail<3>();
    Vector6 c_rb;
    c_rb.head<3>() = p_.mass * w.cross(v);
    c_rb.tail<3>() = w.cross(p_.inertia_diag_G.cwiseProduct(w));
    Vector6 m_diag;
    m_diag << Eigen::Vector3d::Constant(p_.mass), p_.inertia_diag_G;
    m_diag += p_.added_mass_diag;
    *nudot = (TotalHydroWrench(p_, env_, body, CurrentAt(t)) + Tau() - c_rb).cwiseQuotient(m_diag);
    *pdot = body.R_WB * v;
    const Eigen::Quaterniond wq(0.0, w.x(), w.y(), w.z());
    *qdot = 0.5 * (s.q_WB * wq).coeffs();
  }

  State Rk4(double t, const State& s, double dt) const {
    const auto add = [](const State& a, double h, const Eigen::Vector3d& dp,
                        const Eigen::Vector4d& dq, const Vector6& dn) {
      State out;
      out.p_W = a.p_W + h * dp;
      out.q_WB.coeffs() = a.q_WB.coeffs() + h * dq;
      out.nu = a.nu + h * dn;
      return out;
    };
    Eigen::Vector3d p1, p2, p3, p4;
    Eigen::Vector4d q1, q2, q3, q4;
    Vector6 n1, n2, n3, n4;
    Derivative(t, s, &p1, &q1, &n1);
    Derivative(t + dt / 2, add(s, dt / 2, p1, q1, n1), &p2, &q2, &n2);
    Derivative(t + dt / 2, add(s, dt / 2, p2, q2, n2), &p3, &q3, &n3);
    Derivative(t + dt, add(s, dt, p3, q3, n3), &p4, &q4, &n4);
    State out = add(s, dt / 6, p1 + 2 * p2 + 2 * p3 + p4, q1 + 2 * q2 + 2 * q3 + q4,
                    n1 + 2 * n2 + 2 * n3 + n4);
    out.q_WB.normalize();
    return out;
  }

  // One engine step. `folded` selects the folded inertia + FoldedHydroWrench; otherwise the
  // naive scheme: rigid (m, I) and TotalHydroWrench - M_A * (previous nu_dot).
  void EngineStep(double t, double dt, bool folded, State* s, Eigen::Vector3d* v_W,
                  Eigen::Vector3d* a_W_prev, Eigen::Vector3d* wdot_prev) const {
    const AddedMassFolding f = FoldAddedMass(p_);
    const Eigen::Matrix3d R = s->q_WB.toRotationMatrix();
    BodyState body;
    body.R_WB = R;
    body.nu.head<3>() = R.transpose() * *v_W;
    body.nu.tail<3>() = s->nu.tail<3>();
    const Eigen::Vector3d w = body.nu.tail<3>();
    const Eigen::Vector3d a_B_prev = R.transpose() * *a_W_prev;
    Vector6 wrench;
    double mass = p_.mass;
    Eigen::Vector3d inertia = p_.inertia_diag_G;
    if (folded) {
      wrench = FoldedHydroWrench(p_, env_, f, body, CurrentAt(t), a_B_prev);
      mass = f.mass_sim;
      inertia = f.inertia_sim_G;
    } else {
      Vector6 nudot_prev;
      nudot_prev << a_B_prev - w.cross(body.nu.head<3>()), *wdot_prev;
      wrench = TotalHydroWrench(p_, env_, body, CurrentAt(t)) - AddedMassMatrix(p_) * nudot_prev;
    }
    wrench += Tau();
    const Eigen::Vector3d v_W_new = *v_W + dt * R * wrench.head<3>() / mass;
    const Eigen::Vector3d wdot =
        (wrench.tail<3>() - w.cross(inertia.cwiseProduct(w))).cwiseQuotient(inertia);
    const Eigen::Vector3d w_new = w + dt * wdot;
    *a_W_prev = (v_W_new - *v_W) / dt;
    *wdot_prev = wdot;
    *v_W = v_W_new;
    s->p_W += dt * v_W_new;
    const double angle = w_new.norm() * dt;
    if (angle > 0.0) {
      s->q_WB = s->q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w_new.normalized()));
    }
    s->q_WB.normalize();
    s->nu.head<3>() = s->q_WB.toRotationMatrix().transpose() * v_W_new;
    s->nu.tail<3>() = w_new;
  }

  State Initial() const {
    State s;
    s.q_WB = Eigen::Quaterniond(RotationRpy(0.1, -0.05, 0.3));
    s.nu = Six(0.1, 0.0, 0.05, 0.0, 0.0, 0.2);
    return s;
  }

  HydroParams p_ = BlueRov2();
  HydroEnvironment env_;
  SinusoidalCurrent current_;  // the paper's current
};

TEST_F(FreeMotion, FoldedEngineTracksFossenReference) {
  constexpr double kDt = 1e-3;   // [s], a typical physics sub-step
  constexpr int kSteps = 5000;   // 5 s
  State reference = Initial();
  State engine = Initial();
  Eigen::Vector3d v_W = engine.q_WB.toRotationMatrix() * engine.nu.head<3>();
  // Start the lag from the true initial acceleration (a simulator would start from rest).
  Eigen::Vector3d p_dot;
  Eigen::Vector4d q_dot;
  Vector6 nudot0;
  Derivative(0.0, reference, &p_dot, &q_dot, &nudot0);
  Eigen::Vector3d a_W_prev =
      engine.q_WB.toRotationMatrix() *
      (nudot0.head<3>() + engine.nu.tail<3>().cross(engine.nu.head<3>()));
  Eigen::Vector3d wdot_prev = nudot0.tail<3>();
  double max_difference = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * kDt;
    reference = Rk4(t, reference, kDt);
    EngineStep(t, kDt, /*folded=*/true, &engine, &v_W, &a_W_prev, &wdot_prev);
    max_difference = std::max(max_difference, (engine.nu - reference.nu).cwiseAbs().maxCoeff());
  }
  // The body really moved: ~0.3 m/s surge, ~0.7 rad/s yaw.
  EXPECT_GT(reference.nu.head<3>().norm(), 0.2);
  EXPECT_GT(std::abs(reference.nu[5]), 0.3);
  // First-order (semi-implicit Euler, one-step lag) agreement with the RK4 reference.
  EXPECT_LT(max_difference, 5e-3) << "reference nu = " << reference.nu.transpose()
                                  << "\nengine nu    = " << engine.nu.transpose();
  EXPECT_LT((engine.p_W - reference.p_W).norm(), 5e-3);
}

TEST_F(FreeMotion, NaiveLaggedAddedMassForceDiverges) {
  constexpr double kDt = 1e-3;
  State engine = Initial();
  Eigen::Vector3d v_W = engine.q_WB.toRotationMatrix() * engine.nu.head<3>();
  Eigen::Vector3d a_W_prev = Eigen::Vector3d::Zero();
  Eigen::Vector3d wdot_prev = Eigen::Vector3d::Zero();
  bool diverged = false;
  for (int k = 0; k < 1000 && !diverged; ++k) {
    EngineStep(k * kDt, kDt, /*folded=*/false, &engine, &v_W, &a_W_prev, &wdot_prev);
    diverged = !engine.nu.allFinite() || engine.nu.norm() > 1e3;
  }
  EXPECT_TRUE(diverged) << "the naive scheme was expected to blow up (heave eigenvalue -1.38)";
}

}  // namespace
}  // namespace uvms::plant
