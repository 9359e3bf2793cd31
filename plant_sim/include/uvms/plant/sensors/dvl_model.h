#pragma once
/// Janus 4-beam Doppler velocity log, bottom track, at the body origin, axes along B.
///
/// Beam j (j = 0..3) points along b_j = (sin a cos az_j, sin a sin az_j, cos a) in B, with
/// a = beam_angle_rad (from +z_B, down) and az_j = beam_azimuth0_rad + j pi/2. Each sample:
///   d_j   = R_WB b_j (beam direction in W); range r_j = ray_cast(p_WB, d_j, max_altitude_m)
///   r_j  += range_noise_m * N(0,1)          (only when the ray returned a range)
///   beam j locked  <=>  a return, min_altitude_m <= r_j <= max_altitude_m, and no dropout
///                       (dropout: uniform draw u_j < beam_dropout_prob)
///   vr_j  = (1 + s) b_j . v_WB_B + beam_velocity_noise_m_s * N(0,1),   v_WB_B = R_WB^T v_WB_W
///   s     ~ N(0, scale_factor_error_std^2), drawn once at construction
///   >= 3 locked beams: velocity_B = least-squares solution of [b_j^T] v = [vr_j] over the
///     locked beams (exactly determined with 3), valid = true; otherwise valid = false and
///     velocity_B = 0.
///   altitude_m = mean over locked beams of r_j * (d_j . z_W) (the beam's vertical component:
///     range times the cosine of the beam's angle from the vertical of W), -1 with none.
/// beam_range_m[j] is the (noisy) range when the ray returned one (-1 otherwise, also beyond
/// max_altitude_m); beam_velocity_m_s[j] is vr_j for a locked beam, 0 otherwise.
///
/// Draw order (uvms::random::Gaussian seeded by `seed`; unit draws scaled, so the number of
/// draws never depends on the spec's values, the geometry or which beams lock):
///   construction: scale factor s (1 normal);
///   each Sample, for j = 0..3 in turn: dropout uniform u_j, range noise, velocity noise
///   (1 uniform + 2 normals per beam, drawn for every beam whether it has a return or not).
#include <array>
#include <cstdint>
#include <functional>
#include <optional>

#include <Eigen/Core>

#include "uvms/common/random.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/plant/sensors/body_truth.h"

namespace uvms::plant::sensors {

/// Range [m] along the ray origin_W + s dir_W (dir_W a unit vector in W) to the first surface,
/// or nullopt when there is none within max_range [m]. plant/sensors/world_ray_cast.h binds
/// World::CastRay; tests pass an analytic plane.
using RayCastFn = std::function<std::optional<double>(
    const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W, double max_range)>;

class DvlModel {
 public:
  static constexpr int kBeams = uvms::sensors::DvlSample::kBeams;

  /// @param spec rate_hz > 0; 0 < beam_angle_rad < pi/2; 0 <= min_altitude_m < max_altitude_m;
  ///        stds >= 0; beam_dropout_prob in [0, 1]; all finite.
  /// @param ray_cast the range function (must be callable).
  /// @param seed the DVL's own stream.
  /// @throws std::invalid_argument naming the field when a value is out of range.
  DvlModel(const uvms::sensors::DvlSpec& spec, RayCastFn ray_cast, uint64_t seed);

  /// One bottom-track sample at truth.t (call once per period 1/rate_hz).
  uvms::sensors::DvlSample Sample(const BodyTruth& truth);

  /// Unit direction of beam j (0..3) in B.
  const Eigen::Vector3d& beam_direction_B(int j) const { return beams_B_[static_cast<size_t>(j)]; }
  /// The scale-factor error s drawn at construction [-].
  double scale_factor_error() const { return scale_error_; }
  const uvms::sensors::DvlSpec& spec() const { return spec_; }

 private:
  uvms::sensors::DvlSpec spec_;
  RayCastFn ray_cast_;
  uvms::random::Gaussian rng_;
  std::array<Eigen::Vector3d, kBeams> beams_B_;
  double scale_error_ = 0.0;
};

}  // namespace uvms::plant::sensors
