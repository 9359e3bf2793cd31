#pragma once
/// The explicit-communication baseline's one message (docs/CONTROL.md, "Explicit communication
/// baseline"): the leader's planned object trajectory state at time t, quantised into one
/// 32-byte frame (big-endian):
///   [0]      tag kTrajectoryTag
///   [1..4]   t, uint32, 1 ms (up to 49 days)
///   [5..13]  x_d position, 3 x int24, 1 mm (+-8388 m)
///   [14..19] x_d roll, pitch, yaw, 3 x int16, pi/32768 rad (9.6e-5 rad)
///   [20..25] xdot_d linear, 3 x int16, 1e-4 m/s (+-3.27 m/s)
///   [26..31] xdot_d Euler rates, 3 x int16, 1e-4 rad/s (+-3.27 rad/s)
/// Values beyond a field's range are saturated; angles are wrapped to [-pi, pi).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace uvms::acomms {

inline constexpr uint8_t kTrajectoryTag = 0x54;
inline constexpr int kTrajectoryFrameBytes = 32;
/// Resolutions of the fields [s, m, rad, m/s, rad/s].
inline constexpr double kTimeResolutionS = 1e-3;
inline constexpr double kPositionResolutionM = 1e-3;
inline constexpr double kAngleResolutionRad = 3.14159265358979323846 / 32768.0;
inline constexpr double kVelocityResolution = 1e-4;

struct TrajectoryState {
  double t = 0.0;                                              ///< plan time [s]
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();     ///< [m, rad]
  Eigen::Matrix<double, 6, 1> xdot = Eigen::Matrix<double, 6, 1>::Zero();  ///< [m/s, rad/s]
};

std::vector<uint8_t> EncodeTrajectoryState(const TrajectoryState& s);
/// False (and *out untouched) unless `bytes` is a trajectory frame.
bool DecodeTrajectoryState(const std::vector<uint8_t>& bytes, TrajectoryState* out);

}  // namespace uvms::acomms
