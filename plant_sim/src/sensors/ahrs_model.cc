#include "uvms/plant/sensors/ahrs_model.h"
#include "uvms/common/constants.h"

#include <algorithm>
#include <cmath>

#include "spec_check.h"

namespace uvms::plant::sensors {
namespace {

using uvms::math::kPi;

/// Wraps to (-pi, pi].
double Wrap(double a) {
  double w = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

}  // namespace

AhrsModel::AhrsModel(const uvms::sensors::AhrsSpec& spec, uint64_t seed)
    : spec_(spec), rng_(seed) {
  detail::RequirePositive("ahrs.rate_hz", spec.rate_hz);
  detail::RequireNonNegative("ahrs.roll_pitch_noise_rad", spec.roll_pitch_noise_rad);
  detail::RequireNonNegative("ahrs.heading_noise_rad", spec.heading_noise_rad);
  detail::RequireNonNegative("ahrs.heading_bias_std_rad", spec.heading_bias_std_rad);
  heading_bias_ = spec.heading_bias_std_rad * rng_(1.0);
}

uvms::sensors::AhrsSample AhrsModel::Sample(const BodyTruth& truth) {
  const Eigen::Matrix3d& R = truth.R_WB;
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double n_roll = spec_.roll_pitch_noise_rad * rng_(1.0);
  const double n_pitch = spec_.roll_pitch_noise_rad * rng_(1.0);
  const double n_heading = spec_.heading_noise_rad * rng_(1.0);
  uvms::sensors::AhrsSample s;
  s.t = truth.t;
  s.rpy = Eigen::Vector3d(roll + n_roll, pitch + n_pitch, Wrap(yaw + heading_bias_ + n_heading));
  s.valid = true;
  return s;
}

}  // namespace uvms::plant::sensors
