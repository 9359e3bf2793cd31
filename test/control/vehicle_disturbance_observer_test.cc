// VehicleDisturbanceObserver (docs/CONTROL.md departure 14) on a simulated vehicle that obeys
// the observer's own nominal model, M nudot = tau_thr + tau_arm + d - C(nu) nu - D(nu) nu - g(R),
// integrated here (RK4, 1 ms sub-steps; written from Fossen's matrix form, not from the
// observer's code) and sampled every T = 0.1 s like the controller. The attitude is held: the
// plant integrates nu only, and R enters through g(R) (zero where the vehicle moves).
//
// Tolerances. With the model exact, the residual of sample k is
//   d_raw,k = d + b_k,  b_k = (C+D)(nu_k) nu_k - mean over [t_k-1, t_k] of (C+D)(nu) nu,
// the difference between the bias at the sample and its mean over the interval. On one axis
// with linear damping only (C = 0 for single-axis motion, diagonal M), started at rest, the
// velocity approaches d/D as 1 - e^{-t/tau_p}, tau_p = M/D: concave, so
// 0 <= b_k <= D (v_k - v_k-1)/2 <= D T v'(0)/2 = d T/(2 tau_p). The estimate obeys
// e_k = (1-a) e_k-1 + a b_k with 1 - a = e^{-rate T} and e_0 = -d, hence after N samples with
// N T = 1/rate:  e_N/e_0 in [e^-1 - (T/(2 tau_p))(1 - e^-1), e^-1]  (plus rounding, 1e-9).
// For tau_p = 5 s that band is 0.0063 wide; an explicit-Euler gain a = rate T would give
// (1 - 0.2)^5 = 0.328, 0.04 below e^-1, and is caught.

#include "uvms/ctrl/vehicle_disturbance_observer.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <functional>
#include <stdexcept>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace uvms::ctrl {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kT = 0.1;        // sample period [s] (the controller's)
constexpr double kSubstep = 1e-3;  // plant integration step [s]
constexpr double kTauP = 5.0;     // plant time constant M/D of the linear model [s]

// A vehicle with linear damping only, every axis with time constant kTauP, no weight and no
// buoyancy (g = 0).
VehicleNominalModel LinearVehicle() {
  VehicleNominalModel m;
  m.mass_diag_kg = Eigen::Vector3d(20.0, 27.0, 32.0);
  m.inertia_diag_kg_m2 = Eigen::Vector3d(0.4, 0.5, 0.6);
  Vector6d M;
  M << m.mass_diag_kg, m.inertia_diag_kg_m2;
  m.linear_damping = M / kTauP;
  m.quadratic_damping.setZero();
  m.weight_mass_kg = 0.0;
  m.volume_m3 = 0.0;
  m.cob_B_m.setZero();
  return m;
}

// BlueROV2-like hull: linear and quadratic damping, weight and buoyancy.
VehicleNominalModel RovVehicle() {
  VehicleNominalModel m;
  m.mass_diag_kg = Eigen::Vector3d(19.9, 20.6, 32.2);
  m.inertia_diag_kg_m2 = Eigen::Vector3d(0.45, 0.40, 0.55);
  m.linear_damping << 13.7, 2.0, 33.0, 0.5, 0.8, 0.4;
  m.quadratic_damping << 141.0, 217.0, 190.0, 1.19, 0.47, 1.50;
  m.weight_mass_kg = 13.8;
  m.volume_m3 = 0.0134;
  m.cob_B_m = Eigen::Vector3d(0.0, 0.0, -0.01);
  return m;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

// The plant: Fossen's M nudot + C(nu) nu + D(nu) nu + g(R) = tau, diagonal M, C = C_RB + C_A in
// the form for a diagonal inertia about the body origin.
struct Plant {
  VehicleNominalModel p;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vector6d nu = Vector6d::Zero();

  Vector6d Mdiag() const {
    Vector6d M;
    M << p.mass_diag_kg, p.inertia_diag_kg_m2;
    return M;
  }
  // g(R): minus the gravity and buoyancy wrench applied in B.
  Vector6d Restoring() const {
    const Eigen::Vector3d f_gravity = R.transpose() * Eigen::Vector3d::UnitZ() * (p.weight_mass_kg * p.gravity_m_s2);
    const Eigen::Vector3d f_buoyancy =
        -R.transpose() * Eigen::Vector3d::UnitZ() * (p.water_density_kg_m3 * p.gravity_m_s2 * p.volume_m3);
    Vector6d applied;
    applied << f_gravity + f_buoyancy, p.cob_B_m.cross(f_buoyancy);
    return -applied;
  }
  Vector6d Accel(const Vector6d& x, const Vector6d& tau) const {
    const Vector6d M = Mdiag();
    Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
    const Eigen::Vector3d Mv = M.head<3>().cwiseProduct(x.head<3>());
    const Eigen::Vector3d Mw = M.tail<3>().cwiseProduct(x.tail<3>());
    C.topRightCorner<3, 3>() = -Skew(Mv);
    C.bottomLeftCorner<3, 3>() = -Skew(Mv);
    C.bottomRightCorner<3, 3>() = -Skew(Mw);
    const Vector6d D = p.linear_damping + p.quadratic_damping.cwiseProduct(x.cwiseAbs());
    return (tau - C * x - D.cwiseProduct(x) - Restoring()).cwiseQuotient(M);
  }
  // Advances by kT with tau (thrusters + arm + disturbance) held.
  void Advance(const Vector6d& tau) {
    for (int i = 0; i < static_cast<int>(std::lround(kT / kSubstep)); ++i) {
      const Vector6d k1 = Accel(nu, tau);
      const Vector6d k2 = Accel(nu + 0.5 * kSubstep * k1, tau);
      const Vector6d k3 = Accel(nu + 0.5 * kSubstep * k2, tau);
      const Vector6d k4 = Accel(nu + kSubstep * k3, tau);
      nu += kSubstep / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
};

VehicleDisturbanceObserverConfig Config(const VehicleNominalModel& m, double rate, VehicleDisturbanceModel model) {
  VehicleDisturbanceObserverConfig c;
  c.vehicle = m;
  c.rate_per_s = rate;
  c.model = model;
  return c;
}

// Simulates `steps` samples: at each, the observer reads the plant; then the plant advances by kT
// under tau_thr + tau_arm + d(t). Calls `check(k, t_k, estimate)` after sample k.
void Simulate(Plant* plant, VehicleDisturbanceObserver* obs, int steps, const Vector6d& tau_thr, const Vector6d& tau_arm,
         const std::function<Vector6d(double)>& disturbance,
         const std::function<void(int, double, const VehicleDisturbanceEstimate&)>& check) {
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kT;
    VehicleDisturbanceObserverInputs in;
    in.nu_B = plant->nu;
    in.R_WB = plant->R;
    in.tau_thr_B = tau_thr;
    in.tau_arm_B = tau_arm;
    check(k, t, obs->Step(in, kT));
    plant->Advance(tau_thr + tau_arm + disturbance(t));
  }
}

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

constexpr double kRate = 2.0;  // [1/s]; 1/rate = 5 samples
const int kSamplesPerTimeConstant = static_cast<int>(std::lround(1.0 / (kRate * kT)));
const double kRateBand = kT / (2.0 * kTauP) * (1.0 - std::exp(-1.0));  // file comment

// Per axis: a constant disturbance from rest; e_N / e_0 after 1/rate s within the band of the
// file comment, and (after 60 s) within 1e-6 of d.
TEST(VehicleDisturbanceObserverTest, ConvergesAtItsFirstOrderRateOnEachAxis) {
  const Vector6d d_all = (Vector6d() << 10.0, -8.0, 12.0, 0.6, -0.5, 0.7).finished();
  for (int j = 0; j < 6; ++j) {
    Plant plant{LinearVehicle()};
    VehicleDisturbanceObserver obs(Config(plant.p, kRate, VehicleDisturbanceModel::kWrench));
    const Vector6d d = d_all(j) * Vector6d::Unit(j);
    double ratio = NAN;
    Vector6d final_error = Vector6d::Constant(NAN);
    const int steps = static_cast<int>(std::lround(60.0 / kT));
    Simulate(&plant, &obs, steps, Vector6d::Zero(), Vector6d::Zero(), [&](double) { return d; },
        [&](int k, double, const VehicleDisturbanceEstimate& e) {
          if (k == 0) {
            EXPECT_TRUE(e.d_B.isZero(0.0)) << "the first sample only initialises";
          }
          if (k == kSamplesPerTimeConstant) ratio = (e.d_B(j) - d(j)) / (0.0 - d(j));
          if (k == steps) final_error = e.d_B - d;
        });
    SCOPED_TRACE("axis " + std::to_string(j));
    RecordProperty("ratio_axis_" + std::to_string(j), Num(ratio));
    RecordProperty("final_error_axis_" + std::to_string(j), Num(final_error.cwiseAbs().maxCoeff()));
    EXPECT_GE(ratio, std::exp(-1.0) - kRateBand - 1e-9);
    EXPECT_LE(ratio, std::exp(-1.0) + 1e-9);
    // At 60 s the plant's transient left e^{-12} of its bias, far below 1e-6 of |d|.
    EXPECT_LT(final_error.cwiseAbs().maxCoeff(), 1e-6 * std::abs(d_all(j)));
  }
}

// All six axes at once on the nonlinear hull (quadratic damping, Coriolis, the arm's
// reaction and a thruster wrench; weight and buoyancy at level attitude held by the thrusters):
// at steady state nu is constant, so d_raw = d and the estimate converges to it.
TEST(VehicleDisturbanceObserverTest, ConvergesToAConstantWrenchOnTheNonlinearHull) {
  Plant plant{RovVehicle()};
  VehicleDisturbanceObserver obs(Config(plant.p, 3.0, VehicleDisturbanceModel::kWrench));
  const Vector6d d = (Vector6d() << 15.0, -10.0, 8.0, 0.8, -0.6, 1.2).finished();
  Vector6d tau_arm;
  tau_arm << 3.0, 1.0, -2.0, 0.2, 0.1, -0.3;
  // Thrusters: hold the net weight (g(R) at level attitude) and push forward 5 N.
  Vector6d tau_thr = plant.Restoring();
  tau_thr(0) += 5.0;
  Vector6d final_error = Vector6d::Constant(NAN);
  const int steps = static_cast<int>(std::lround(60.0 / kT));
  Simulate(&plant, &obs, steps, tau_thr, tau_arm, [&](double) { return d; },
      [&](int k, double, const VehicleDisturbanceEstimate& e) {
        if (k == steps) final_error = e.d_B - d;
      });
  RecordProperty("final_error", Num(final_error.cwiseAbs().maxCoeff()));
  EXPECT_GT(plant.nu.norm(), 0.1) << "the vehicle moves (so C and D matter)";
  // Steady state: nu changes by less than 1e-9 per sample by then (time constants <= 2 s),
  // so the residual's bias is below 1e-6 N.
  EXPECT_LT(final_error.cwiseAbs().maxCoeff(), 1e-6);
}

// No disturbance, a rotated vehicle at rest with its thrusters holding weight and buoyancy
// (including the buoyancy torque about the origin): the estimate stays zero, in both models.
TEST(VehicleDisturbanceObserverTest, ZeroDisturbanceGivesZero) {
  for (const auto model : {VehicleDisturbanceModel::kWrench, VehicleDisturbanceModel::kCurrent}) {
    Plant plant{RovVehicle()};
    plant.R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(-0.15, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
    VehicleDisturbanceObserver obs(Config(plant.p, 3.0, model));
    const Vector6d tau_thr = plant.Restoring();
    double worst = 0.0, worst_current = 0.0;
    Simulate(&plant, &obs, 300, tau_thr, Vector6d::Zero(), [](double) { return Vector6d::Zero(); },
        [&](int, double, const VehicleDisturbanceEstimate& e) {
          worst = std::max(worst, e.d_B.cwiseAbs().maxCoeff());
          worst_current = std::max(worst_current, e.current_W.norm() + e.current_rate_W.norm());
        });
    RecordProperty("worst", Num(worst));
    // Rounding only: the weight is ~135 N, so 1e-9 N is ~1e-11 of it.
    EXPECT_LT(plant.nu.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(worst_current, 1e-9);
  }
}

// A step in the disturbance at t_s = 40 s (plant settled, e^{-8} of its transient left): the
// error relative to the step decays like the first response (same band), and the estimate
// settles on the new value.
TEST(VehicleDisturbanceObserverTest, TracksAStepInTheDisturbance) {
  Plant plant{LinearVehicle()};
  VehicleDisturbanceObserver obs(Config(plant.p, kRate, VehicleDisturbanceModel::kWrench));
  const Vector6d d1 = 6.0 * Vector6d::Unit(0), d2 = -4.0 * Vector6d::Unit(0);
  const int k_step = 400;
  const auto d = [&](double t) { return t < k_step * kT - 1e-9 ? d1 : d2; };
  double before = NAN, ratio = NAN, after = NAN;
  const int steps = k_step + 600;
  Simulate(&plant, &obs, steps, Vector6d::Zero(), Vector6d::Zero(), d,
      [&](int k, double, const VehicleDisturbanceEstimate& e) {
        // The sample at k_step still reads the interval before the step.
        if (k == k_step) before = e.d_B(0) - d1(0);
        if (k == k_step + kSamplesPerTimeConstant) ratio = (e.d_B(0) - d2(0)) / (d1(0) - d2(0));
        if (k == steps) after = e.d_B(0) - d2(0);
      });
  RecordProperty("before", Num(before));
  RecordProperty("ratio", Num(ratio));
  RecordProperty("after", Num(after));
  // Before the step: the bias left is d1 T/(2 tau_p) e^{-8} = 2e-5 N.
  EXPECT_LT(std::abs(before), 1e-4);
  // The band, plus what was left before the step (relative to the 10 N step).
  EXPECT_GE(ratio, std::exp(-1.0) - kRateBand - 1e-5);
  EXPECT_LE(ratio, std::exp(-1.0) + 1e-5);
  EXPECT_LT(std::abs(after), 1e-6);
}

// A known force on the hull (the arm's net weight, known_force_W) is compensated in the
// estimate but not read as a current: a vehicle with a 3.1 N weight it does not model drifts
// down, and the current estimate stays 0 (without known_force_W it is a vertical current).
TEST(VehicleDisturbanceObserverTest, AKnownForceIsCompensatedButNotReadAsACurrent) {
  const Eigen::Vector3d weight(0.0, 0.0, 3.1);
  for (bool known : {true, false}) {
    Plant plant{RovVehicle()};
    VehicleNominalModel m = plant.p;
    if (known) m.known_force_W = weight;
    VehicleDisturbanceObserver obs(Config(m, kRate, VehicleDisturbanceModel::kCurrent));
    VehicleDisturbanceEstimate last;
    Vector6d d = Vector6d::Zero();
    d.head<3>() = weight;
    Simulate(&plant, &obs, 300, Vector6d::Zero(), Vector6d::Zero(), [&](double) { return d; },
             [&](int, double, const VehicleDisturbanceEstimate& e) { last = e; });
    if (known) {
      EXPECT_LT(last.current_W.norm(), 1e-6) << "current " << last.current_W.transpose();
      EXPECT_NEAR(last.d_B(2), 3.1, 1e-6);
    } else {
      EXPECT_GT(last.current_W.z(), 0.02) << "the weight read as a vertical current";
      EXPECT_NEAR(last.d_B(2), 3.1, 0.05);
    }
  }
}

// With `lead` the compensation is evaluated at v_c + a_c / rate: for a current that ramps at
// a_c the first-order estimate lags by a_c / rate, and the compensation then does not (linear
// hull: the current's force is D v_c, here along x with v_c = a_c t).
TEST(VehicleDisturbanceObserverTest, LeadCompensatesTheLagOfARampingCurrent) {
  constexpr double kRamp = 0.01;  // [m/s^2]
  double err[2] = {0.0, 0.0};
  for (int lead = 0; lead < 2; ++lead) {
    Plant plant{LinearVehicle()};
    VehicleDisturbanceObserverConfig c = Config(plant.p, kRate, VehicleDisturbanceModel::kCurrent);
    c.lead = lead == 1;
    VehicleDisturbanceObserver obs(c);
    const double D = plant.p.linear_damping(0);
    // The force over [t, t + T] held at its mean, D a_c (t + T/2).
    auto d = [&](double t) { return Vector6d(D * kRamp * (t + 0.5 * kT) * Vector6d::Unit(0)); };
    Simulate(&plant, &obs, 200, Vector6d::Zero(), Vector6d::Zero(), d,
             [&](int k, double t, const VehicleDisturbanceEstimate& e) {
               if (k > 100) err[lead] = std::max(err[lead], std::abs(e.d_B(0) - D * kRamp * t));
             });
  }
  const double D = LinearVehicle().linear_damping(0);
  EXPECT_NEAR(err[0], D * kRamp / kRate, 0.3 * D * kRamp / kRate) << "without lead: D a_c / rate";
  EXPECT_LT(err[1], 0.3 * err[0]) << "with lead " << err[1] << " vs " << err[0];
}

TEST(VehicleDisturbanceObserverTest, RefusesAnInvalidConfig) {
  auto c = Config(RovVehicle(), 3.0, VehicleDisturbanceModel::kCurrent);
  c.rate_per_s = -1.0;
  EXPECT_THROW(VehicleDisturbanceObserver{c}, std::invalid_argument);
  c = Config(RovVehicle(), 3.0, VehicleDisturbanceModel::kCurrent);
  c.vehicle.mass_diag_kg(1) = 0.0;
  EXPECT_THROW(VehicleDisturbanceObserver{c}, std::invalid_argument);
  c = Config(RovVehicle(), 3.0, VehicleDisturbanceModel::kCurrent);
  c.vehicle.quadratic_damping(4) = -1.0;
  EXPECT_THROW(VehicleDisturbanceObserver{c}, std::invalid_argument);
}

}  // namespace
}  // namespace uvms::ctrl
