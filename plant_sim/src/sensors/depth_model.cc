#include "uvms/plant/sensors/depth_model.h"

#include "spec_check.h"

namespace uvms::plant::sensors {

DepthModel::DepthModel(const uvms::sensors::DepthSpec& spec, uint64_t seed)
    : spec_(spec), rng_(seed) {
  detail::RequirePositive("depth.rate_hz", spec.rate_hz);
  detail::RequireNonNegative("depth.noise_m", spec.noise_m);
  detail::RequireFinite("depth.offset_m", spec.offset_m);
}

uvms::sensors::DepthSample DepthModel::Sample(const BodyTruth& truth) {
  uvms::sensors::DepthSample s;
  s.t = truth.t;
  s.depth_m = truth.p_WB.z() + spec_.offset_m + spec_.noise_m * rng_(1.0);
  s.valid = true;
  return s;
}

}  // namespace uvms::plant::sensors
