// libFuzzer target: the bus messages as the plant and the controllers receive them. An input is
// a sequence of records [channel selector: 1 byte][length: 2 bytes, big-endian][payload]; each
// payload is published raw on its channel of an in-process LCM (memq://) and handled by the
// real LockstepServer (UVMS1_CMD: LCM decoding, then CheckCommand) and LockstepClient (SIM_TICK,
// UVMS1_NAV, UVMS1_FT, UVMS1_JOINTS: decoding, validation, the step). The step function stands
// in for the controller and traps if anything it is handed is invalid (non-finite, wrong
// length): validation (common/bus/validate.h) must stop every bad message before a controller
// or the plant sees it. Server and client are made afresh for every input (no state carried
// over). Seeds: valid messages of every kind (uvms_fuzz_seeds).
//
// The raw sensor channels of onboard navigation (UVMS1_IMU, _DVL, _DEPTH, _AHRS, _USBL,
// _NAV_STATUS) and SIM_TICK are also handled as uvms_nav does: Decode and Check (validate.h),
// then the checked messages into a RawSensorSync (raw_sensor_sync.h), taken at every checked
// tick once held (lockstep) or with gaps allowed (real time), and converted to samples
// (sensor_messages.h). The stand-in traps if a taken message is invalid, out of seq order, past
// the tick's named utime, or gives a non-finite sample.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/channels.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/raw_sensor_sync.h"
#include "uvms/bus/sensor_messages.h"
#include "uvms/bus/validate.h"

namespace {

const std::string kVehicle = "UVMS1";
// The fuzzed vehicle: a BlueROV2 Heavy (8 thrusters) with a 4-joint arm.
constexpr uvms::bus::ActuatorCounts kCounts{8, 4};
constexpr int kJoints = kCounts.joints;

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
    Require(s.joints->num_joints == kJoints);
    Require(s.joints->position.size() == 4 && s.joints->velocity.size() == 4 &&
            s.joints->effort.size() == 4);
    RequireFinite(s.joints->position.data(), 4);
    RequireFinite(s.joints->velocity.data(), 4);
    RequireFinite(s.joints->effort.data(), 4);
  }
  uvms::actuator_cmd_t cmd{};
  cmd.num_thrusters = kCounts.thrusters;
  cmd.thrust.assign(static_cast<size_t>(kCounts.thrusters), s.nav ? 0.01 * s.nav->position[0] : 0.0);
  cmd.num_joints = kJoints;
  cmd.joint_torque.assign(static_cast<size_t>(kJoints), 0.0);
  return cmd;
}

void RequireFinite(const Eigen::Vector3d& v) { RequireFinite(v.data(), 3); }

std::string Check(const uvms::imu_t& m, const std::string& c) { return uvms::bus::CheckImu(m, c); }
std::string Check(const uvms::dvl_t& m, const std::string& c) { return uvms::bus::CheckDvl(m, c); }
std::string Check(const uvms::depth_t& m, const std::string& c) {
  return uvms::bus::CheckDepth(m, c);
}
std::string Check(const uvms::ahrs_t& m, const std::string& c) {
  return uvms::bus::CheckAhrs(m, c);
}
std::string Check(const uvms::usbl_t& m, const std::string& c) {
  return uvms::bus::CheckUsbl(m, c);
}

// What the navigation filter would be handed: valid samples.
void RequireSamples(const uvms::imu_t& m) {
  const auto samples = uvms::bus::FromMessage(m);
  Require(static_cast<int>(samples.size()) == m.num_samples);
  for (size_t i = 0; i < samples.size(); ++i) {
    Require(std::isfinite(samples[i].t) && samples[i].t >= 0.0);
    Require(i == 0 || samples[i].t > samples[i - 1].t);
    RequireFinite(samples[i].specific_force_B);
    RequireFinite(samples[i].angular_rate_B);
  }
}
void RequireSamples(const uvms::dvl_t& m) {
  const auto s = uvms::bus::FromMessage(m);
  RequireFinite(s.velocity_B);
  Require(std::isfinite(s.altitude_m));
  RequireFinite(s.beam_range_m.data(), s.beam_range_m.size());
  RequireFinite(s.beam_velocity_m_s.data(), s.beam_velocity_m_s.size());
}
void RequireSamples(const uvms::depth_t& m) {
  Require(std::isfinite(uvms::bus::FromMessage(m).depth_m));
}
void RequireSamples(const uvms::ahrs_t& m) { RequireFinite(uvms::bus::FromMessage(m).rpy); }
void RequireSamples(const uvms::usbl_t& m) {
  const auto fixes = uvms::bus::FromMessage(m);
  Require(static_cast<int>(fixes.size()) == m.num_fixes);
  for (const auto& f : fixes) {
    Require(f.t_measured >= 0.0 && f.t_measured <= f.t_delivered);
    RequireFinite(f.p_W);
    Require(std::isfinite(f.slant_range_m) && std::isfinite(f.sigma_m) && f.sigma_m > 0.0);
  }
}

// uvms_nav's side of the raw channels: decode, check, hold, take at each tick.
class RawSink {
 public:
  explicit RawSink(lcm::LCM* lcm) : lcm_(lcm) {
    subs_.push_back(lcm->subscribe(uvms::bus::ImuChannel(kVehicle), &RawSink::OnImu, this));
    subs_.push_back(lcm->subscribe(uvms::bus::DvlChannel(kVehicle), &RawSink::OnDvl, this));
    subs_.push_back(lcm->subscribe(uvms::bus::DepthChannel(kVehicle), &RawSink::OnDepth, this));
    subs_.push_back(lcm->subscribe(uvms::bus::AhrsChannel(kVehicle), &RawSink::OnAhrs, this));
    subs_.push_back(lcm->subscribe(uvms::bus::UsblChannel(kVehicle), &RawSink::OnUsbl, this));
    subs_.push_back(
        lcm->subscribe(uvms::bus::NavStatusChannel(kVehicle), &RawSink::OnNavStatus, this));
    subs_.push_back(lcm->subscribe(uvms::bus::kTickChannel, &RawSink::OnTick, this));
  }
  ~RawSink() {
    for (auto* s : subs_) lcm_->unsubscribe(s);
  }
  RawSink(const RawSink&) = delete;
  RawSink& operator=(const RawSink&) = delete;

 private:
  template <class Msg>
  void OnRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    Msg m;
    if (!uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &m).empty()) {
      return;
    }
    if (!Check(m, channel).empty()) return;
    RequireSamples(m);
    sync_.Add(m);
  }
  void OnImu(const lcm::ReceiveBuffer* b, const std::string& c) { OnRaw<uvms::imu_t>(b, c); }
  void OnDvl(const lcm::ReceiveBuffer* b, const std::string& c) { OnRaw<uvms::dvl_t>(b, c); }
  void OnDepth(const lcm::ReceiveBuffer* b, const std::string& c) { OnRaw<uvms::depth_t>(b, c); }
  void OnAhrs(const lcm::ReceiveBuffer* b, const std::string& c) { OnRaw<uvms::ahrs_t>(b, c); }
  void OnUsbl(const lcm::ReceiveBuffer* b, const std::string& c) { OnRaw<uvms::usbl_t>(b, c); }
  void OnNavStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    uvms::nav_status_t m;
    if (!uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &m).empty()) {
      return;
    }
    Require(m.num_sensors >= 0 && static_cast<int>(m.accepted.size()) == m.num_sensors &&
            static_cast<int>(m.rejected.size()) == m.num_sensors &&
            static_cast<int>(m.last_nis.size()) == m.num_sensors);
  }
  void OnTick(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    uvms::tick_t t;
    if (!uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &t).empty() ||
        !uvms::bus::CheckTick(t, channel).empty()) {
      return;
    }
    const bool allow_gaps = !t.lockstep;
    if (!allow_gaps && !sync_.Holds(t)) return;
    const int64_t skipped_before = sync_.skipped();
    const auto batch = sync_.Take(t, allow_gaps);
    Require(sync_.skipped() >= skipped_before);
    Require(allow_gaps || sync_.skipped() == skipped_before);
    Taken(batch.imu, t.imu_utime, allow_gaps, &next_.imu);
    Taken(batch.dvl, t.dvl_utime, allow_gaps, &next_.dvl);
    Taken(batch.depth, t.depth_utime, allow_gaps, &next_.depth);
    Taken(batch.ahrs, t.ahrs_utime, allow_gaps, &next_.ahrs);
    Taken(batch.usbl, t.usbl_utime, allow_gaps, &next_.usbl);
  }
  // Taken messages: valid, in seq order (without gaps in lockstep), none past the named utime.
  template <class Msg>
  void Taken(const std::vector<Msg>& msgs, int64_t named, bool allow_gaps, int64_t* next_seq) {
    if (named < 0) Require(msgs.empty());
    for (const auto& m : msgs) {
      Require(Check(m, "taken").empty());
      Require(m.utime <= named);
      Require(allow_gaps ? m.seq >= *next_seq : m.seq == *next_seq);
      *next_seq = m.seq + 1;
    }
  }

  struct NextSeq {
    int64_t imu = 0, dvl = 0, depth = 0, ahrs = 0, usbl = 0;
  };
  lcm::LCM* lcm_;
  std::vector<lcm::Subscription*> subs_;
  uvms::bus::RawSensorSync sync_;
  NextSeq next_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Selectors (the record's first byte modulo 11).
  static const std::string kChannels[] = {
      uvms::bus::CmdChannel(kVehicle),   uvms::bus::NavChannel(kVehicle),
      uvms::bus::FtChannel(kVehicle),    uvms::bus::JointsChannel(kVehicle),
      uvms::bus::kTickChannel,           uvms::bus::ImuChannel(kVehicle),
      uvms::bus::DvlChannel(kVehicle),   uvms::bus::DepthChannel(kVehicle),
      uvms::bus::AhrsChannel(kVehicle),  uvms::bus::UsblChannel(kVehicle),
      uvms::bus::NavStatusChannel(kVehicle)};
  constexpr size_t kNumChannels = sizeof(kChannels) / sizeof(kChannels[0]);
  static lcm::LCM lcm("memq://");  // one instance (creating it costs ~10 ms); drained below
  uvms::bus::LockstepServerConfig config;
  config.vehicles = {kVehicle};
  config.counts[kVehicle] = kCounts;
  uvms::bus::LockstepServer server(&lcm, config);
  uvms::bus::LockstepClient client(&lcm, kVehicle, kJoints, Step);
  RawSink raw(&lcm);
  size_t at = 0;
  while (at + 3 <= size) {
    const std::string& channel = kChannels[data[at] % kNumChannels];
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
