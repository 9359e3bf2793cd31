#pragma once
/// Raw sensor samples (uvms/common/sensor_samples.h) to and from their bus types (docs/ICD.md):
/// the one place where the plant's sensor readings become messages and the navigation
/// process's messages become samples again.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "uvms/ahrs_t.hpp"
#include "uvms/common/sensor_samples.h"
#include "uvms/common/utime.h"
#include "uvms/depth_t.hpp"
#include "uvms/dvl_t.hpp"
#include "uvms/imu_t.hpp"
#include "uvms/nav_t.hpp"
#include "uvms/usbl_t.hpp"

namespace uvms::bus {

/// Simulation seconds to bus microseconds (rounded) and back (uvms/common/utime.h).
using uvms::FromUtime;
using uvms::ToUtime;

/// One IMU packet with `samples` (oldest first); its utime is that of the newest sample, or
/// `utime_if_empty` when there is none.
imu_t ToImuMessage(const std::vector<sensors::ImuSample>& samples, int64_t seq,
                   int64_t utime_if_empty);
dvl_t ToDvlMessage(const sensors::DvlSample& s, int64_t seq);
depth_t ToDepthMessage(const sensors::DepthSample& s, int64_t seq);
ahrs_t ToAhrsMessage(const sensors::AhrsSample& s, int64_t seq);
/// One USBL packet of the period ending at `utime` with the fixes delivered in it.
usbl_t ToUsblMessage(const std::vector<sensors::UsblFix>& fixes, int64_t seq, int64_t utime);

/// The samples of checked messages (validate.h). An IMU packet with STATUS_FAULT gives samples
/// with valid = false.
std::vector<sensors::ImuSample> FromMessage(const imu_t& m);
sensors::DvlSample FromMessage(const dvl_t& m);
sensors::DepthSample FromMessage(const depth_t& m);
sensors::AhrsSample FromMessage(const ahrs_t& m);
std::vector<sensors::UsblFix> FromMessage(const usbl_t& m);

/// A navigation solution as <V>_NAV: p_WB (W) [m], rpy (ZYX) [rad], v_WB_B [m/s], w_WB_B
/// [rad/s], altitude [m] (-1: none).
nav_t ToNavMessage(int64_t utime, const Eigen::Vector3d& p_WB, const Eigen::Vector3d& rpy,
                   const Eigen::Vector3d& v_WB_B, const Eigen::Vector3d& w_WB_B, double altitude);

}  // namespace uvms::bus
