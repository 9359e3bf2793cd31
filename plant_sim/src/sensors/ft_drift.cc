#include "uvms/plant/sensors/ft_drift.h"

#include <cmath>

#include "spec_check.h"

namespace uvms::plant::sensors {

FtBiasDrift::FtBiasDrift(double force_walk_n_per_sqrt_s, double torque_walk_nm_per_sqrt_s,
                         uint64_t seed)
    : force_walk_(force_walk_n_per_sqrt_s), torque_walk_(torque_walk_nm_per_sqrt_s), rng_(seed) {
  detail::RequireNonNegative("FtBiasDrift force_walk_n_per_sqrt_s", force_walk_n_per_sqrt_s);
  detail::RequireNonNegative("FtBiasDrift torque_walk_nm_per_sqrt_s", torque_walk_nm_per_sqrt_s);
}

void FtBiasDrift::Step(double dt) {
  detail::RequireNonNegative("FtBiasDrift::Step dt", dt);
  const double sqrt_dt = std::sqrt(dt);
  const Eigen::Vector3d nf = rng_.Vec(1.0);
  const Eigen::Vector3d nt = rng_.Vec(1.0);
  force_bias_ += force_walk_ * sqrt_dt * nf;
  torque_bias_ += torque_walk_ * sqrt_dt * nt;
}

}  // namespace uvms::plant::sensors
