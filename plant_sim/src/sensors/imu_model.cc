#include "uvms/plant/sensors/imu_model.h"

#include <cmath>

#include "spec_check.h"

namespace uvms::plant::sensors {

ImuModel::ImuModel(const uvms::sensors::ImuSpec& spec, double gravity_m_s2, uint64_t seed)
    : spec_(spec), g_W_(0.0, 0.0, gravity_m_s2), rng_(seed) {
  detail::RequirePositive("imu.rate_hz", spec.rate_hz);
  detail::RequirePositive("imu gravity_m_s2", gravity_m_s2);
  detail::RequireNonNegative("imu.gyro_noise_density", spec.gyro_noise_density);
  detail::RequireNonNegative("imu.gyro_bias_walk", spec.gyro_bias_walk);
  detail::RequireNonNegative("imu.gyro_turn_on_bias_std", spec.gyro_turn_on_bias_std);
  detail::RequireNonNegative("imu.accel_noise_density", spec.accel_noise_density);
  detail::RequireNonNegative("imu.accel_bias_walk", spec.accel_bias_walk);
  detail::RequireNonNegative("imu.accel_turn_on_bias_std", spec.accel_turn_on_bias_std);
  const double sqrt_rate = std::sqrt(spec.rate_hz);
  gyro_noise_std_ = spec.gyro_noise_density * sqrt_rate;
  accel_noise_std_ = spec.accel_noise_density * sqrt_rate;
  gyro_walk_step_ = spec.gyro_bias_walk / sqrt_rate;
  accel_walk_step_ = spec.accel_bias_walk / sqrt_rate;
  gyro_bias_ = spec.gyro_turn_on_bias_std * rng_.Vec(1.0);
  accel_bias_ = spec.accel_turn_on_bias_std * rng_.Vec(1.0);
}

Eigen::Vector3d ImuModel::TrueSpecificForce(const BodyTruth& truth) const {
  return truth.R_WB.transpose() * (truth.a_WB_W - g_W_);
}

uvms::sensors::ImuSample ImuModel::Sample(const BodyTruth& truth) {
  gyro_bias_ += gyro_walk_step_ * rng_.Vec(1.0);
  accel_bias_ += accel_walk_step_ * rng_.Vec(1.0);
  const Eigen::Vector3d gyro_noise = gyro_noise_std_ * rng_.Vec(1.0);
  const Eigen::Vector3d accel_noise = accel_noise_std_ * rng_.Vec(1.0);
  uvms::sensors::ImuSample s;
  s.t = truth.t;
  s.angular_rate_B = truth.w_WB_B + gyro_bias_ + gyro_noise;
  s.specific_force_B = TrueSpecificForce(truth) + accel_bias_ + accel_noise;
  s.valid = true;
  return s;
}

}  // namespace uvms::plant::sensors
