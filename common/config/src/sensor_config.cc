#include "uvms/config/sensor_config.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace uvms::config {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Readers of an optional key: the value (checked) when present, else `fallback`.
double Positive(const Node& n, const std::string& key, double fallback, const std::string& unit) {
  return n.Has(key) ? n[key].AsPositive(unit) : fallback;
}
double NonNegative(const Node& n, const std::string& key, double fallback,
                   const std::string& unit) {
  return n.Has(key) ? n[key].AsNonNegative(unit) : fallback;
}
double InRange(const Node& n, const std::string& key, double fallback, double lo, double hi,
               const std::string& unit) {
  return n.Has(key) ? n[key].AsInRange(lo, hi, unit) : fallback;
}
double Number(const Node& n, const std::string& key, double fallback) {
  return n.Has(key) ? n[key].AsDouble() : fallback;
}

void LoadImu(const Node& n, uvms::sensors::ImuSpec& s) {
  n.CheckKeys({"rate_hz", "gyro_noise_density", "gyro_bias_walk", "gyro_turn_on_bias_std",
               "accel_noise_density", "accel_bias_walk", "accel_turn_on_bias_std"});
  s.rate_hz = Positive(n, "rate_hz", s.rate_hz, "[Hz]");
  s.gyro_noise_density = NonNegative(n, "gyro_noise_density", s.gyro_noise_density, "[rad/s/sqrt(Hz)]");
  s.gyro_bias_walk = NonNegative(n, "gyro_bias_walk", s.gyro_bias_walk, "[rad/s/sqrt(s)]");
  s.gyro_turn_on_bias_std = NonNegative(n, "gyro_turn_on_bias_std", s.gyro_turn_on_bias_std, "[rad/s]");
  s.accel_noise_density = NonNegative(n, "accel_noise_density", s.accel_noise_density, "[m/s^2/sqrt(Hz)]");
  s.accel_bias_walk = NonNegative(n, "accel_bias_walk", s.accel_bias_walk, "[m/s^2/sqrt(s)]");
  s.accel_turn_on_bias_std = NonNegative(n, "accel_turn_on_bias_std", s.accel_turn_on_bias_std, "[m/s^2]");
}

void LoadDvl(const Node& n, uvms::sensors::DvlSpec& s) {
  n.CheckKeys({"rate_hz", "beam_angle_deg", "beam_azimuth0_deg", "min_altitude_m",
               "max_altitude_m", "beam_velocity_noise_m_s", "scale_factor_error_std",
               "beam_dropout_prob", "range_noise_m"});
  s.rate_hz = Positive(n, "rate_hz", s.rate_hz, "[Hz]");
  if (n.Has("beam_angle_deg")) {
    const Node a = n["beam_angle_deg"];
    const double deg = a.AsInRange(0.0, 90.0, "[deg]");
    if (!(deg > 0.0 && deg < 90.0)) a.Fail("a number in (0, 90) [deg] (a Janus angle from the vertical)");
    s.beam_angle_rad = deg * kDegToRad;
  }
  if (n.Has("beam_azimuth0_deg")) {
    s.beam_azimuth0_rad = n["beam_azimuth0_deg"].AsInRange(-360.0, 360.0, "[deg]") * kDegToRad;
  }
  s.min_altitude_m = NonNegative(n, "min_altitude_m", s.min_altitude_m, "[m]");
  s.max_altitude_m = Positive(n, "max_altitude_m", s.max_altitude_m, "[m]");
  if (!(s.max_altitude_m > s.min_altitude_m)) {
    std::ostringstream os;
    os << "a number > dvl.min_altitude_m = " << s.min_altitude_m << " [m]";
    (n.Has("max_altitude_m") ? n["max_altitude_m"] : n["min_altitude_m"]).Fail(os.str());
  }
  s.beam_velocity_noise_m_s = NonNegative(n, "beam_velocity_noise_m_s", s.beam_velocity_noise_m_s, "[m/s]");
  s.scale_factor_error_std = NonNegative(n, "scale_factor_error_std", s.scale_factor_error_std, "[-]");
  s.beam_dropout_prob = InRange(n, "beam_dropout_prob", s.beam_dropout_prob, 0.0, 1.0, "(a probability)");
  s.range_noise_m = NonNegative(n, "range_noise_m", s.range_noise_m, "[m]");
}

void LoadDepth(const Node& n, uvms::sensors::DepthSpec& s) {
  n.CheckKeys({"rate_hz", "noise_m", "offset_m"});
  s.rate_hz = Positive(n, "rate_hz", s.rate_hz, "[Hz]");
  s.noise_m = NonNegative(n, "noise_m", s.noise_m, "[m]");
  s.offset_m = Number(n, "offset_m", s.offset_m);
}

void LoadAhrs(const Node& n, uvms::sensors::AhrsSpec& s) {
  n.CheckKeys({"rate_hz", "roll_pitch_noise_deg", "heading_noise_deg", "heading_bias_std_deg"});
  s.rate_hz = Positive(n, "rate_hz", s.rate_hz, "[Hz]");
  if (n.Has("roll_pitch_noise_deg")) {
    s.roll_pitch_noise_rad = n["roll_pitch_noise_deg"].AsNonNegative("[deg]") * kDegToRad;
  }
  if (n.Has("heading_noise_deg")) {
    s.heading_noise_rad = n["heading_noise_deg"].AsNonNegative("[deg]") * kDegToRad;
  }
  if (n.Has("heading_bias_std_deg")) {
    s.heading_bias_std_rad = n["heading_bias_std_deg"].AsNonNegative("[deg]") * kDegToRad;
  }
}

void LoadUsbl(const Node& n, uvms::sensors::UsblSpec& s) {
  n.CheckKeys({"rate_hz", "transceiver_position_m", "noise_fraction_of_range", "noise_floor_m",
               "bias_std_m", "processing_latency_s", "dropout_prob", "outlier_prob",
               "outlier_magnitude_m", "max_range_m"});
  s.rate_hz = Positive(n, "rate_hz", s.rate_hz, "[Hz]");
  if (n.Has("transceiver_position_m")) s.transceiver_p_W = n["transceiver_position_m"].AsVector3();
  s.noise_fraction_of_range = NonNegative(n, "noise_fraction_of_range", s.noise_fraction_of_range, "[-]");
  s.noise_floor_m = NonNegative(n, "noise_floor_m", s.noise_floor_m, "[m]");
  s.bias_std_m = NonNegative(n, "bias_std_m", s.bias_std_m, "[m]");
  s.processing_latency_s = NonNegative(n, "processing_latency_s", s.processing_latency_s, "[s]");
  s.dropout_prob = InRange(n, "dropout_prob", s.dropout_prob, 0.0, 1.0, "(a probability)");
  s.outlier_prob = InRange(n, "outlier_prob", s.outlier_prob, 0.0, 1.0, "(a probability)");
  s.outlier_magnitude_m = NonNegative(n, "outlier_magnitude_m", s.outlier_magnitude_m, "[m]");
  s.max_range_m = Positive(n, "max_range_m", s.max_range_m, "[m]");
}

}  // namespace

const std::vector<std::string>& SensorSuiteKeys() {
  static const std::vector<std::string> keys = {"imu", "dvl", "depth", "ahrs", "usbl"};
  return keys;
}

uvms::sensors::SensorSuiteSpec LoadSensorSuite(const Node& sensors_node, double sound_speed_m_s) {
  if (!std::isfinite(sound_speed_m_s) || !(sound_speed_m_s > 0.0)) {
    std::ostringstream os;
    os << "LoadSensorSuite sound_speed_m_s: must be finite and > 0, got " << sound_speed_m_s;
    throw std::invalid_argument(os.str());
  }
  if (!sensors_node.IsMap()) sensors_node.Fail("a map of sensors");
  uvms::sensors::SensorSuiteSpec spec;
  if (sensors_node.Has("imu")) LoadImu(sensors_node["imu"], spec.imu);
  if (sensors_node.Has("dvl")) LoadDvl(sensors_node["dvl"], spec.dvl);
  if (sensors_node.Has("depth")) LoadDepth(sensors_node["depth"], spec.depth);
  if (sensors_node.Has("ahrs")) LoadAhrs(sensors_node["ahrs"], spec.ahrs);
  if (sensors_node.Has("usbl")) LoadUsbl(sensors_node["usbl"], spec.usbl);
  spec.usbl.sound_speed_m_s = sound_speed_m_s;
  return spec;
}

}  // namespace uvms::config
