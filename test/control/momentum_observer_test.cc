#include "uvms/ctrl/momentum_observer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/thrown_message.h"
#include "uvms/common/grasp.h"
#include "uvms/common/rotation.h"

namespace uvms {
namespace ctrl {
namespace {

using test::ThrownMessage;

using test::CompareMatrices;

// A small object, heavy in water, with anisotropic inertia and added mass (so a rotating body
// has both gyroscopic and Munk terms).
ObjectNominalModel TestObject() {
  ObjectNominalModel m;
  m.mass_kg = 20.0;
  m.inertia_O_kg_m2 = Eigen::Vector3d(0.4, 0.8, 1.2);
  m.added_mass_O << 5.0, 12.0, 20.0, 0.1, 0.2, 0.3;
  m.linear_damping_O << 10.0, 15.0, 20.0, 0.5, 0.6, 0.7;
  m.quadratic_damping_O << 20.0, 30.0, 40.0, 0.2, 0.3, 0.4;
  m.net_weight_N = 5.0;
  return m;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) { return math::Skew(a); }

// Body-frame Newton-Euler with added mass in Fossen's matrix form (independent of the
// observer's momentum/cross-product form): M_b nudot + (C_RB + C_A) nu + D nu + g_b = tau_b.
struct BodyModel {
  explicit BodyModel(const ObjectNominalModel& p) : p_(p) {
    M_b.setZero();
    M_b.diagonal() << Eigen::Vector3d::Constant(p.mass_kg) + p.added_mass_O.head<3>(),
        p.inertia_O_kg_m2 + p.added_mass_O.tail<3>();
  }
  // C(nu) nu + D(nu) nu + g_b(R).
  Vector6d Bias(const Vector6d& nu, const Eigen::Matrix3d& R_WO) const {
    const Eigen::Vector3d u = nu.head<3>(), w = nu.tail<3>();
    const Eigen::Matrix3d I = p_.inertia_O_kg_m2.asDiagonal();
    const Eigen::Matrix3d A11 = p_.added_mass_O.head<3>().asDiagonal();
    const Eigen::Matrix3d A22 = p_.added_mass_O.tail<3>().asDiagonal();
    Matrix6d C_rb = Matrix6d::Zero(), C_a = Matrix6d::Zero();
    C_rb.topRightCorner<3, 3>() = -p_.mass_kg * Skew(u);
    C_rb.bottomLeftCorner<3, 3>() = -p_.mass_kg * Skew(u);
    C_rb.bottomRightCorner<3, 3>() = -Skew(I * w);
    C_a.topRightCorner<3, 3>() = -Skew(A11 * u);
    C_a.bottomLeftCorner<3, 3>() = -Skew(A11 * u);
    C_a.bottomRightCorner<3, 3>() = -Skew(A22 * w);
    Matrix6d D = Matrix6d::Zero();
    D.diagonal() = p_.linear_damping_O + p_.quadratic_damping_O.cwiseProduct(nu.cwiseAbs());
    Vector6d g = Vector6d::Zero();
    g.head<3>() = R_WO.transpose() * Eigen::Vector3d(0.0, 0.0, -p_.net_weight_N);
    return (C_rb + C_a + D) * nu + g;
  }
  ObjectNominalModel p_;
  Matrix6d M_b;
};

Matrix6d BlockRotation(const Eigen::Matrix3d& R) {
  Matrix6d T = Matrix6d::Zero();
  T.topLeftCorner<3, 3>() = R;
  T.bottomRightCorner<3, 3>() = R;
  return T;
}

// Wrenches applied to the object, all in W.
struct Loads {
  // External wrench lambda_e(t) at the CoM [N; N m].
  std::function<Vector6d(double)> external;
  // Robot i's wrench ON the object at its grasp point [N; N m about the grasp point].
  std::function<Vector6d(double)> robot_at_grasp;
  Eigen::Vector3d p_OE_O{Eigen::Vector3d::Zero()};  // grasp point from the CoM, in O [m]
  int robots{1};  // identical robots sharing the load equally
};

// The true rigid body, integrated with RK4 at 1 ms, plus (as extra states) the continuous
// low-pass zdot = K (c tau - z) of the total wrench and of the robots' share, for reference.
class Simulator {
 public:
  static constexpr double kStep = 1e-3;  // [s]
  static constexpr int kStepsPerSample = 100;  // 10 Hz samples

  Simulator(const ObjectNominalModel& p, Loads loads, const Vector6d& k, double c)
      : body_(p), loads_(std::move(loads)), k_(k), c_(c) {}

  void Init(const Vector6d& nu0, const Eigen::Quaterniond& q0) {
    x_.setZero(kN);
    x_.segment<4>(3) << q0.w(), q0.x(), q0.y(), q0.z();
    x_.segment<6>(7) = nu0;
    x_.segment<6>(13) = c_ * Total(0.0, x_);  // the reference filters start converged
    x_.segment<6>(19) = c_ * RobotsAtCom(0.0, R(x_));
    t_ = 0.0;
  }

  // Advances one 10 Hz sample.
  void Sample() {
    for (int i = 0; i < kStepsPerSample; ++i) {
      const Eigen::VectorXd k1 = F(t_, x_);
      const Eigen::VectorXd k2 = F(t_ + kStep / 2, x_ + kStep / 2 * k1);
      const Eigen::VectorXd k3 = F(t_ + kStep / 2, x_ + kStep / 2 * k2);
      const Eigen::VectorXd k4 = F(t_ + kStep, x_ + kStep * k3);
      x_ += kStep / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      x_.segment<4>(3).normalize();
      ++steps_;
      t_ = steps_ * kStep;  // exact multiples: loads that switch at a sample see it there
    }
  }

  double t() const { return t_; }
  Eigen::Matrix3d R_WO() const { return R(x_); }
  Vector6d v_O() const { return BlockRotation(R(x_)) * x_.segment<6>(7); }
  Vector6d omega_B() const { return x_.segment<6>(7); }
  // Total wrench at the CoM (robots + external) [N; N m], W.
  Vector6d TotalWrench() const { return Total(t_, x_); }
  Vector6d FilteredTotal() const { return x_.segment<6>(13); }  // c_i-scaled
  Vector6d FilteredRobots() const { return x_.segment<6>(19); }  // c_i-scaled
  // Robot 0's F/T reading: the wrench of the object on its end effector (about the grasp
  // point, W), and the grasp point from the CoM in W.
  Vector6d FtReading() const { return -loads_.robot_at_grasp(t_); }
  Eigen::Vector3d p_OE_W() const { return R(x_) * loads_.p_OE_O; }
  Vector6d RobotAtCom() const {  // one robot's wrench on the object, moved to the CoM
    return math::GraspJacobian(p_OE_W()).transpose() * loads_.robot_at_grasp(t_);
  }

 private:
  static constexpr int kN = 25;  // p (3), q (4), nu (6), z_total (6), z_robots (6)

  static Eigen::Matrix3d R(const Eigen::VectorXd& x) {
    return Eigen::Quaterniond(x(3), x(4), x(5), x(6)).normalized().toRotationMatrix();
  }
  Vector6d RobotsAtCom(double t, const Eigen::Matrix3d& R_WO) const {
    const Vector6d w = loads_.robot_at_grasp(t);
    const Eigen::Vector3d l = R_WO * loads_.p_OE_O;
    Vector6d out;
    out << w.head<3>(), w.tail<3>() + l.cross(w.head<3>());
    return loads_.robots * out;
  }
  Vector6d Total(double t, const Eigen::VectorXd& x) const {
    return loads_.external(t) + RobotsAtCom(t, R(x));
  }
  Eigen::VectorXd F(double t, const Eigen::VectorXd& x) const {
    const Eigen::Matrix3d Rm = R(x);
    const Vector6d nu = x.segment<6>(7);
    const Vector6d tau_W = Total(t, x);
    const Vector6d tau_b = BlockRotation(Rm).transpose() * tau_W;
    Eigen::VectorXd dx(kN);
    dx.head<3>() = Rm * nu.head<3>();
    const Eigen::Quaterniond q(x(3), x(4), x(5), x(6));
    const Eigen::Quaterniond w(0.0, nu(3), nu(4), nu(5));
    const Eigen::Quaterniond qd = q * w;
    dx.segment<4>(3) << 0.5 * qd.w(), 0.5 * qd.x(), 0.5 * qd.y(), 0.5 * qd.z();
    dx.segment<6>(7) = body_.M_b.inverse() * (tau_b - body_.Bias(nu, Rm));
    dx.segment<6>(13) = k_.cwiseProduct(c_ * tau_W - x.segment<6>(13));
    dx.segment<6>(19) = k_.cwiseProduct(c_ * RobotsAtCom(t, Rm) - x.segment<6>(19));
    return dx;
  }

  BodyModel body_;
  Loads loads_;
  Vector6d k_;
  double c_;
  Eigen::VectorXd x_;
  double t_{0.0};
  long steps_{0};
};

Vector6d ConstantExternal() {
  Vector6d e;
  e << 8.0, -5.0, 3.0, 0.3, -0.2, 0.4;
  return e;
}

// A slowly varying robot wrench at the grasp point [N; N m], W.
Vector6d SlowRobot(double t) {
  Vector6d w;
  w << 1.0 * std::sin(0.2 * t), 1.0 * std::cos(0.15 * t), -2.0 + 0.5 * std::sin(0.1 * t),
      0.05 * std::sin(0.2 * t), 0.0, 0.03 * std::cos(0.1 * t);
  return w;
}

Vector6d InitialSpin() {
  Vector6d nu0;
  nu0 << 0.2, -0.1, 0.05, 0.4, -0.3, 0.6;  // [m/s; rad/s] in O
  return nu0;
}

MomentumObserverConfig ObserverConfig(double c, double k) {
  MomentumObserverConfig cfg;
  cfg.object = TestObject();
  cfg.load_share = c;
  cfg.k_mu = Vector6d::Constant(k);
  cfg.sample_period_s = 0.1;
  return cfg;
}

TEST(MomentumObserverTest, WorldFrameModelMatchesBodyFrameNewtonEuler) {
  const ObjectNominalModel p = TestObject();
  const BodyModel body(p);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d R =
        math::RotationFromRpy(Eigen::Vector3d(u(rng), u(rng), 3 * u(rng)));
    Vector6d nu, nudot;
    for (int j = 0; j < 6; ++j) {
      nu(j) = u(rng);
      nudot(j) = u(rng);
    }
    const Matrix6d T = BlockRotation(R);
    const Vector6d v = T * nu;
    // vdot = d/dt (T nu) = T (nudot + [w x u; 0]).
    Vector6d rate = nudot;
    rate.head<3>() += nu.tail<3>().cross(nu.head<3>());
    const Vector6d vdot = T * rate;
    const Vector6d tau_W = T * (body.M_b * nudot + body.Bias(nu, R));
    EXPECT_TRUE(CompareMatrices(ObjectInertiaW(p, R) * vdot + ObjectBiasW(p, v, R), tau_W,
                                1e-12, 1e-12));
    EXPECT_TRUE(CompareMatrices(ObjectMomentumW(p, v, R), ObjectInertiaW(p, R) * v, 1e-12));
    // h = n_O - Mdot_O v, with Mdot_O by central differences along R(t) = R exp(S(w) t).
    const double eps = 1e-6;
    const Eigen::Vector3d w_b = nu.tail<3>();
    const Matrix6d Mdot = (ObjectInertiaW(p, R * math::ExpSO3(w_b * eps)) -
                           ObjectInertiaW(p, R * math::ExpSO3(-w_b * eps))) /
                          (2 * eps);
    EXPECT_TRUE(CompareMatrices(ObjectMomentumRateBiasW(p, v, R),
                                ObjectBiasW(p, v, R) - Mdot * v, 1e-7, 1e-7));
  }
}

// Runs observer + simulator from the simulator's state to t_end [s]; calls check(sim, zeta)
// at every 10 Hz sample.
void RunObserver(Simulator* sim, MomentumObserver* obs, double t_end,
                 const std::function<void(const Simulator&, const Vector6d&)>& check) {
  obs->Reset(sim->v_O(), sim->R_WO(), sim->t());
  while (sim->t() < t_end - 1e-9) {
    sim->Sample();
    const Vector6d zeta = obs->Step(sim->v_O(), sim->R_WO(), 0.1);
    check(*sim, zeta);
  }
}

TEST(MomentumObserverTest, ConvergesToTheTotalWrenchOnARotatingBody) {
  const double K = 3.0;
  Loads loads;
  loads.external = [](double) { return ConstantExternal(); };
  // A faster robot wrench here: zeta must follow the low-pass of the total, not the total.
  loads.robot_at_grasp = [](double t) {
    Vector6d w;
    w << 6.0 * std::sin(0.8 * t), 4.0 * std::cos(0.5 * t), -3.0 + 2.0 * std::sin(1.1 * t),
        0.3 * std::sin(0.7 * t), 0.2 * std::cos(0.9 * t), 0.1;
    return w;
  };
  loads.p_OE_O = Eigen::Vector3d(0.3, 0.1, -0.05);
  Simulator sim(TestObject(), loads, Vector6d::Constant(K), 1.0);
  sim.Init(InitialSpin(),
           Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())));
  MomentumObserver obs(ObserverConfig(1.0, K));
  const ObjectNominalModel p = TestObject();
  double worst_filter = 0.0, worst_munk = 0.0, min_rate = 1e9, worst_total = 0.0;
  double scale = 0.0, max_rate = 0.0;
  Vector6d previous_total = sim.TotalWrench();
  RunObserver(&sim, &obs, 20.0, [&](const Simulator& s, const Vector6d& zeta) {
    max_rate = std::max(max_rate, (s.TotalWrench() - previous_total).norm() / 0.1);
    previous_total = s.TotalWrench();
    // The world-frame Coriolis handling is exercised: the body keeps rotating and
    // n_O - h = Mdot_O v is far larger than the tolerance.
    min_rate = std::min(min_rate, s.omega_B().tail<3>().norm());
    worst_munk = std::max(worst_munk, (ObjectBiasW(p, s.v_O(), s.R_WO()) -
                                       ObjectMomentumRateBiasW(p, s.v_O(), s.R_WO()))
                                          .norm());
    // zeta_0 = 0 while the reference filter starts converged: compare after 5/K.
    if (s.t() < 5.0 / K) return;
    worst_filter = std::max(worst_filter, (zeta - s.FilteredTotal()).norm());
    worst_total = std::max(worst_total, (zeta - s.TotalWrench()).norm());
    scale = std::max(scale, s.TotalWrench().norm());
  });
  RecordProperty("worst_zeta_minus_lowpass_total", std::to_string(worst_filter));
  RecordProperty("worst_zeta_minus_total", std::to_string(worst_total));
  RecordProperty("max_Mdot_v", std::to_string(worst_munk));
  EXPECT_GT(min_rate, 0.2);  // rad/s: still spinning at the end
  // Tolerance 1% of max |tau|: the discrete observer is the Tustin image of the continuous
  // low-pass, fed with the exact momentum change and a trapezoid integral of h; for inputs
  // varying at <= 1.1 rad/s the two differ by O((K dt)^2/12 + (w dt)^2/12) ~ 0.1% of the
  // input's variation. The rest is the initial transient (zeta_0 = 0, the reference starts
  // converged), e^-5 |tau(0)| <= 0.7% of max |tau|. Measured: 0.3%.
  EXPECT_LT(worst_filter, 0.01 * scale) << "max |tau| = " << scale;
  // Had the observer used n_O in place of h (a constant-M_O reading of eq. momen_obj), it
  // would be off by Mdot_O v: that is ten times the tolerance here (measured: 8 N, N m).
  EXPECT_GT(worst_munk, 10.0 * 0.01 * scale);
  // zeta ~ M vdot + C v + D v + g = total, up to the low-pass lag: e = tau - zeta obeys
  // edot = taudot - K e, so |e| <= max |taudot| / K (taudot by differences of the samples, which
  // underestimate the peak rate a little: 20% margin), plus the transient.
  EXPECT_LT(worst_total, 1.2 * max_rate / K + 0.01 * scale) << "max |taudot| = " << max_rate;
}

TEST(MomentumObserverTest, RecoversAConstantExternalWrench) {
  const double K = 3.0;
  Loads loads;
  loads.external = [](double) { return ConstantExternal(); };
  loads.robot_at_grasp = SlowRobot;
  loads.p_OE_O = Eigen::Vector3d(0.1, 0.05, -0.03);
  Simulator sim(TestObject(), loads, Vector6d::Constant(K), 1.0);
  sim.Init(InitialSpin(), Eigen::Quaterniond::Identity());
  MomentumObserver obs(ObserverConfig(1.0, K));
  double worst = 0.0, worst_lag_model = 0.0, min_rate = 1e9;
  RunObserver(&sim, &obs, 30.0, [&](const Simulator& s, const Vector6d& zeta) {
    min_rate = std::min(min_rate, s.omega_B().tail<3>().norm());
    if (s.t() < 5.0 / K) return;
    const Vector6d est = ExternalWrenchEstimate(zeta, s.FtReading(), s.p_OE_W());
    // Same via the precomputed J_iO^T lambda_i.
    const Vector6d lambda_at_O = math::GraspJacobian(s.p_OE_W()).transpose() * s.FtReading();
    EXPECT_TRUE(CompareMatrices(ExternalWrenchEstimate(zeta, lambda_at_O), est, 1e-12));
    worst = std::max(worst, (est - ConstantExternal()).norm());
    // The known source of the residual: the low-passed robot wrench vs the instantaneous one
    // (checked once the initial transient, e^-10 of the initial total, has gone).
    if (s.t() < 10.0 / K) return;
    worst_lag_model = std::max(
        worst_lag_model,
        (est - (ConstantExternal() + s.FilteredRobots() - s.RobotAtCom())).norm());
  });
  RecordProperty("worst_estimate_error", std::to_string(worst));
  RecordProperty("worst_estimate_error_minus_lag", std::to_string(worst_lag_model));
  EXPECT_GT(min_rate, 0.2);
  // Tolerance 2% of |lambda_e| (0.2 N, N m; measured 1.4%). The residual is (1) the low-pass
  // lag of the robot term, zeta filtered but the reading not: |d/dt J^T lambda| / K with
  // |fdot| <= 0.25 N/s and the rotating lever |w| |l| |f| <= 0.94 * 0.12 * 2.3 N m/s, i.e.
  // <= 0.12; (2) the initial transient e^-5 |tau(0)| = 0.0067 * 9.1 = 0.06; (3) the O(dt^2)
  // discretisation (below, < 0.1%).
  EXPECT_LT(worst, 0.02 * ConstantExternal().norm());
  // With the lag of the robot term accounted for, what is left is the discretisation,
  // O((K dt)^2/12) of the variation of the inputs: below 0.1% of |lambda_e|.
  EXPECT_LT(worst_lag_model, 0.001 * ConstantExternal().norm());
}

TEST(MomentumObserverTest, LoadShareScalesTheEstimate) {
  const double K = 3.0, c = 0.25;
  Loads loads;
  loads.external = [](double) { return ConstantExternal(); };
  // Four identical robots, each carrying c = 1/4 of the robots' total (paper eq. C_I).
  loads.robot_at_grasp = [](double t) { return Vector6d(0.25 * SlowRobot(t)); };
  loads.p_OE_O = Eigen::Vector3d(-0.1, 0.05, 0.03);
  loads.robots = 4;
  Simulator sim(TestObject(), loads, Vector6d::Constant(K), c);
  sim.Init(InitialSpin(), Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())));
  MomentumObserver obs(ObserverConfig(c, K));
  double worst_est = 0.0, worst_zeta = 0.0, scale = 0.0;
  RunObserver(&sim, &obs, 30.0, [&](const Simulator& s, const Vector6d& zeta) {
    if (s.t() < 5.0 / K) return;
    worst_zeta = std::max(worst_zeta, (zeta - s.FilteredTotal()).norm());
    scale = std::max(scale, c * s.TotalWrench().norm());
    const Vector6d est = ExternalWrenchEstimate(zeta, s.FtReading(), s.p_OE_W());
    worst_est = std::max(worst_est, (est - c * ConstantExternal()).norm());
  });
  EXPECT_LT(worst_zeta, 0.01 * scale);  // as in ConvergesToTheTotalWrenchOnARotatingBody
  // 2% of c |lambda_e|: the same budget as with c = 1, every term scales with c (robot 0's
  // reading is 1/4 of the robots' total).
  EXPECT_LT(worst_est, 0.02 * c * ConstantExternal().norm());
}

TEST(MomentumObserverTest, StepInExternalWrenchHasTimeConstantOneOverKmu) {
  for (const double K : {2.5, 5.0}) {  // 1/K = 0.4 s and 0.2 s: whole samples at 10 Hz
    const double t_step = 6.0;
    Vector6d jump;
    jump << 10.0, -6.0, 4.0, 0.5, 0.3, -0.4;
    Loads loads;
    loads.external = [&](double t) {
      const Vector6d e = ConstantExternal();
      return t >= t_step - 1e-12 ? Vector6d(e + jump) : e;
    };
    loads.robot_at_grasp = [](double) {  // constant robot wrench, small lever
      Vector6d w;
      w << 1.0, 0.5, -2.0, 0.0, 0.0, 0.0;
      return w;
    };
    loads.p_OE_O = Eigen::Vector3d(0.05, 0.0, 0.0);
    Simulator sim(TestObject(), loads, Vector6d::Constant(K), 1.0);
    sim.Init(InitialSpin(), Eigen::Quaterniond::Identity());
    MomentumObserver obs(ObserverConfig(1.0, K));
    Vector6d zeta_before = Vector6d::Zero(), zeta_tau = Vector6d::Zero();
    Vector6d total_before = Vector6d::Zero(), total_tau = Vector6d::Zero();
    const double t_end = t_step + 1.0 / K + 1e-9;
    RunObserver(&sim, &obs, t_end, [&](const Simulator& s, const Vector6d& zeta) {
      if (std::abs(s.t() - t_step) < 1e-9) {
        zeta_before = zeta;
        total_before = s.TotalWrench() - jump;  // the load just before the switch
      }
      if (std::abs(s.t() - (t_step + 1.0 / K)) < 1e-9) {
        zeta_tau = zeta;
        total_tau = s.TotalWrench();
      }
    });
    ASSERT_NE(zeta_tau.norm(), 0.0);
    // The change of zeta over one time constant, per axis, relative to the change of the total
    // (the jump, plus the little the rotating lever changed the robot's torque).
    for (int j = 0; j < 6; ++j) {
      const double fraction = (zeta_tau(j) - zeta_before(j)) / (total_tau(j) - total_before(j));
      EXPECT_NEAR(fraction, 1.0 - std::exp(-1.0), 0.05) << "K = " << K << " axis " << j;
    }
  }
}

TEST(MomentumObserverTest, RefusesKmuDtOfTwoOrMoreAndOtherBadInput) {
  // Construction: K_mu * sample_period_s >= 2.
  {
    MomentumObserverConfig cfg = ObserverConfig(1.0, 3.0);
    cfg.k_mu(4) = 20.0;
    const std::string msg = ThrownMessage([&] { MomentumObserver obs(cfg); });
    EXPECT_NE(msg.find("K_mu(4)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
    cfg.k_mu(4) = 19.9;
    EXPECT_EQ(ThrownMessage([&] { MomentumObserver obs(cfg); }), "no throw");
  }
  // Step: each step's own dt is checked; the state is unchanged by the refused step.
  MomentumObserverConfig cfg = ObserverConfig(1.0, 3.0);
  cfg.k_mu = Vector6d::Constant(30.0);
  cfg.sample_period_s = 0.05;  // 1.5 < 2
  MomentumObserver obs(cfg);
  Vector6d v = InitialSpin();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  EXPECT_NE(ThrownMessage([&] { obs.Step(v, R, 0.05); }).find("logic_error"), std::string::npos);
  obs.Reset(v, R, 1.0);
  obs.Step(v, R, 0.05);
  const Vector6d zeta = obs.zeta();
  const std::string msg = ThrownMessage([&] { obs.Step(v, R, 0.1); });
  EXPECT_NE(msg.find("K_mu(0) * dt"), std::string::npos) << msg;
  EXPECT_EQ(obs.zeta(), zeta);
  EXPECT_DOUBLE_EQ(obs.time(), 1.05);
  EXPECT_NE(ThrownMessage([&] { obs.Step(v, R, 0.0); }), "no throw");
  EXPECT_NE(ThrownMessage([&] { obs.Step(v, 1.01 * R, 0.05); }).find("not a rotation"),
            std::string::npos);
  EXPECT_NE(ThrownMessage([&] { obs.Step(v, -R, 0.05); }).find("not a rotation"),
            std::string::npos);
  v(2) = std::nan("");
  EXPECT_NE(ThrownMessage([&] { obs.Step(v, R, 0.05); }).find("v_O"), std::string::npos);
  // Config fields.
  auto refused = [](const std::function<void(MomentumObserverConfig*)>& edit) {
    MomentumObserverConfig c = ObserverConfig(1.0, 3.0);
    edit(&c);
    return ThrownMessage([&] { MomentumObserver o(c); });
  };
  EXPECT_NE(refused([](auto* c) { c->load_share = 0.0; }).find("load_share"), std::string::npos);
  EXPECT_NE(refused([](auto* c) { c->load_share = 1.5; }).find("load_share"), std::string::npos);
  EXPECT_NE(refused([](auto* c) { c->k_mu(1) = 0.0; }).find("k_mu(1)"), std::string::npos);
  EXPECT_NE(refused([](auto* c) { c->object.mass_kg = -1.0; }).find("mass_kg"),
            std::string::npos);
  EXPECT_NE(refused([](auto* c) { c->object.added_mass_O(3) = -0.1; }).find("added_mass_O(3)"),
            std::string::npos);
  EXPECT_NE(refused([](auto* c) { c->sample_period_s = 0.0; }).find("sample_period_s"),
            std::string::npos);
}

TEST(MomentumObserverTest, ZetaStartsAtZeroAndAConstantWrenchOnABodyAtRestIsExact) {
  // A body held still by a known wrench (weight + damping-free rest): zeta -> exactly the
  // holding wrench, independently of the discretisation (steady state is exact).
  MomentumObserver obs(ObserverConfig(1.0, 3.0));
  const Vector6d v = Vector6d::Zero();
  const Eigen::Matrix3d R = math::RotationFromRpy(Eigen::Vector3d(0.1, -0.2, 0.7));
  obs.Reset(v, R, 0.0);
  EXPECT_EQ(obs.zeta(), Vector6d::Zero());
  Vector6d zeta;
  for (int k = 0; k < 200; ++k) zeta = obs.Step(v, R, 0.1);
  // At rest, M vdot + C v + D v + g = g: the support carries the net weight (upwards in NED).
  Vector6d expected = Vector6d::Zero();
  expected(2) = -TestObject().net_weight_N;
  EXPECT_TRUE(CompareMatrices(zeta, expected, 1e-12));
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms

namespace uvms::ctrl {
namespace {

TEST(ObjectCurrentWrenchTest, IsTheDragOfTheFlowOnABodyAtRestAndZeroWithoutCurrent) {
  const ObjectNominalModel m = TestObject();
  // At rest, attitude yawed by 90 deg: a current of 0.3 m/s along x_W flows along -y_O through
  // the body frame, so the body's y damping (15 N s/m, 30 N s^2/m^2) applies. The body is
  // pushed downstream: +x_W, (15 + 30 x 0.3) x 0.3 = 7.2 N. No torque (no rotation, and the
  // Munk moment of a body at rest in a flow along one principal axis is zero).
  const Eigen::Matrix3d R = math::RotationFromRpy(Eigen::Vector3d(0.0, 0.0, M_PI / 2));
  const Vector6d w = ObjectCurrentWrenchW(m, Vector6d::Zero(), R, Eigen::Vector3d(0.3, 0.0, 0.0));
  Vector6d expected = Vector6d::Zero();
  expected(0) = (15.0 + 30.0 * 0.3) * 0.3;
  EXPECT_TRUE(CompareMatrices(w, expected, 1e-12));
  // No current: nothing, at any velocity and attitude.
  Vector6d v;
  v << 0.2, -0.1, 0.05, 0.03, -0.02, 0.1;
  const Eigen::Matrix3d R2 = math::RotationFromRpy(Eigen::Vector3d(0.1, -0.2, 0.7));
  EXPECT_TRUE(CompareMatrices(ObjectCurrentWrenchW(m, v, R2, Eigen::Vector3d::Zero()), Vector6d::Zero(), 0.0));
  // Moving with the water (v = v_c, no rotation): the current cancels the body's own drag, so
  // the current's wrench is n(v) - n(0) = the drag and Munk terms at v.
  Vector6d vt = Vector6d::Zero();
  vt.head<3>() << 0.2, -0.1, 0.05;
  const Vector6d carried = ObjectCurrentWrenchW(m, vt, R2, vt.head<3>());
  EXPECT_TRUE(CompareMatrices(carried, ObjectBiasW(m, vt, R2) - ObjectBiasW(m, Vector6d::Zero(), R2), 1e-12));
}

}  // namespace
}  // namespace uvms::ctrl
