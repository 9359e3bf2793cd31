#include "uvms/plant/sensors/usbl_model.h"

#include <algorithm>
#include <cmath>

#include "spec_check.h"

namespace uvms::plant::sensors {

UsblModel::UsblModel(const uvms::sensors::UsblSpec& spec, uint64_t seed)
    : spec_(spec), rng_(seed) {
  detail::RequirePositive("usbl.rate_hz", spec.rate_hz);
  if (!spec.transceiver_p_W.allFinite()) {
    detail::Invalid("usbl.transceiver_p_W", "must be finite", spec.transceiver_p_W.norm());
  }
  detail::RequireNonNegative("usbl.noise_fraction_of_range", spec.noise_fraction_of_range);
  detail::RequireNonNegative("usbl.noise_floor_m", spec.noise_floor_m);
  detail::RequireNonNegative("usbl.bias_std_m", spec.bias_std_m);
  detail::RequireNonNegative("usbl.processing_latency_s", spec.processing_latency_s);
  detail::RequirePositive("usbl.sound_speed_m_s", spec.sound_speed_m_s);
  detail::RequireProbability("usbl.dropout_prob", spec.dropout_prob);
  detail::RequireProbability("usbl.outlier_prob", spec.outlier_prob);
  detail::RequireNonNegative("usbl.outlier_magnitude_m", spec.outlier_magnitude_m);
  detail::RequirePositive("usbl.max_range_m", spec.max_range_m);
  bias_W_ = spec.bias_std_m * rng_.Vec(1.0);
}

bool UsblModel::Update(const BodyTruth& truth) {
  constexpr double kRoundingS = 1e-9;
  const double t_due = static_cast<double>(next_ping_) / spec_.rate_hz;
  if (truth.t + kRoundingS < t_due) return false;
  // The next ping after this one (skipping pings that a coarse step jumped over).
  const double k_now = std::floor((truth.t + kRoundingS) * spec_.rate_hz);
  next_ping_ = std::max(next_ping_ + 1, static_cast<uint64_t>(k_now) + 1);

  // Fixed draws for every ping (see the header).
  const double u_drop = rng_.Uniform();
  const double u_outlier = rng_.Uniform();
  const Eigen::Vector3d noise = rng_.Vec(1.0);
  const Eigen::Vector3d outlier = rng_.Vec(1.0);

  const double r = (truth.p_WB - spec_.transceiver_p_W).norm();
  if (r > spec_.max_range_m || u_drop < spec_.dropout_prob) return true;
  uvms::sensors::UsblFix fix;
  fix.t_measured = truth.t;
  fix.t_delivered = truth.t + r / spec_.sound_speed_m_s + spec_.processing_latency_s;
  fix.sigma_m = spec_.noise_floor_m + spec_.noise_fraction_of_range * r;
  fix.p_W = truth.p_WB + bias_W_ + fix.sigma_m * noise;
  if (u_outlier < spec_.outlier_prob) fix.p_W += spec_.outlier_magnitude_m * outlier;
  fix.slant_range_m = (fix.p_W - spec_.transceiver_p_W).norm();
  fix.valid = true;
  const auto at = std::upper_bound(
      queue_.begin(), queue_.end(), fix.t_delivered,
      [](double t, const uvms::sensors::UsblFix& f) { return t < f.t_delivered; });
  queue_.insert(at, fix);
  return true;
}

std::vector<uvms::sensors::UsblFix> UsblModel::TakeDelivered(double t_now) {
  const auto end = std::upper_bound(
      queue_.begin(), queue_.end(), t_now,
      [](double t, const uvms::sensors::UsblFix& f) { return t < f.t_delivered; });
  std::vector<uvms::sensors::UsblFix> out(queue_.begin(), end);
  queue_.erase(queue_.begin(), end);
  return out;
}

}  // namespace uvms::plant::sensors
