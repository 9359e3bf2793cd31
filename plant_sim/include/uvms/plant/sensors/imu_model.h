#pragma once
/// Strapdown IMU (3-axis gyro + 3-axis accelerometer) at the body origin, axes along B.
///
///   f_meas = R_WB^T (a_WB_W - g_W) + b_a + n_a,   g_W = (0, 0, +g) (NED, z down)
///   w_meas = w_WB_B + b_g + n_g
///   n ~ N(0, (noise_density * sqrt(rate_hz))^2) per axis per sample (the discrete equivalent
///     of a continuous white-noise density sampled at rate_hz)
///   b = b_turn_on + b_walk;  b_turn_on ~ N(0, turn_on_bias_std^2) drawn once at construction;
///   b_walk += bias_walk * sqrt(1 / rate_hz) * N(0, 1) per axis at every sample, before the
///     sample is formed (so the first sample already carries one walk step).
///
/// At rest and level, f_meas = (0, 0, -g) + noise: the accelerometer feels the support force.
///
/// Draw order (uvms::random::Gaussian seeded by the constructor's `seed`; every draw is a unit
/// normal scaled by its std, so the number of draws never depends on the spec's values):
///   construction: gyro turn-on bias x, y, z; accel turn-on bias x, y, z (6 draws);
///   each Sample:  gyro walk x, y, z; accel walk x, y, z; gyro noise x, y, z;
///                 accel noise x, y, z (12 draws).
#include <cstdint>

#include <Eigen/Core>

#include "uvms/common/random.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/plant/sensors/body_truth.h"

namespace uvms::plant::sensors {

class ImuModel {
 public:
  /// @param spec the IMU's figures (rate_hz > 0, every std/density/walk >= 0 and finite).
  /// @param gravity_m_s2 g [m/s^2], finite and > 0 (the water config's gravity).
  /// @param seed the IMU's own stream (e.g. MixSeed(scenario_seed, vehicle, sensor_id)).
  /// @throws std::invalid_argument naming the field when a value is out of range.
  ImuModel(const uvms::sensors::ImuSpec& spec, double gravity_m_s2, uint64_t seed);

  /// One sample at truth.t: advances the bias walks by one period 1/rate_hz, then measures.
  /// Call it once per sample period. Deterministic in (spec, g, seed, sequence of truths).
  uvms::sensors::ImuSample Sample(const BodyTruth& truth);

  /// The specific force without noise or bias, R_WB^T (a_WB_W - g_W) [m/s^2].
  Eigen::Vector3d TrueSpecificForce(const BodyTruth& truth) const;

  /// Current total gyro bias (turn-on + walk), as used by the last sample [rad/s].
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  /// Current total accelerometer bias (turn-on + walk), as used by the last sample [m/s^2].
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  /// Per-sample white-noise std of the gyro, gyro_noise_density * sqrt(rate_hz) [rad/s].
  double gyro_noise_std() const { return gyro_noise_std_; }
  /// Per-sample white-noise std of the accelerometer [m/s^2].
  double accel_noise_std() const { return accel_noise_std_; }
  const uvms::sensors::ImuSpec& spec() const { return spec_; }

 private:
  uvms::sensors::ImuSpec spec_;
  Eigen::Vector3d g_W_;
  uvms::random::Gaussian rng_;
  double gyro_noise_std_ = 0.0;
  double accel_noise_std_ = 0.0;
  double gyro_walk_step_ = 0.0;   ///< gyro_bias_walk * sqrt(1/rate) [rad/s]
  double accel_walk_step_ = 0.0;  ///< accel_bias_walk * sqrt(1/rate) [m/s^2]
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();
};

}  // namespace uvms::plant::sensors
