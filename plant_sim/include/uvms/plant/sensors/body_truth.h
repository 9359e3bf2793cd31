#pragma once
/// The true kinematic state of one vehicle body that the plant's raw sensor models sample.
///
/// Frames (docs/MODEL.md): W is NED (x north, y east, z down = depth); B is the body frame
/// (x forward, y starboard, z down, origin at the hull's centre of gravity).
#include <Eigen/Core>

namespace uvms::plant::sensors {

/// Truth of one body at time t, as the physics step leaves it.
struct BodyTruth {
  double t = 0.0;                                    ///< simulation time [s]
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    ///< body origin in W [m]
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  ///< rotation from B to W [-]
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();  ///< velocity of the body origin in W [m/s]
  Eigen::Vector3d a_WB_W = Eigen::Vector3d::Zero();  ///< acceleration of the body origin in W [m/s^2]
  Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero();  ///< angular velocity of B in W, in B [rad/s]
};

}  // namespace uvms::plant::sensors
