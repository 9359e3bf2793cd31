// Hydrodynamics pure functions against hand-computed values (BlueROV2 Heavy figures of
// von Benzon et al. 2022, docs/MODEL.md sections 6 and 8; sea water 1027 kg/m^3, g = 9.81 m/s^2).

#include "uvms/plant/hydrodynamics.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "uvms/common/constants.h"

namespace uvms::plant {
namespace {

using uvms::test::CompareMatrices;

using ::uvms::math::kPi;

HydroParams BlueRov2() {
  HydroParams p;
  p.mass = 13.5;
  p.volume = 0.0134;
  p.r_BG_B = Eigen::Vector3d::Zero();
  p.r_BB_B = Eigen::Vector3d(0.0, 0.0, -0.01);  // 0.01 m above G (z down)
  p.added_mass_diag << 6.357, 7.121, 18.686, 0.186, 0.135, 0.222;
  p.linear_damping << 13.7, 0.0, 33.0, 0.0, 0.8, 0.0;
  p.quadratic_damping << 141.0, 217.0, 190.0, 1.19, 0.47, 1.50;
  p.inertia_diag_G = Eigen::Vector3d(0.26, 0.23, 0.37);
  return p;
}

// ZYX Euler angles (paper eq. (1)): R_WB = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d RotationRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector6 Six(double a, double b, double c, double d, double e, double f) {
  Vector6 v;
  v << a, b, c, d, e, f;
  return v;
}

TEST(RestoringWrench, ZeroAttitudeNetHeaveIsBuoyancyMinusWeightUpward) {
  const HydroEnvironment env;
  // rho V = 1027 * 0.0134 = 13.7618 kg > m = 13.5 kg: net buoyancy (rho V - m) g = 2.568258 N,
  // upward, i.e. along -z in NED.
  const Vector6 expected = Six(0.0, 0.0, -2.568258, 0.0, 0.0, 0.0);
  EXPECT_TRUE(CompareMatrices(RestoringWrench(BlueRov2(), env, Eigen::Matrix3d::Identity()),
                           expected, 1e-12));
  EXPECT_NEAR(NetBuoyancy(BlueRov2(), env), 2.568258, 1e-12);
}

TEST(RestoringWrench, ThirtyDegreeRollGivesRestoringMoment) {
  const HydroEnvironment env;
  // B = rho g V = 135.003258 N. The buoyancy at 0.01 m above G gives the righting moment
  // K = -B * 0.01 * sin(30 deg) = -0.67501629 N m: negative for a positive roll (restoring).
  // Force: (W - B) R^T e_z = -2.568258 * (0, sin 30, cos 30).
  const Vector6 expected = Six(0.0, -1.284129, -2.568258 * std::sqrt(3.0) / 2.0,  //
                               -0.67501629, 0.0, 0.0);
  const Vector6 actual = RestoringWrench(BlueRov2(), env, RotationRpy(kPi / 6.0, 0.0, 0.0));
  EXPECT_TRUE(CompareMatrices(actual, expected, 1e-12));
  EXPECT_LT(actual[3], 0.0);
  // Negative roll: the moment changes sign (still restoring).
  EXPECT_NEAR(RestoringWrench(BlueRov2(), env, RotationRpy(-kPi / 6.0, 0.0, 0.0))[3], 0.67501629,
              1e-12);
}

TEST(RestoringWrench, MatchesFossenClosedFormAtGeneralAttitude) {
  // Fossen (2011) eq. (4.6), written out, with an off-centre G and B; the function returns
  // -g(eta).
  HydroParams p = BlueRov2();
  p.r_BG_B = Eigen::Vector3d(0.02, -0.01, 0.03);
  p.r_BB_B = Eigen::Vector3d(-0.01, 0.015, -0.02);
  const HydroEnvironment env;
  const double phi = 0.3;
  const double theta = -0.4;
  const double psi = 1.1;
  const double W = p.mass * env.g;
  const double B = env.rho_water * env.g * p.volume;
  const double xg = p.r_BG_B.x(), yg = p.r_BG_B.y(), zg = p.r_BG_B.z();
  const double xb = p.r_BB_B.x(), yb = p.r_BB_B.y(), zb = p.r_BB_B.z();
  const double sf = std::sin(phi), cf = std::cos(phi), st = std::sin(theta), ct = std::cos(theta);
  const Vector6 g_eta = Six((W - B) * st,                                         //
                            -(W - B) * ct * sf,                                   //
                            -(W - B) * ct * cf,                                   //
                            -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,  //
                            (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cf,       //
                            -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st);
  EXPECT_TRUE(CompareMatrices(RestoringWrench(p, env, RotationRpy(phi, theta, psi)), -g_eta, 1e-12));
}

TEST(DampingWrench, HandPickedVelocity) {
  const Vector6 nu_r = Six(0.5, -0.2, 0.1, 0.3, -0.1, 0.2);
  // -(lin + quad |nu|) nu per axis:
  //   X = -(13.7 + 141 * 0.5) * 0.5    = -42.1
  //   Y = -(0 + 217 * 0.2) * (-0.2)    =   8.68
  //   Z = -(33 + 190 * 0.1) * 0.1      =  -5.2
  //   K = -(0 + 1.19 * 0.3) * 0.3      =  -0.1071
  //   M = -(0.8 + 0.47 * 0.1) * (-0.1) =   0.0847
  //   N = -(0 + 1.5 * 0.2) * 0.2       =  -0.06
  const Vector6 expected = Six(-42.1, 8.68, -5.2, -0.1071, 0.0847, -0.06);
  EXPECT_TRUE(CompareMatrices(DampingWrench(BlueRov2(), nu_r), expected, 1e-12));
}

TEST(DampingWrench, DissipatesPower) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector6 nu_r = Six(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
    EXPECT_LE(nu_r.dot(DampingWrench(BlueRov2(), nu_r)), 0.0);
  }
}

TEST(AddedMassCoriolis, SurgeWithYawRateGivesSwayForce) {
  // nu = (u = 1, r = 1): -C_A nu = [(A11 v) x w; ...] = (6.357, 0, 0) x (0, 0, 1) = (0, -6.357, 0),
  // the classical X_udot u r term of the sway equation (X_udot = -6.357).
  const Vector6 w = AddedMassCoriolisWrench(BlueRov2(), Six(1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
  EXPECT_TRUE(CompareMatrices(w, Six(0.0, -6.357, 0.0, 0.0, 0.0, 0.0), 1e-12));
}

TEST(AddedMassCoriolis, MunkMomentOfObliqueMotion) {
  // nu = (u = 1, v = 1): yaw moment (A11 v) x v = (Xu' - Yv') u v = 6.357 - 7.121 = -0.764 N m.
  const Vector6 w = AddedMassCoriolisWrench(BlueRov2(), Six(1.0, 1.0, 0.0, 0.0, 0.0, 0.0));
  EXPECT_TRUE(CompareMatrices(w, Six(0.0, 0.0, 0.0, 0.0, 0.0, -0.764), 1e-12));
}

TEST(AddedMassCoriolis, SkewSymmetricAndDoesNoWork) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const HydroParams p = BlueRov2();
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector6 nu = Six(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
    const Matrix6 c = AddedMassCoriolisMatrix(p, nu);
    EXPECT_TRUE(CompareMatrices(c + c.transpose(), Matrix6::Zero(), 1e-15));
    // Power conservation: nu^T C_A(nu) nu = 0.
    EXPECT_NEAR(nu.dot(c * nu), 0.0, 1e-12);
    EXPECT_NEAR(nu.dot(AddedMassCoriolisWrench(p, nu)), 0.0, 1e-12);
    EXPECT_TRUE(CompareMatrices(AddedMassCoriolisWrench(p, nu), -c * nu, 1e-12));
  }
}

TEST(AddedMass, MatrixAndEffectiveInertia) {
  const HydroParams p = BlueRov2();
  EXPECT_TRUE(CompareMatrices(AddedMassMatrix(p), Matrix6(p.added_mass_diag.asDiagonal()), 0.0));
  const EffectiveInertiaDiag e = EffectiveInertia(p);
  EXPECT_TRUE(CompareMatrices(e.mass_B, Eigen::Vector3d(19.857, 20.621, 32.186), 1e-12));
  EXPECT_TRUE(CompareMatrices(e.inertia_B, Eigen::Vector3d(0.446, 0.365, 0.592), 1e-12));
}

TEST(CurrentKinematics, BodyFrameCurrentAndItsRate) {
  // Yawed 90 deg: a north current of 0.2 m/s is seen from B as flowing to port (-y).
  const Eigen::Matrix3d R = RotationRpy(0.0, 0.0, kPi / 2.0);
  CurrentState c;
  c.v_WC_W = Eigen::Vector3d(0.2, 0.0, 0.0);
  EXPECT_TRUE(CompareMatrices(CurrentVelocityInBody(R, c), Six(0.0, -0.2, 0.0, 0.0, 0.0, 0.0), 1e-15));
  // Constant current, yaw rate 0.5 rad/s at zero attitude: nudot_c = -w x v_c
  // = -(0, 0, 0.5) x (0.2, 0, 0) = (0, -0.1, 0).
  EXPECT_TRUE(CompareMatrices(
      CurrentVelocityRateInBody(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.5), c),
      Six(0.0, -0.1, 0.0, 0.0, 0.0, 0.0), 1e-15));
}

TEST(CurrentAccelerationWrench, AddedMassPlusFroudeKrylov) {
  const HydroParams p = BlueRov2();
  const HydroEnvironment env;
  BodyState body;  // zero attitude, at rest
  CurrentState c;
  c.a_WC_W = Eigen::Vector3d(0.1, 0.0, 0.0);
  // X = Xu' a + rho V a = 0.6357 + 1.37618 = 2.01188 N; the Froude-Krylov part acts at the
  // centre of buoyancy (0, 0, -0.01): M = r_BB x F_fk = (0, -0.01 * 1.37618, 0).
  EXPECT_TRUE(CompareMatrices(CurrentAccelerationWrench(p, env, body, c),
                           Six(2.01188, 0.0, 0.0, 0.0, -0.0137618, 0.0), 1e-12));
  // Constant current seen from a yawing body: only the added-mass part of the rotation term,
  // M_A (0, -0.1, 0, 0, 0, 0) = (0, -0.7121, 0, ...).
  CurrentState constant;
  constant.v_WC_W = Eigen::Vector3d(0.2, 0.0, 0.0);
  body.nu = Six(0.0, 0.0, 0.0, 0.0, 0.0, 0.5);
  EXPECT_TRUE(CompareMatrices(CurrentAccelerationWrench(p, env, body, constant),
                           Six(0.0, -0.7121, 0.0, 0.0, 0.0, 0.0), 1e-12));
}

TEST(TotalHydroWrench, BodyDriftingWithCurrentFeelsOnlyRestoring) {
  const HydroParams p = BlueRov2();
  const HydroEnvironment env;
  CurrentState c;
  c.v_WC_W = Eigen::Vector3d(0.3, -0.1, 0.05);
  BodyState body;
  body.R_WB = RotationRpy(0.1, -0.2, 0.7);
  body.nu.head<3>() = body.R_WB.transpose() * c.v_WC_W;  // moving with the water, no rotation
  EXPECT_TRUE(CompareMatrices(TotalHydroWrench(p, env, body, c),
                           RestoringWrench(p, env, body.R_WB), 1e-12));
}

TEST(TotalHydroWrench, IsTheSumOfItsTerms) {
  const HydroParams p = BlueRov2();
  const HydroEnvironment env;
  CurrentState c;
  c.v_WC_W = Eigen::Vector3d(0.2, 0.3, 0.0);
  c.a_WC_W = Eigen::Vector3d(0.01, -0.05, 0.0);
  BodyState body;
  body.R_WB = RotationRpy(0.2, 0.1, -0.5);
  body.nu = Six(0.4, -0.1, 0.2, 0.05, -0.3, 0.6);
  const Vector6 nu_r = RelativeVelocity(body, c);
  const Vector6 expected = RestoringWrench(p, env, body.R_WB) + DampingWrench(p, nu_r) +
                           AddedMassCoriolisWrench(p, nu_r) +
                           CurrentAccelerationWrench(p, env, body, c);
  EXPECT_TRUE(CompareMatrices(TotalHydroWrench(p, env, body, c), expected, 1e-12));
}

TEST(TerminalHeaveSpeed, DampingBalancesNetBuoyancy) {
  const HydroParams p = BlueRov2();
  const HydroEnvironment env;
  const double w = TerminalHeaveSpeed(p, env);
  // Hand: F = 2.568258 N, 190 s^2 + 33 s = F -> s = 0.0582741 m/s, rising (w < 0 in NED).
  EXPECT_NEAR(w, -0.0582741, 1e-7);
  const double heave_damping = DampingWrench(p, Six(0.0, 0.0, w, 0.0, 0.0, 0.0))[2];
  const double heave_restoring = RestoringWrench(p, env, Eigen::Matrix3d::Identity())[2];
  EXPECT_NEAR(heave_damping + heave_restoring, 0.0, 1e-12 * std::abs(heave_restoring));
}

TEST(TerminalHeaveSpeed, LinearOnlyQuadraticOnlySinkingNeutral) {
  const HydroEnvironment env;
  HydroParams p = BlueRov2();
  p.quadratic_damping[2] = 0.0;
  EXPECT_NEAR(TerminalHeaveSpeed(p, env), -2.568258 / 33.0, 1e-12);
  p = BlueRov2();
  p.linear_damping[2] = 0.0;
  EXPECT_NEAR(TerminalHeaveSpeed(p, env), -std::sqrt(2.568258 / 190.0), 1e-12);
  p = BlueRov2();
  p.mass = 15.0;  // heavier than the 13.7618 kg of displaced water: sinks
  const double w = TerminalHeaveSpeed(p, env);
  EXPECT_GT(w, 0.0);
  EXPECT_NEAR(DampingWrench(p, Six(0, 0, w, 0, 0, 0))[2] +
                  RestoringWrench(p, env, Eigen::Matrix3d::Identity())[2],
              0.0, 1e-12 * std::abs(NetBuoyancy(p, env)));
  p.mass = env.rho_water * p.volume;
  EXPECT_EQ(TerminalHeaveSpeed(p, env), 0.0);
  p = BlueRov2();
  p.linear_damping[2] = 0.0;
  p.quadratic_damping[2] = 0.0;
  EXPECT_THROW(TerminalHeaveSpeed(p, env), std::invalid_argument);
}

TEST(ValidateHydroParams, RejectsNegativeAndNonFiniteFields) {
  EXPECT_NO_THROW(ValidateHydroParams(BlueRov2()));
  HydroParams p = BlueRov2();
  p.added_mass_diag[2] = -18.686;  // Fossen's sign instead of the positive Zw'
  try {
    ValidateHydroParams(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("added_mass_diag[2]"), std::string::npos) << e.what();
  }
  p = BlueRov2();
  p.volume = std::nan("");
  EXPECT_THROW(ValidateHydroParams(p), std::invalid_argument);
  p = BlueRov2();
  p.r_BB_B.x() = INFINITY;
  EXPECT_THROW(ValidateHydroParams(p), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant
