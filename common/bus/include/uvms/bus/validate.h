#pragma once
/// Validation of the bus messages as the plant and the controllers receive them: array lengths
/// against their count fields and the sizes this stack uses, finite numbers, sane times. The one
/// place that decides what a bad message is; the lockstep server (<V>_CMD), the lockstep client
/// (SIM_TICK, <V>_NAV, <V>_FT, <V>_JOINTS) and the fuzz targets (test/fuzz) call it.
///
/// Every function returns "" for a valid message, else one line naming the channel and the field
/// and what is wrong, e.g. "UVMS1_NAV: field 'rpy[2]' is not finite (nan)".
#include <string>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/ahrs_t.hpp"
#include "uvms/depth_t.hpp"
#include "uvms/dvl_t.hpp"
#include "uvms/imu_t.hpp"
#include "uvms/nav_status_t.hpp"
#include "uvms/usbl_t.hpp"
#include "uvms/joint_state_t.hpp"
#include "uvms/modem_geometry_t.hpp"
#include "uvms/modem_packet_t.hpp"
#include "uvms/nav_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/wrench_t.hpp"

namespace uvms::bus {

/// What one vehicle's actuators are: its thruster count (its `vehicle_model.thrusters.layout`)
/// and its arm joint count (its `arm_model.dh` rows). Its <V>_CMD must carry exactly these, its
/// <V>_JOINTS `joints`. There is no stack-wide count: the plant gives the lockstep server each
/// vehicle's, the controller its own.
struct ActuatorCounts {
  int thrusters = 0;
  int joints = 0;
};

/// Decoding of a received datagram: "" and `*out` filled, or why not ("CHANNEL: N bytes do not
/// decode as uvms.T ..."). Before LCM's generated decode runs, the array counts the datagram
/// declares are checked against its size: the generated code resizes every array to its count
/// first, so one 30-byte datagram declaring 2^31 thrust values would otherwise allocate 16 GB
/// (found by test/fuzz/fuzz_messages.cc).
std::string Decode(const void* data, int size, const std::string& channel, actuator_cmd_t* out);
std::string Decode(const void* data, int size, const std::string& channel, tick_t* out);
std::string Decode(const void* data, int size, const std::string& channel, nav_t* out);
std::string Decode(const void* data, int size, const std::string& channel, wrench_t* out);
std::string Decode(const void* data, int size, const std::string& channel, joint_state_t* out);
std::string Decode(const void* data, int size, const std::string& channel, imu_t* out);
std::string Decode(const void* data, int size, const std::string& channel, dvl_t* out);
std::string Decode(const void* data, int size, const std::string& channel, depth_t* out);
std::string Decode(const void* data, int size, const std::string& channel, ahrs_t* out);
std::string Decode(const void* data, int size, const std::string& channel, usbl_t* out);
std::string Decode(const void* data, int size, const std::string& channel, nav_status_t* out);
std::string Decode(const void* data, int size, const std::string& channel, modem_packet_t* out);
std::string Decode(const void* data, int size, const std::string& channel, modem_geometry_t* out);

/// A command answering a tick (tick >= 0) of a vehicle with `expected` actuators:
/// expected.thrusters thrust setpoints, expected.joints joint torques, 0 or expected.joints
/// joint references, every number finite. A wrong count is named with what was expected, e.g.
/// "UVMS1_CMD: field 'num_thrusters' is 8, expected 6 thruster setpoints (the vehicle's
/// thrusters.layout)". (A hello, tick -1, carries nothing and is not checked.)
std::string CheckCommand(const actuator_cmd_t& c, const std::string& channel,
                         const ActuatorCounts& expected);
/// SIM_TICK: tick >= 0, utime >= 0, dt finite and > 0, attempt >= 0.
std::string CheckTick(const tick_t& t, const std::string& channel);
/// <V>_NAV: utime >= 0, every field finite (altitude: finite, -1 when out of range).
std::string CheckNav(const nav_t& n, const std::string& channel);
/// <V>_FT: utime >= 0, force and torque finite.
std::string CheckWrench(const wrench_t& w, const std::string& channel);
/// <V>_JOINTS: utime >= 0, num_joints = expected_joints (the vehicle's arm_model.dh rows) with
/// arrays of that length, every number finite.
std::string CheckJoints(const joint_state_t& j, const std::string& channel, int expected_joints);


/// Most samples an IMU packet may carry (one control period at 1 kHz, with margin) and most
/// fixes a USBL packet may carry.
inline constexpr int kMaxImuSamplesPerPacket = 1000;
inline constexpr int kMaxUsblFixesPerPacket = 64;
/// <V>_IMU: utime, seq >= 0; 0..kMaxImuSamplesPerPacket samples with increasing sample times
/// <= utime, every number finite.
std::string CheckImu(const imu_t& m, const std::string& channel);
/// <V>_DVL: utime, seq >= 0; 4 beams; every number finite (ranges -1 when no return).
std::string CheckDvl(const dvl_t& m, const std::string& channel);
/// <V>_DEPTH, <V>_AHRS: utime, seq >= 0, finite.
std::string CheckDepth(const depth_t& m, const std::string& channel);
std::string CheckAhrs(const ahrs_t& m, const std::string& channel);
/// <V>_USBL: utime, seq >= 0; fixes with 0 <= fix_utime <= fix_delivery_utime <= utime, finite
/// positions and slant ranges, sigma > 0.
std::string CheckUsbl(const usbl_t& m, const std::string& channel);

/// Most frames one modem packet may carry, most payload bytes in one packet, and most modems.
inline constexpr int kMaxModemFramesPerPacket = 256;
inline constexpr int kMaxModemBytesPerPacket = 65536;
inline constexpr int kMaxModems = 64;
/// <V>_MODEM_TX / <V>_MODEM_RX: utime, seq, tick >= 0; 0..kMaxModemFramesPerPacket frames with
/// arrays of that length; src in [0, num_modems), dst -1 or in [0, num_modems) (num_modems <= 0:
/// only >= 0 checked); frame_bytes >= 1 summing to num_bytes = data's length; send_utime >= 0;
/// RX (`rx`): send_utime <= arrival_utime <= utime.
std::string CheckModemPacket(const modem_packet_t& m, const std::string& channel, bool rx,
                             int num_modems);
/// SIM_MODEM_GEOMETRY: utime, tick >= 0; 1..kMaxModems rows of 3 finite numbers.
std::string CheckModemGeometry(const modem_geometry_t& m, const std::string& channel);
}  // namespace uvms::bus
