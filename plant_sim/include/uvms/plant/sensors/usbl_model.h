#pragma once
/// USBL positioning from a fixed surface transceiver, relayed to the vehicle (acoustic link).
///
/// The transceiver pings at t = k / rate_hz (k = 0, 1, ...): the first Update whose
/// truth.t >= k / rate_hz (less 1e-9 s of rounding) takes the fix, measured at t_m = truth.t;
/// pings missed by steps coarser than the period are skipped, never bunched. For a fix:
///   r         = |p_WB - transceiver_p_W|                      (true slant range)
///   sigma     = noise_floor_m + noise_fraction_of_range * r    (stated per-axis 1-sigma)
///   p_fix     = p_WB + b + sigma * N3(0,1) + [u_o < outlier_prob] outlier_magnitude_m * N3(0,1)
///   b         ~ N3(0, bias_std_m^2) drawn once at construction (constant bias in W)
///   no fix when r > max_range_m or u_d < dropout_prob
///   t_delivered = t_m + r / sound_speed_m_s + processing_latency_s
/// The fix carries sigma_m = sigma and slant_range_m = |p_fix - transceiver_p_W| (the range as
/// measured). Fixes wait in a queue ordered by t_delivered (ties: in ping order) until
/// TakeDelivered hands them over.
///
/// Draw order (uvms::random::Gaussian seeded by `seed`; unit draws scaled, so the number of
/// draws never depends on the spec's values, the range, or whether the fix is dropped):
///   construction: bias x, y, z (3 normals);
///   each ping: dropout uniform u_d, outlier uniform u_o, noise x, y, z, outlier x, y, z
///   (2 uniforms + 6 normals).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "uvms/common/random.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/plant/sensors/body_truth.h"

namespace uvms::plant::sensors {

class UsblModel {
 public:
  /// @param spec rate_hz > 0, sound_speed_m_s > 0, max_range_m > 0, stds and latency >= 0,
  ///        probabilities in [0, 1], all finite.
  /// @throws std::invalid_argument naming the field when a value is out of range.
  UsblModel(const uvms::sensors::UsblSpec& spec, uint64_t seed);

  /// Call at every physics step with the current truth (times non-decreasing); takes a fix
  /// when a ping is due. Returns true when a ping was due (whether or not it gave a fix).
  bool Update(const BodyTruth& truth);

  /// Removes and returns the queued fixes with t_delivered <= t_now [s], in delivery order.
  std::vector<uvms::sensors::UsblFix> TakeDelivered(double t_now);

  /// Fixes measured but not yet delivered.
  size_t pending() const { return queue_.size(); }
  /// The constant position bias drawn at construction [m] (in W).
  const Eigen::Vector3d& bias_W() const { return bias_W_; }
  const uvms::sensors::UsblSpec& spec() const { return spec_; }

 private:
  uvms::sensors::UsblSpec spec_;
  uvms::random::Gaussian rng_;
  Eigen::Vector3d bias_W_ = Eigen::Vector3d::Zero();
  uint64_t next_ping_ = 0;  ///< index k of the next ping, due at k / rate_hz
  std::vector<uvms::sensors::UsblFix> queue_;  ///< sorted by t_delivered
};

}  // namespace uvms::plant::sensors
