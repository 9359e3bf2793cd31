#pragma once
/// Slow drift of a force/torque sensor's bias: a random walk per axis,
///   b_F += force_walk * sqrt(dt) * N3(0,1),   b_T += torque_walk * sqrt(dt) * N3(0,1),
/// so that Var(b(T)) = walk^2 T. Starts at zero (a turn-on bias, if any, is the F/T sensor
/// model's own). The plant adds bias_force_n() / bias_torque_nm() to its F/T samples.
///
/// Draw order (uvms::random::Gaussian seeded by `seed`): each Step: force x, y, z, torque
/// x, y, z (6 normals, also for dt = 0 or a zero walk).
#include <cstdint>

#include <Eigen/Core>

#include "uvms/common/random.h"

namespace uvms::plant::sensors {

class FtBiasDrift {
 public:
  /// @param force_walk_n_per_sqrt_s force bias random walk [N/sqrt(s)], finite and >= 0.
  /// @param torque_walk_nm_per_sqrt_s torque bias random walk [N m/sqrt(s)], finite and >= 0.
  /// @throws std::invalid_argument naming the argument when a value is out of range.
  FtBiasDrift(double force_walk_n_per_sqrt_s, double torque_walk_nm_per_sqrt_s, uint64_t seed);

  /// Advances the walks by dt [s] (finite and >= 0). @throws std::invalid_argument otherwise.
  void Step(double dt);

  /// Current force bias, in the sensor frame [N].
  const Eigen::Vector3d& bias_force_n() const { return force_bias_; }
  /// Current torque bias, in the sensor frame [N m].
  const Eigen::Vector3d& bias_torque_nm() const { return torque_bias_; }

 private:
  double force_walk_;
  double torque_walk_;
  uvms::random::Gaussian rng_;
  Eigen::Vector3d force_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_bias_ = Eigen::Vector3d::Zero();
};

}  // namespace uvms::plant::sensors
