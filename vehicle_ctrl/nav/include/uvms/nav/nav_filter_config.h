#pragma once
/// @file
/// Configuration of the onboard navigation filter (nav_filter.h): process noise, measurement
/// noise, initial covariances, innovation gates and the late-fix history. Built from the raw
/// sensor specs (common/include/uvms/common/sensor_samples.h) by MakeNavFilterConfig, or by hand.
/// docs/NAVIGATION.md, "The onboard navigation filter", gives the equations.
#include <Eigen/Core>

#include "uvms/common/sensor_samples.h"

namespace uvms::nav {

/// Chi-square quantiles at 99.9 % (the default innovation gates).
inline constexpr double kChi2Gate1Dof = 10.83;
inline constexpr double kChi2Gate3Dof = 16.27;

struct NavFilterConfig {
  /// Magnitude of gravity; g_W = (0, 0, +gravity) in NED [m/s^2].
  double gravity_m_s2 = 9.81;

  // ---- process noise (IMU), continuous-time densities -------------------------------------
  double accel_noise_density = 4.0e-3;  ///< white noise of the specific force [m/s^2/sqrt(Hz)]
  double gyro_noise_density = 3.4e-4;   ///< white noise of the angular rate [rad/s/sqrt(Hz)]
  double accel_bias_walk = 6.0e-3;      ///< accel bias random walk [m/s^3/sqrt(Hz)]
  double gyro_bias_walk = 3.9e-5;       ///< gyro bias random walk [rad/s^2/sqrt(Hz)]

  // ---- measurement noise -------------------------------------------------------------------
  /// Covariance of the DVL's bottom-track velocity v_WB_B, in B [m^2/s^2]: sigma_beam^2
  /// (A^T A)^-1 for the beam directions A (the least-squares solution of the 4 beams).
  Eigen::Matrix3d dvl_velocity_cov_B = Eigen::Matrix3d::Identity() * 1e-5;
  /// Floor on each axis' DVL velocity standard deviation (e.g. for an uncalibrated scale
  /// error); 0: none [m/s].
  double dvl_velocity_sigma_floor_m_s = 0.0;
  /// Relative DVL scale error: adds (scale * |v_B,i|)^2 to axis i's variance; 0: none [-].
  double dvl_scale_error_std = 0.0;
  double depth_sigma_m = 0.01;                    ///< depth white noise [m]
  double ahrs_roll_pitch_sigma_rad = 0.0035;      ///< roll and pitch white noise [rad]
  double ahrs_heading_sigma_rad = 0.0087;         ///< heading white noise [rad]
  /// Each USBL fix uses its own stated sigma_m per axis; this floor applies if it is smaller
  /// (or missing, <= 0) [m].
  double usbl_sigma_floor_m = 0.02;

  // ---- initial uncertainty (automatic initialisation) --------------------------------------
  /// Standard deviation of the initial velocity when no valid DVL sample is available at
  /// initialisation (the velocity is then zero) [m/s].
  double init_velocity_sigma_m_s = 1.0;
  double init_accel_bias_sigma_m_s2 = 1e-3;  ///< [m/s^2]
  double init_gyro_bias_sigma_rad_s = 1e-4;  ///< [rad/s]

  // ---- innovation gates: reject if the normalised innovation squared exceeds -----------------
  double gate_dvl = kChi2Gate3Dof;
  double gate_depth = kChi2Gate1Dof;
  double gate_ahrs = kChi2Gate3Dof;
  double gate_usbl = kChi2Gate3Dof;

  // ---- initialisation --------------------------------------------------------------------
  /// true: initialise from the first AHRS sample and USBL fix (NavFilter::AddUsbl etc.);
  /// false: only NavFilter::Initialize starts the filter (earlier aiding samples are dropped).
  bool auto_initialise = true;

  // ---- time handling -------------------------------------------------------------------------
  /// How far back the filter keeps its history to apply late USBL fixes at their measurement
  /// time [s]. A fix older than the history is rejected (counted as too late).
  double history_s = 5.0;
  /// true: apply a late fix at its arrival time as if measured then (the naive method, for
  /// comparison); false (default): at its measurement time, re-propagating the history.
  bool apply_late_fixes_at_arrival = false;
  /// NavHealth::dead_reckoning is set when no USBL fix was accepted for longer than this [s].
  double dead_reckoning_after_s = 10.0;
};

/// A config from the sensor specs: IMU densities and bias walks; the DVL velocity covariance
/// from the beam geometry and beam noise (and the scale error std as dvl_scale_error_std);
/// depth, AHRS noise; initial bias sigmas from the IMU's turn-on bias std (a small floor if 0).
/// The depth offset and the AHRS heading bias are not modelled (the filter assumes calibrated
/// sensors). @p gravity_m_s2 from the water config.
NavFilterConfig MakeNavFilterConfig(const sensors::SensorSuiteSpec& spec, double gravity_m_s2);

/// sigma^2 (A^T A)^-1 for the DVL's Janus beams (unit vectors at beam_angle_rad from +z_B,
/// azimuths beam_azimuth0_rad + j pi/2): the covariance of the least-squares body velocity [m^2/s^2].
Eigen::Matrix3d DvlVelocityCovariance(const sensors::DvlSpec& dvl);

/// Unit direction (in B) of DVL beam j (0..3) of @p dvl.
Eigen::Vector3d DvlBeamDirection(const sensors::DvlSpec& dvl, int j);

/// Throws std::invalid_argument naming the first entry that is not finite or out of range.
void ValidateNavFilterConfig(const NavFilterConfig& config);

}  // namespace uvms::nav
