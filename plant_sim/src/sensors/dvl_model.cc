#include "uvms/plant/sensors/dvl_model.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/QR>

#include "spec_check.h"

namespace uvms::plant::sensors {

DvlModel::DvlModel(const uvms::sensors::DvlSpec& spec, RayCastFn ray_cast, uint64_t seed)
    : spec_(spec), ray_cast_(std::move(ray_cast)), rng_(seed) {
  detail::RequirePositive("dvl.rate_hz", spec.rate_hz);
  constexpr double kHalfPi = 1.5707963267948966192;
  if (!(spec.beam_angle_rad > 0.0 && spec.beam_angle_rad < kHalfPi)) {
    detail::Invalid("dvl.beam_angle_rad", "must be in (0, pi/2)", spec.beam_angle_rad);
  }
  detail::RequireFinite("dvl.beam_azimuth0_rad", spec.beam_azimuth0_rad);
  detail::RequireNonNegative("dvl.min_altitude_m", spec.min_altitude_m);
  detail::RequirePositive("dvl.max_altitude_m", spec.max_altitude_m);
  if (!(spec.max_altitude_m > spec.min_altitude_m)) {
    detail::Invalid("dvl.max_altitude_m", "must be > dvl.min_altitude_m", spec.max_altitude_m);
  }
  detail::RequireNonNegative("dvl.beam_velocity_noise_m_s", spec.beam_velocity_noise_m_s);
  detail::RequireNonNegative("dvl.scale_factor_error_std", spec.scale_factor_error_std);
  detail::RequireProbability("dvl.beam_dropout_prob", spec.beam_dropout_prob);
  detail::RequireNonNegative("dvl.range_noise_m", spec.range_noise_m);
  if (!ray_cast_) throw std::invalid_argument("DvlModel: ray_cast must be callable");
  const double sa = std::sin(spec.beam_angle_rad), ca = std::cos(spec.beam_angle_rad);
  for (int j = 0; j < kBeams; ++j) {
    const double az = spec.beam_azimuth0_rad + j * kHalfPi;
    beams_B_[static_cast<size_t>(j)] = Eigen::Vector3d(sa * std::cos(az), sa * std::sin(az), ca);
  }
  scale_error_ = spec.scale_factor_error_std * rng_(1.0);
}

uvms::sensors::DvlSample DvlModel::Sample(const BodyTruth& truth) {
  uvms::sensors::DvlSample s;
  s.t = truth.t;
  const Eigen::Vector3d v_B = truth.R_WB.transpose() * truth.v_WB_W;
  Eigen::Matrix<double, kBeams, 3> A;
  Eigen::Matrix<double, kBeams, 1> y;
  int n = 0;
  double vertical_sum = 0.0;
  for (int j = 0; j < kBeams; ++j) {
    const size_t k = static_cast<size_t>(j);
    // Fixed draws for every beam (see the header).
    const double u_drop = rng_.Uniform();
    const double range_noise = spec_.range_noise_m * rng_(1.0);
    const double velocity_noise = spec_.beam_velocity_noise_m_s * rng_(1.0);
    const Eigen::Vector3d d_W = truth.R_WB * beams_B_[k];
    const std::optional<double> hit = ray_cast_(truth.p_WB, d_W, spec_.max_altitude_m);
    s.beam_range_m[k] = -1.0;
    s.beam_velocity_m_s[k] = 0.0;
    s.beam_valid[k] = false;
    if (!hit.has_value()) continue;
    const double range = *hit + range_noise;
    if (range > spec_.max_altitude_m) continue;
    s.beam_range_m[k] = range;
    if (range < spec_.min_altitude_m || u_drop < spec_.beam_dropout_prob) continue;
    s.beam_valid[k] = true;
    s.beam_velocity_m_s[k] = (1.0 + scale_error_) * beams_B_[k].dot(v_B) + velocity_noise;
    A.row(n) = beams_B_[k].transpose();
    y(n) = s.beam_velocity_m_s[k];
    vertical_sum += range * d_W.z();
    ++n;
  }
  if (n > 0) s.altitude_m = vertical_sum / n;
  if (n >= 3) {
    s.velocity_B = A.topRows(n).colPivHouseholderQr().solve(y.head(n));
    s.valid = true;
  } else {
    s.velocity_B.setZero();
    s.valid = false;
  }
  return s;
}

}  // namespace uvms::plant::sensors
