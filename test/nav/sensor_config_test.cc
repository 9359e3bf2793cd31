/// LoadSensorSuite: a full good config (units converted), defaults for absent keys, a bad
/// value and an unknown key (the errors name the file and the key).
#include "uvms/config/sensor_config.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace uvms::config {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const char* kGood = R"(
sensors:
  imu: {rate_hz: 100, gyro_noise_density: 1.0e-4, gyro_bias_walk: 2.0e-5,
        gyro_turn_on_bias_std: 1.0e-3, accel_noise_density: 2.0e-3, accel_bias_walk: 3.0e-3,
        accel_turn_on_bias_std: 0.02}
  dvl: {rate_hz: 5, beam_angle_deg: 30, beam_azimuth0_deg: 0, min_altitude_m: 0.1,
        max_altitude_m: 40, beam_velocity_noise_m_s: 0.003, scale_factor_error_std: 0.002,
        beam_dropout_prob: 0.05, range_noise_m: 0.02}
  depth: {rate_hz: 10, noise_m: 0.002, offset_m: -0.05}
  ahrs: {rate_hz: 20, roll_pitch_noise_deg: 0.1, heading_noise_deg: 0.5, heading_bias_std_deg: 2}
  usbl: {rate_hz: 0.5, transceiver_position_m: [1, 2, 0.5], noise_fraction_of_range: 0.005,
         noise_floor_m: 0.1, bias_std_m: 0.3, processing_latency_s: 0.4, dropout_prob: 0.1,
         outlier_prob: 0.02, outlier_magnitude_m: 5, max_range_m: 800}
)";

TEST(SensorConfig, GoodConfig) {
  const Node root = Node::LoadString(kGood, "good.yaml");
  const sensors::SensorSuiteSpec s = LoadSensorSuite(root["sensors"], 1480.0);
  EXPECT_EQ(s.imu.rate_hz, 100.0);
  EXPECT_EQ(s.imu.gyro_noise_density, 1.0e-4);
  EXPECT_EQ(s.imu.accel_turn_on_bias_std, 0.02);
  EXPECT_EQ(s.dvl.rate_hz, 5.0);
  EXPECT_NEAR(s.dvl.beam_angle_rad, 30 * kDeg, 1e-15);
  EXPECT_EQ(s.dvl.beam_azimuth0_rad, 0.0);
  EXPECT_EQ(s.dvl.max_altitude_m, 40.0);
  EXPECT_EQ(s.dvl.beam_dropout_prob, 0.05);
  EXPECT_EQ(s.dvl.range_noise_m, 0.02);
  EXPECT_EQ(s.depth.offset_m, -0.05);
  EXPECT_NEAR(s.ahrs.heading_bias_std_rad, 2 * kDeg, 1e-15);
  EXPECT_NEAR(s.ahrs.roll_pitch_noise_rad, 0.1 * kDeg, 1e-15);
  EXPECT_EQ(s.usbl.transceiver_p_W, Eigen::Vector3d(1, 2, 0.5));
  EXPECT_EQ(s.usbl.processing_latency_s, 0.4);
  EXPECT_EQ(s.usbl.max_range_m, 800.0);
  EXPECT_EQ(s.usbl.sound_speed_m_s, 1480.0);
}

TEST(SensorConfig, AbsentKeysKeepDefaults) {
  const Node root = Node::LoadString("sensors:\n  dvl: {rate_hz: 4}\n  nav: {rate_hz: 10}\n", "d.yaml");
  const sensors::SensorSuiteSpec s = LoadSensorSuite(root["sensors"], 1500.0);
  const sensors::SensorSuiteSpec d;
  EXPECT_EQ(s.dvl.rate_hz, 4.0);
  EXPECT_EQ(s.dvl.beam_angle_rad, d.dvl.beam_angle_rad);
  EXPECT_EQ(s.imu.gyro_bias_walk, d.imu.gyro_bias_walk);
  EXPECT_EQ(s.usbl.noise_fraction_of_range, d.usbl.noise_fraction_of_range);
  EXPECT_EQ(SensorSuiteKeys().size(), 5u);
}

std::string ErrorOf(const std::string& yaml) {
  try {
    LoadSensorSuite(Node::LoadString(yaml, "bad.yaml")["sensors"], 1500.0);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SensorConfig, BadValuesNameFileAndKey) {
  struct Case {
    const char* yaml;
    const char* key;
  };
  for (const Case& c : {Case{"sensors:\n  imu: {rate_hz: 0}\n", "sensors.imu.rate_hz"},
                        Case{"sensors:\n  dvl: {beam_dropout_prob: 1.5}\n", "sensors.dvl.beam_dropout_prob"},
                        Case{"sensors:\n  dvl: {beam_angle_deg: 90}\n", "sensors.dvl.beam_angle_deg"},
                        Case{"sensors:\n  dvl: {min_altitude_m: 5, max_altitude_m: 2}\n", "sensors.dvl.max_altitude_m"},
                        Case{"sensors:\n  usbl: {outlier_prob: -0.1}\n", "sensors.usbl.outlier_prob"},
                        Case{"sensors:\n  usbl: {transceiver_position_m: [1, 2]}\n", "sensors.usbl.transceiver_position_m"},
                        Case{"sensors:\n  depth: {noise_m: -1}\n", "sensors.depth.noise_m"},
                        Case{"sensors:\n  ahrs: {heading_noise_deg: abc}\n", "sensors.ahrs.heading_noise_deg"}}) {
    const std::string what = ErrorOf(c.yaml);
    EXPECT_NE(what.find("bad.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find(std::string("'") + c.key + "'"), std::string::npos) << c.key << ": " << what;
  }
  std::printf("[ figures  ] e.g. %s\n", ErrorOf("sensors:\n  imu: {rate_hz: 0}\n").c_str());
  EXPECT_THROW(LoadSensorSuite(Node::LoadString("sensors: {}\n")["sensors"], 0.0), std::invalid_argument);
}

TEST(SensorConfig, UnknownKeyRefused) {
  const std::string what = ErrorOf("sensors:\n  dvl: {rate_hz: 5, beam_angel_deg: 20}\n");
  std::printf("[ figures  ] %s\n", what.c_str());
  EXPECT_NE(what.find("bad.yaml:"), std::string::npos) << what;
  EXPECT_NE(what.find("'sensors.dvl.beam_angel_deg'"), std::string::npos) << what;
  EXPECT_NE(what.find("not known"), std::string::npos) << what;
}

}  // namespace
}  // namespace uvms::config
