#pragma once
/// AHRS / compass at the body origin, ZYX Euler angles of R_WB (R_WB = Rz(yaw) Ry(pitch) Rx(roll)):
///   roll_m    = roll  + roll_pitch_noise_rad * N(0,1)
///   pitch_m   = pitch + roll_pitch_noise_rad * N(0,1)
///   heading_m = wrap(yaw + b_h + heading_noise_rad * N(0,1)) in (-pi, pi]
///   b_h ~ N(0, heading_bias_std_rad^2) drawn once at construction (uncompensated magnetic
///   declination / deviation).
/// Roll and yaw are taken with atan2 and pitch with asin, so the model never throws near
/// +-90 deg pitch (there roll and yaw are not separable and their split is arbitrary).
///
/// Draw order (uvms::random::Gaussian seeded by `seed`): construction: heading bias (1 normal);
/// each Sample: roll noise, pitch noise, heading noise (3 normals).
#include <cstdint>

#include "uvms/common/random.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/plant/sensors/body_truth.h"

namespace uvms::plant::sensors {

class AhrsModel {
 public:
  /// @param spec rate_hz > 0, every std >= 0, all finite.
  /// @throws std::invalid_argument naming the field when a value is out of range.
  AhrsModel(const uvms::sensors::AhrsSpec& spec, uint64_t seed);

  /// One sample at truth.t (call once per period 1/rate_hz).
  uvms::sensors::AhrsSample Sample(const BodyTruth& truth);

  /// The heading bias drawn at construction [rad].
  double heading_bias() const { return heading_bias_; }
  const uvms::sensors::AhrsSpec& spec() const { return spec_; }

 private:
  uvms::sensors::AhrsSpec spec_;
  uvms::random::Gaussian rng_;
  double heading_bias_ = 0.0;
};

}  // namespace uvms::plant::sensors
