#include "uvms/plant/hydrodynamics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace uvms::plant {
namespace {

// Largest |r_BG_B| [m] that FoldAddedMass accepts as "origin at the centre of gravity".
constexpr double kFoldOriginTolerance_m = 1e-12;

std::string Describe(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ostringstream out;
  out << "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out << (i ? ", " : "") << v[i];
  }
  out << ")";
  return out.str();
}

void RequireFiniteNonNegative(double value, const char* field) {
  if (!std::isfinite(value) || value < 0.0) {
    std::ostringstream out;
    out << "HydroParams." << field << " = " << value
        << " is invalid; expected a finite value >= 0";
    throw std::invalid_argument(out.str());
  }
}

void RequireFiniteNonNegative(const Eigen::Ref<const Eigen::VectorXd>& v, const char* field) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0) {
      std::ostringstream out;
      out << "HydroParams." << field << "[" << i << "] = " << v[i] << " in " << Describe(v)
          << " is invalid; expected finite values >= 0 (coefficients are positive numbers)";
      throw std::invalid_argument(out.str());
    }
  }
}

void RequireFinite(const Eigen::Vector3d& v, const char* field) {
  if (!v.allFinite()) {
    std::ostringstream out;
    out << "HydroParams." << field << " = " << Describe(v) << " is not finite";
    throw std::invalid_argument(out.str());
  }
}

}  // namespace

void ValidateHydroParams(const HydroParams& params) {
  RequireFiniteNonNegative(params.mass, "mass");
  RequireFiniteNonNegative(params.volume, "volume");
  RequireFinite(params.r_BG_B, "r_BG_B");
  RequireFinite(params.r_BB_B, "r_BB_B");
  RequireFiniteNonNegative(params.added_mass_diag, "added_mass_diag");
  RequireFiniteNonNegative(params.linear_damping, "linear_damping");
  RequireFiniteNonNegative(params.quadratic_damping, "quadratic_damping");
  RequireFiniteNonNegative(params.inertia_diag_G, "inertia_diag_G");
}

double NetBuoyancy(const HydroParams& params, const HydroEnvironment& env) {
  return (env.rho_water * params.volume - params.mass) * env.g;
}

Vector6 RestoringWrench(const HydroParams& params, const HydroEnvironment& env,
                        const Eigen::Matrix3d& R_WB) {
  // Fossen (2011) eqs. (4.3)-(4.4): W = m g, B = rho g V, both along z of NED.
  const double weight_N = params.mass * env.g;
  const double buoyancy_N = env.rho_water * env.g * params.volume;
  const Eigen::Vector3d e_z_B = R_WB.transpose() * Eigen::Vector3d::UnitZ();  // down, in B
  const Eigen::Vector3d f_g_B = weight_N * e_z_B;
  const Eigen::Vector3d f_b_B = -buoyancy_N * e_z_B;
  // Fossen (2011) eq. (4.5): g(eta) = -[f_g + f_b; r_g x f_g + r_b x f_b]; we return -g(eta).
  Vector6 wrench;
  wrench.head<3>() = f_g_B + f_b_B;
  wrench.tail<3>() = params.r_BG_B.cross(f_g_B) + params.r_BB_B.cross(f_b_B);
  return wrench;
}

Vector6 DampingWrench(const HydroParams& params, const Vector6& nu_r) {
  // Fossen (2011) Sec. 6.4: D(nu_r) = D + D_n(nu_r), diagonal, D_n = diag(quad_i |nu_r,i|).
  const Vector6 d = params.linear_damping + params.quadratic_damping.cwiseProduct(nu_r.cwiseAbs());
  return -d.cwiseProduct(nu_r);
}

Matrix6 AddedMassMatrix(const HydroParams& params) {
  return params.added_mass_diag.asDiagonal();
}

Matrix6 AddedMassCoriolisMatrix(const HydroParams& params, const Vector6& nu_r) {
  // Fossen (2011) Thm. 6.2 with M_A = diag(A11, A22), A12 = A21 = 0.
  const Eigen::Vector3d a1 = params.added_mass_diag.head<3>().cwiseProduct(nu_r.head<3>());
  const Eigen::Vector3d a2 = params.added_mass_diag.tail<3>().cwiseProduct(nu_r.tail<3>());
  const auto skew = [](const Eigen::Vector3d& a) {
    Eigen::Matrix3d s;
    s << 0.0, -a.z(), a.y(),  //
        a.z(), 0.0, -a.x(),   //
        -a.y(), a.x(), 0.0;
    return s;
  };
  Matrix6 c = Matrix6::Zero();
  c.topRightCorner<3, 3>() = -skew(a1);
  c.bottomLeftCorner<3, 3>() = -skew(a1);
  c.bottomRightCorner<3, 3>() = -skew(a2);
  return c;
}

Vector6 AddedMassCoriolisWrench(const HydroParams& params, const Vector6& nu_r) {
  // -C_A(nu_r) nu_r, written with cross products (same as -AddedMassCoriolisMatrix * nu_r).
  const Eigen::Vector3d v_r = nu_r.head<3>();
  const Eigen::Vector3d w_r = nu_r.tail<3>();
  const Eigen::Vector3d a1 = params.added_mass_diag.head<3>().cwiseProduct(v_r);
  const Eigen::Vector3d a2 = params.added_mass_diag.tail<3>().cwiseProduct(w_r);
  Vector6 wrench;
  wrench.head<3>() = a1.cross(w_r);
  wrench.tail<3>() = a1.cross(v_r) + a2.cross(w_r);
  return wrench;
}

EffectiveInertiaDiag EffectiveInertia(const HydroParams& params) {
  EffectiveInertiaDiag out;
  out.mass_B = Eigen::Vector3d::Constant(params.mass) + params.added_mass_diag.head<3>();
  out.inertia_B = params.inertia_diag_G + params.added_mass_diag.tail<3>();
  return out;
}

Vector6 CurrentVelocityInBody(const Eigen::Matrix3d& R_WB, const CurrentState& current) {
  Vector6 nu_c = Vector6::Zero();
  nu_c.head<3>() = R_WB.transpose() * current.v_WC_W;
  return nu_c;
}

Vector6 CurrentVelocityRateInBody(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_WB_B,
                                  const CurrentState& current) {
  // d/dt (R^T v_c) = R^T a_c + (R S(w))^T v_c = R^T a_c - w x (R^T v_c).
  const Eigen::Vector3d v_c_B = R_WB.transpose() * current.v_WC_W;
  Vector6 nudot_c = Vector6::Zero();
  nudot_c.head<3>() = R_WB.transpose() * current.a_WC_W - w_WB_B.cross(v_c_B);
  return nudot_c;
}

Vector6 RelativeVelocity(const BodyState& body, const CurrentState& current) {
  return body.nu - CurrentVelocityInBody(body.R_WB, current);
}

Vector6 CurrentAccelerationWrench(const HydroParams& params, const HydroEnvironment& env,
                                  const BodyState& body, const CurrentState& current) {
  const Vector6 nudot_c = CurrentVelocityRateInBody(body.R_WB, body.nu.tail<3>(), current);
  // Added-mass part: M_A nu_r_dot = M_A nu_dot - M_A nudot_c (Fossen 2011, Sec. 8.3).
  Vector6 wrench = params.added_mass_diag.cwiseProduct(nudot_c);
  // Froude-Krylov part: rho V a_c at the centre of buoyancy (a_c = inertial water acceleration).
  const Eigen::Vector3d f_fk_B =
      env.rho_water * params.volume * (body.R_WB.transpose() * current.a_WC_W);
  wrench.head<3>() += f_fk_B;
  wrench.tail<3>() += params.r_BB_B.cross(f_fk_B);
  return wrench;
}

Vector6 TotalHydroWrench(const HydroParams& params, const HydroEnvironment& env,
                         const BodyState& body, const CurrentState& current) {
  const Vector6 nu_r = RelativeVelocity(body, current);
  return RestoringWrench(params, env, body.R_WB) + DampingWrench(params, nu_r) +
         AddedMassCoriolisWrench(params, nu_r) +
         CurrentAccelerationWrench(params, env, body, current);
}

AddedMassFolding FoldAddedMass(const HydroParams& params) {
  ValidateHydroParams(params);
  if (params.r_BG_B.norm() > kFoldOriginTolerance_m) {
    throw std::invalid_argument(
        "FoldAddedMass: HydroParams.r_BG_B = " + Describe(params.r_BG_B) +
        " m; the folding needs the body origin at the centre of gravity (r_BG_B = 0). Move the "
        "origin to G and give r_BB_B and the added-mass/damping coefficients about it.");
  }
  const Eigen::Vector3d a11 = params.added_mass_diag.head<3>();
  const double a_max = a11.maxCoeff();
  AddedMassFolding folding;
  folding.mass_sim = params.mass + a_max;
  folding.inertia_sim_G = params.inertia_diag_G + params.added_mass_diag.tail<3>();
  folding.residual_added_mass_B = a11 - Eigen::Vector3d::Constant(a_max);
  return folding;
}

Vector6 FoldedHydroWrench(const HydroParams& params, const HydroEnvironment& env,
                          const AddedMassFolding& folding, const BodyState& body,
                          const CurrentState& current, const Eigen::Vector3d& a_WB_B_lagged) {
  const Vector6 nu_r = RelativeVelocity(body, current);
  const Eigen::Vector3d v = body.nu.head<3>();
  const Eigen::Vector3d w = body.nu.tail<3>();
  const Eigen::Vector3d v_r = nu_r.head<3>();
  const Eigen::Vector3d a11_v_r = params.added_mass_diag.head<3>().cwiseProduct(v_r);
  const double folded_mass = folding.mass_sim - params.mass;  // = max(Xu', Yv', Zw')
  // Body-frame derivative of v from the inertial acceleration: a = vdot + w x v.
  const Eigen::Vector3d vdot_lagged = a_WB_B_lagged - w.cross(v);

  Vector6 added = Vector6::Zero();
  // Residual of -M_A nu_dot that the scalar folded mass cannot carry (dA <= 0 per axis).
  added.head<3>() = -folding.residual_added_mass_B.cwiseProduct(vdot_lagged);
  // -C_A(nu_r) nu_r linear part is (A11 v_r) x w; the engine already applies
  // -(folded_mass) w x v through m_sim (vdot + w x v): add it back.
  added.head<3>() += a11_v_r.cross(w) + folded_mass * w.cross(v);
  // -C_A(nu_r) nu_r angular part minus the engine's gyroscopic -(w x A22 w): the Munk moment.
  added.tail<3>() = a11_v_r.cross(v_r);

  return RestoringWrench(params, env, body.R_WB) + DampingWrench(params, nu_r) + added +
         CurrentAccelerationWrench(params, env, body, current);
}

double TerminalHeaveSpeed(const HydroParams& params, const HydroEnvironment& env) {
  ValidateHydroParams(params);
  const double net_up_N = NetBuoyancy(params, env);
  if (net_up_N == 0.0) {
    return 0.0;
  }
  const double force_N = std::abs(net_up_N);
  const double lin = params.linear_damping[2];
  const double quad = params.quadratic_damping[2];
  if (lin == 0.0 && quad == 0.0) {
    std::ostringstream out;
    out << "TerminalHeaveSpeed: net buoyancy " << net_up_N
        << " N but linear_damping[2] and quadratic_damping[2] are both 0: no finite terminal "
           "speed";
    throw std::invalid_argument(out.str());
  }
  // quad s^2 + lin s - F = 0, s >= 0: s = 2F / (lin + sqrt(lin^2 + 4 quad F)).
  const double speed = 2.0 * force_N / (lin + std::sqrt(lin * lin + 4.0 * quad * force_N));
  // Positive buoyancy rises: NED heave velocity is negative.
  return net_up_N > 0.0 ? -speed : speed;
}

}  // namespace uvms::plant
