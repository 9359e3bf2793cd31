#pragma once
/// <V>_NAV_STATUS (nav_status_t, docs/ICD.md "Onboard navigation") from plain values: the
/// navigation filter's health next to each <V>_NAV. Eigen values in, so that the bus does
/// not depend on the filter (vehicle_ctrl/).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "uvms/nav_status_t.hpp"

namespace uvms::bus {

/// nav_status_t.health.
constexpr int8_t kNavHealthOk = nav_status_t::HEALTH_OK;
constexpr int8_t kNavHealthDeadReckoning = nav_status_t::HEALTH_DEAD_RECKONING;
constexpr int8_t kNavHealthDegraded = nav_status_t::HEALTH_DEGRADED;
constexpr int8_t kNavHealthNotInitialised = nav_status_t::HEALTH_NOT_INITIALISED;

/// One sensor's counters: measurements used and rejected since the start, the normalised
/// innovation squared and the innovation of the last one (IMU: 0).
struct NavSensorValues {
  int32_t accepted = 0, rejected = 0;
  double last_nis = 0.0;
  Eigen::Vector3d last_innovation = Eigen::Vector3d::Zero();
};

/// The fields of nav_status_t besides utime (frames and units as there).
struct NavStatusValues {
  int8_t health = kNavHealthOk;
  Eigen::Vector3d position_std = Eigen::Vector3d::Zero(), velocity_std = Eigen::Vector3d::Zero(),
                  attitude_std = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero(), gyro_bias = Eigen::Vector3d::Zero();
  std::vector<NavSensorValues> sensors;  ///< IMU, DVL, depth, AHRS, USBL
  double time_since_usbl = -1.0;
  int32_t late_fixes = 0;
};

nav_status_t ToNavStatusMessage(int64_t utime, const NavStatusValues& v);

}  // namespace uvms::bus
