#pragma once
/// Random stream ids of the raw sensor models: each sensor of each vehicle draws from
/// uvms::random::Gaussian(SensorSeed(scenario_seed, vehicle_index, stream)). The plant's older
/// noise sources use streams 1-4 of the same (seed, vehicle) (plant.cc: nav, F/T, joints, F/T
/// bias); these start at 10 so that the two sets never share a stream.
#include <cstdint>

#include "uvms/common/random.h"

namespace uvms::plant::sensors {

enum class SensorStream : uint64_t {
  kImu = 10,
  kDvl = 11,
  kDepth = 12,
  kAhrs = 13,
  kUsbl = 14,
  kFtDrift = 15,
  kInitialFix = 16,  ///< the surveyed launch fix of RawSensorSuite (raw_sensor_suite.h)
};

/// The seed of `stream` of vehicle `vehicle_index` in a scenario seeded `scenario_seed`.
inline uint64_t SensorSeed(uint64_t scenario_seed, uint64_t vehicle_index, SensorStream stream) {
  return uvms::random::MixSeed(scenario_seed, vehicle_index, static_cast<uint64_t>(stream));
}

}  // namespace uvms::plant::sensors
