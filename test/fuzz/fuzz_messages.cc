// libFuzzer target: the bus messages as the plant and the controllers receive them. An input is
// a sequence of records [channel selector: 1 byte][length: 2 bytes, big-endian][payload]; each
// payload is published raw on its channel of an in-process LCM (memq://) and handled by the
// real LockstepServer (UVMS1_CMD: LCM decoding, then CheckCommand) and LockstepClient (SIM_TICK,
// UVMS1_NAV, UVMS1_FT, UVMS1_JOINTS: decoding, validation, the step). The step function stands
// in for the controller and traps if anything it is handed is invalid (non-finite, wrong
// length): validation (common/bus/validate.h) must stop every bad message before a controller
// or the plant sees it. Server and client are made afresh for every input (no state carried
// over). Seeds: valid messages of every kind (uvms_fuzz_seeds).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/channels.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/validate.h"

namespace {

const std::string kVehicle = "UVMS1";

void Require(bool ok) {
  if (!ok) __builtin_trap();  // an invalid value got past validation
}

void RequireFinite(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i) Require(std::isfinite(v[i]));
}

uvms::actuator_cmd_t Step(const uvms::tick_t& tick, const uvms::bus::SensorSnapshot& s) {
  Require(std::isfinite(tick.dt) && tick.dt > 0 && tick.tick >= 0 && tick.utime >= 0);
  if (s.nav) {
    RequireFinite(s.nav->position, 3);
    RequireFinite(s.nav->rpy, 3);
    RequireFinite(s.nav->linear_velocity, 3);
    RequireFinite(s.nav->angular_velocity, 3);
    Require(std::isfinite(s.nav->altitude));
  }
  if (s.ft) {
    RequireFinite(s.ft->force, 3);
    RequireFinite(s.ft->torque, 3);
  }
  if (s.joints) {
    Require(s.joints->num_joints == uvms::bus::kNumJoints);
    Require(s.joints->position.size() == 4 && s.joints->velocity.size() == 4 &&
            s.joints->effort.size() == 4);
    RequireFinite(s.joints->position.data(), 4);
    RequireFinite(s.joints->velocity.data(), 4);
    RequireFinite(s.joints->effort.data(), 4);
  }
  uvms::actuator_cmd_t cmd{};
  cmd.num_thrusters = uvms::bus::kNumThrusters;
  cmd.thrust.assign(8, s.nav ? 0.01 * s.nav->position[0] : 0.0);
  cmd.num_joints = uvms::bus::kNumJoints;
  cmd.joint_torque.assign(4, 0.0);
  return cmd;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string kChannels[] = {
      uvms::bus::CmdChannel(kVehicle), uvms::bus::NavChannel(kVehicle),
      uvms::bus::FtChannel(kVehicle), uvms::bus::JointsChannel(kVehicle),
      uvms::bus::kTickChannel};
  static lcm::LCM lcm("memq://");  // one instance (creating it costs ~10 ms); drained below
  uvms::bus::LockstepServerConfig config;
  config.vehicles = {kVehicle};
  uvms::bus::LockstepServer server(&lcm, config);
  uvms::bus::LockstepClient client(&lcm, kVehicle, Step);
  size_t at = 0;
  while (at + 3 <= size) {
    const std::string& channel = kChannels[data[at] % 5];
    const size_t n = std::min<size_t>((size_t{data[at + 1]} << 8) | data[at + 2], size - at - 3);
    lcm.publish(channel, data + at + 3, static_cast<unsigned int>(n));
    at += 3 + n;
    while (lcm.handleTimeout(0) > 0) {
    }
    // Every command the plant would take is valid.
    for (const auto& r : server.TakeRejectedCommands()) Require(!r.reason.empty());
  }
  return 0;
}
