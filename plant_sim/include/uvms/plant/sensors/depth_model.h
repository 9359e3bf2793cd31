#pragma once
/// Pressure depth sensor at the body origin:
///   depth_m = p_WB.z + offset_m + noise_m * N(0,1)
/// (W is NED, so z is depth; the offset is an uncorrected zero, e.g. atmospheric pressure).
///
/// Draw order (uvms::random::Gaussian seeded by `seed`): each Sample one normal.
#include <cstdint>

#include "uvms/common/random.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/plant/sensors/body_truth.h"

namespace uvms::plant::sensors {

class DepthModel {
 public:
  /// @param spec rate_hz > 0, noise_m >= 0, offset_m finite.
  /// @throws std::invalid_argument naming the field when a value is out of range.
  DepthModel(const uvms::sensors::DepthSpec& spec, uint64_t seed);

  /// One sample at truth.t (call once per period 1/rate_hz).
  uvms::sensors::DepthSample Sample(const BodyTruth& truth);

  const uvms::sensors::DepthSpec& spec() const { return spec_; }

 private:
  uvms::sensors::DepthSpec spec_;
  uvms::random::Gaussian rng_;
};

}  // namespace uvms::plant::sensors
