#pragma once
/// Raw onboard sensor samples and the specifications of the sensor models that produce them.
/// Eigen only: shared by the plant's sensor models (plant_sim/sensors, which produce samples
/// from the truth) and the onboard navigation filter (vehicle_ctrl/nav, which consumes them),
/// and converted to and from the bus types in common/bus only.
///
/// Frames: W is NED (z down = depth); B is the vehicle body frame (x forward, y starboard,
/// z down, origin at the hull's centre of gravity). Every sensor here is mounted at the body
/// origin with its axes along B unless its spec says otherwise. Times are simulation seconds.
#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace uvms::sensors {

// ---------------------------------------------------------------------------------------------
// Samples (what a sensor outputs)
// ---------------------------------------------------------------------------------------------

/// One IMU sample: specific force f_B = R_WB^T (a_WB_W - g_W) and angular rate w_WB_B, both
/// with white noise and biases, in the IMU frame (= B).
struct ImuSample {
  double t = 0.0;                              ///< sample time [s]
  Eigen::Vector3d specific_force_B = Eigen::Vector3d::Zero();  ///< [m/s^2]
  Eigen::Vector3d angular_rate_B = Eigen::Vector3d::Zero();    ///< [rad/s]
  bool valid = true;
};

/// One DVL bottom-track sample (Janus 4-beam). Beam j points along unit vector b_j (in B); its
/// range is measured along the beam to the first surface (seabed or obstacle) and its radial
/// velocity is b_j . v_B (the vehicle's velocity over the static ground, seen along the beam).
struct DvlSample {
  static constexpr int kBeams = 4;
  double t = 0.0;                                   ///< sample time [s]
  std::array<double, kBeams> beam_range_m{};         ///< range along beam j, -1 if no return [m]
  std::array<double, kBeams> beam_velocity_m_s{};    ///< radial velocity along beam j [m/s]
  std::array<bool, kBeams> beam_valid{};             ///< beam j has a return in the lock window
  Eigen::Vector3d velocity_B = Eigen::Vector3d::Zero();  ///< bottom-track velocity v_WB_B [m/s]
  bool valid = false;   ///< true: >= 3 beams locked, velocity_B solved from them
  double altitude_m = -1.0;  ///< vertical distance to the bottom from the locked beams, -1 if none [m]
};

/// One pressure-depth sample: depth of the sensor (z of W) [m].
struct DepthSample {
  double t = 0.0;
  double depth_m = 0.0;
  bool valid = true;
};

/// One AHRS / compass sample: roll and pitch (from gravity) and heading (magnetic, bias
/// included), ZYX convention [rad].
struct AhrsSample {
  double t = 0.0;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  bool valid = true;
};

/// One USBL fix: the vehicle's position in W measured by the surface transceiver at
/// `t_measured` and delivered to the vehicle at `t_delivered` (acoustic travel time + processing).
struct UsblFix {
  double t_measured = 0.0;   ///< when the acoustic ping reached the vehicle [s]
  double t_delivered = 0.0;  ///< when the fix arrives on the vehicle's bus [s]
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< fixed position of the body origin [m]
  double slant_range_m = 0.0;    ///< transceiver to vehicle range, as measured [m]
  double sigma_m = 0.0;          ///< the transceiver's stated 1-sigma accuracy of this fix [m]
  bool valid = true;
};

// ---------------------------------------------------------------------------------------------
// Specifications (config keys under `sensors:`; docs/NAVIGATION.md gives each grade's sources)
// ---------------------------------------------------------------------------------------------

struct ImuSpec {
  double rate_hz = 200.0;
  double gyro_noise_density = 3.4e-4;      ///< angle random walk [rad/s/sqrt(Hz)]
  double gyro_bias_walk = 3.9e-5;          ///< bias random walk [rad/s^2/sqrt(Hz)] (rad/s per sqrt(s))
  double gyro_turn_on_bias_std = 0.0;      ///< 1-sigma of the constant bias drawn at start [rad/s]
  double accel_noise_density = 4.0e-3;     ///< velocity random walk [m/s^2/sqrt(Hz)]
  double accel_bias_walk = 6.0e-3;         ///< bias random walk [m/s^3/sqrt(Hz)] (m/s^2 per sqrt(s))
  double accel_turn_on_bias_std = 0.0;     ///< [m/s^2]
};

struct DvlSpec {
  double rate_hz = 10.0;
  double beam_angle_rad = 0.3927;          ///< Janus angle of each beam from +z_B (22.5 deg)
  double beam_azimuth0_rad = 0.7854;       ///< azimuth of beam 0 about +z_B from +x_B; beams 90 deg apart
  double min_altitude_m = 0.05;            ///< a beam range below this: no lock on that beam [m]
  double max_altitude_m = 50.0;            ///< a beam range above this (or no hit): no return [m]
  double beam_velocity_noise_m_s = 0.001;  ///< white noise of each beam's radial velocity [m/s]
  double scale_factor_error_std = 0.0;     ///< 1-sigma of the constant scale error drawn at start [-]
  double beam_dropout_prob = 0.0;          ///< chance that a beam with a return drops anyway [-]
  double range_noise_m = 0.0;              ///< white noise on each beam's range [m]
};

struct DepthSpec {
  double rate_hz = 20.0;
  double noise_m = 0.01;                   ///< white noise [m]
  double offset_m = 0.0;                   ///< constant offset (uncorrected zero) [m]
};

struct AhrsSpec {
  double rate_hz = 10.0;
  double roll_pitch_noise_rad = 0.0035;    ///< white noise of roll and pitch [rad]
  double heading_noise_rad = 0.0087;       ///< white noise of heading [rad]
  double heading_bias_std_rad = 0.0;       ///< 1-sigma of the constant heading bias drawn at start [rad]
};

struct UsblSpec {
  double rate_hz = 1.0;                    ///< ping rate [Hz]
  Eigen::Vector3d transceiver_p_W = Eigen::Vector3d::Zero();  ///< surface transceiver [m]
  double noise_fraction_of_range = 0.01;   ///< 1-sigma per axis as a fraction of slant range [-]
  double noise_floor_m = 0.02;             ///< 1-sigma per axis at zero range [m]
  double bias_std_m = 0.0;                 ///< 1-sigma per axis of a constant bias drawn at start [m]
  double processing_latency_s = 0.2;       ///< added to range / sound speed [s]
  double sound_speed_m_s = 1500.0;         ///< from the water config [m/s]
  double dropout_prob = 0.0;               ///< chance that a ping gives no fix [-]
  double outlier_prob = 0.0;               ///< chance that a fix is an outlier [-]
  double outlier_magnitude_m = 2.0;        ///< 1-sigma per axis of an outlier's extra error [m]
  double max_range_m = 1000.0;             ///< no fix beyond this slant range [m]
};

/// Every raw sensor of one vehicle.
struct SensorSuiteSpec {
  ImuSpec imu;
  DvlSpec dvl;
  DepthSpec depth;
  AhrsSpec ahrs;
  UsblSpec usbl;
};

}  // namespace uvms::sensors
