#include "uvms/nav/nav_filter_config.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace uvms::nav {
namespace {

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("NavFilterConfig: ") + name + " is not finite");
  }
}

void RequirePositive(double value, const char* name) {
  RequireFinite(value, name);
  if (!(value > 0.0)) {
    throw std::invalid_argument(std::string("NavFilterConfig: ") + name + " = " +
                                std::to_string(value) + " must be > 0");
  }
}

void RequireNonNegative(double value, const char* name) {
  RequireFinite(value, name);
  if (value < 0.0) {
    throw std::invalid_argument(std::string("NavFilterConfig: ") + name + " = " +
                                std::to_string(value) + " must be >= 0");
  }
}

}  // namespace

Eigen::Vector3d DvlBeamDirection(const sensors::DvlSpec& dvl, int j) {
  constexpr double kHalfPi = 1.5707963267948966192313216916398;
  const double azimuth = dvl.beam_azimuth0_rad + kHalfPi * j;
  const double s = std::sin(dvl.beam_angle_rad);
  return Eigen::Vector3d(s * std::cos(azimuth), s * std::sin(azimuth),
                         std::cos(dvl.beam_angle_rad));
}

Eigen::Matrix3d DvlVelocityCovariance(const sensors::DvlSpec& dvl) {
  Eigen::Matrix<double, sensors::DvlSample::kBeams, 3> A;
  for (int j = 0; j < sensors::DvlSample::kBeams; ++j) A.row(j) = DvlBeamDirection(dvl, j);
  const Eigen::Matrix3d AtA = A.transpose() * A;
  const double var = dvl.beam_velocity_noise_m_s * dvl.beam_velocity_noise_m_s;
  return var * AtA.inverse();
}

NavFilterConfig MakeNavFilterConfig(const sensors::SensorSuiteSpec& spec, double gravity_m_s2) {
  NavFilterConfig c;
  c.gravity_m_s2 = gravity_m_s2;
  c.accel_noise_density = spec.imu.accel_noise_density;
  c.gyro_noise_density = spec.imu.gyro_noise_density;
  c.accel_bias_walk = spec.imu.accel_bias_walk;
  c.gyro_bias_walk = spec.imu.gyro_bias_walk;
  c.dvl_velocity_cov_B = DvlVelocityCovariance(spec.dvl);
  c.dvl_scale_error_std = spec.dvl.scale_factor_error_std;
  c.depth_sigma_m = spec.depth.noise_m;
  c.ahrs_roll_pitch_sigma_rad = spec.ahrs.roll_pitch_noise_rad;
  c.ahrs_heading_sigma_rad = spec.ahrs.heading_noise_rad;
  c.usbl_sigma_floor_m = spec.usbl.noise_floor_m;
  // A zero turn-on bias is known exactly; a tiny sigma keeps P positive definite.
  c.init_accel_bias_sigma_m_s2 = std::max(spec.imu.accel_turn_on_bias_std, 1e-6);
  c.init_gyro_bias_sigma_rad_s = std::max(spec.imu.gyro_turn_on_bias_std, 1e-7);
  ValidateNavFilterConfig(c);
  return c;
}

void ValidateNavFilterConfig(const NavFilterConfig& c) {
  RequirePositive(c.gravity_m_s2, "gravity_m_s2");
  RequirePositive(c.accel_noise_density, "accel_noise_density");
  RequirePositive(c.gyro_noise_density, "gyro_noise_density");
  RequireNonNegative(c.accel_bias_walk, "accel_bias_walk");
  RequireNonNegative(c.gyro_bias_walk, "gyro_bias_walk");
  if (!c.dvl_velocity_cov_B.allFinite()) {
    throw std::invalid_argument("NavFilterConfig: dvl_velocity_cov_B is not finite");
  }
  const Eigen::Matrix3d sym = 0.5 * (c.dvl_velocity_cov_B + c.dvl_velocity_cov_B.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym);
  if (eig.eigenvalues().minCoeff() <= 0.0 && c.dvl_velocity_sigma_floor_m_s <= 0.0) {
    throw std::invalid_argument(
        "NavFilterConfig: dvl_velocity_cov_B must be positive definite (or set "
        "dvl_velocity_sigma_floor_m_s > 0)");
  }
  RequireNonNegative(c.dvl_velocity_sigma_floor_m_s, "dvl_velocity_sigma_floor_m_s");
  RequireNonNegative(c.dvl_scale_error_std, "dvl_scale_error_std");
  RequirePositive(c.depth_sigma_m, "depth_sigma_m");
  RequirePositive(c.ahrs_roll_pitch_sigma_rad, "ahrs_roll_pitch_sigma_rad");
  RequirePositive(c.ahrs_heading_sigma_rad, "ahrs_heading_sigma_rad");
  RequirePositive(c.usbl_sigma_floor_m, "usbl_sigma_floor_m");
  RequirePositive(c.init_velocity_sigma_m_s, "init_velocity_sigma_m_s");
  RequirePositive(c.init_accel_bias_sigma_m_s2, "init_accel_bias_sigma_m_s2");
  RequirePositive(c.init_gyro_bias_sigma_rad_s, "init_gyro_bias_sigma_rad_s");
  // Gates may be +inf (no gating), never NaN or <= 0.
  for (const auto& [value, name] : {std::pair{c.gate_dvl, "gate_dvl"},
                                    std::pair{c.gate_depth, "gate_depth"},
                                    std::pair{c.gate_ahrs, "gate_ahrs"},
                                    std::pair{c.gate_usbl, "gate_usbl"}}) {
    if (std::isnan(value) || !(value > 0.0)) {
      throw std::invalid_argument(std::string("NavFilterConfig: ") + name + " must be > 0");
    }
  }
  RequireNonNegative(c.history_s, "history_s");
  RequirePositive(c.dead_reckoning_after_s, "dead_reckoning_after_s");
}

}  // namespace uvms::nav
