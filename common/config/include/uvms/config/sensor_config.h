#pragma once
/// Loader of the raw sensor specs (uvms::sensors::SensorSuiteSpec) from a scenario's
/// `sensors:` map. Keys (each optional; an absent key keeps the struct's default):
///   imu:   {rate_hz, gyro_noise_density, gyro_bias_walk, gyro_turn_on_bias_std,
///           accel_noise_density, accel_bias_walk, accel_turn_on_bias_std}
///   dvl:   {rate_hz, beam_angle_deg, beam_azimuth0_deg, min_altitude_m, max_altitude_m,
///           beam_velocity_noise_m_s, scale_factor_error_std, beam_dropout_prob, range_noise_m}
///   depth: {rate_hz, noise_m, offset_m}
///   ahrs:  {rate_hz, roll_pitch_noise_deg, heading_noise_deg, heading_bias_std_deg}
///   usbl:  {rate_hz, transceiver_position_m, noise_fraction_of_range, noise_floor_m,
///           bias_std_m, processing_latency_s, dropout_prob, outlier_prob,
///           outlier_magnitude_m, max_range_m}
/// Angles in the file are degrees; the specs hold radians. Units are those of sensor_samples.h.
#include <string>
#include <vector>

#include "uvms/common/sensor_samples.h"
#include "uvms/config/config.h"

namespace uvms::config {

/// The sub-maps of `sensors:` that LoadSensorSuite reads ("imu", "dvl", "depth", "ahrs",
/// "usbl"): a loader that checks the keys of `sensors:` itself (plant_config.cc) adds these to
/// its allowed list. LoadSensorSuite checks the keys inside each sub-map, not of `sensors:`.
const std::vector<std::string>& SensorSuiteKeys();

/// Reads the sensor specs from `sensors_node` (the `sensors:` map).
/// Checks: every rate > 0; noise figures, walks, stds, latency and minimum altitude >= 0;
/// probabilities in [0, 1]; dvl.beam_angle_deg in (0, 90); dvl.beam_azimuth0_deg in
/// [-360, 360]; 0 <= dvl.min_altitude_m < dvl.max_altitude_m; usbl.max_range_m > 0;
/// depth.offset_m finite; usbl.transceiver_position_m three numbers. Unknown keys inside a
/// sub-map are refused.
/// @param sound_speed_m_s the water's sound speed [m/s] (> 0), copied into usbl.
/// @throws ConfigError naming the file, line and key of the offending value;
///         std::invalid_argument if sound_speed_m_s is not finite and > 0.
uvms::sensors::SensorSuiteSpec LoadSensorSuite(const Node& sensors_node, double sound_speed_m_s);

}  // namespace uvms::config
