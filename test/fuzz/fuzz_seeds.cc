// uvms_fuzz_seeds SOURCE OUT: the seed corpora of the fuzz targets (scripts/run_fuzz.sh).
//   OUT/config/NAME.yaml   every config/scenarios/NAME.yaml merged with its includes (Dump())
//   OUT/messages/*.bin     valid messages in the record format of fuzz_messages.cc
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/ahrs_t.hpp"
#include "uvms/config/config.h"
#include "uvms/depth_t.hpp"
#include "uvms/dvl_t.hpp"
#include "uvms/imu_t.hpp"
#include "uvms/joint_state_t.hpp"
#include "uvms/nav_status_t.hpp"
#include "uvms/nav_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/usbl_t.hpp"
#include "uvms/wrench_t.hpp"

namespace {

namespace fs = std::filesystem;

// Selectors as in fuzz_messages.cc: 0 CMD, 1 NAV, 2 FT, 3 JOINTS, 4 SIM_TICK, 5 IMU, 6 DVL,
// 7 DEPTH, 8 AHRS, 9 USBL, 10 NAV_STATUS.
template <typename T>
void Append(std::vector<uint8_t>* out, uint8_t selector, const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  out->push_back(selector);
  out->push_back(static_cast<uint8_t>(buf.size() >> 8));
  out->push_back(static_cast<uint8_t>(buf.size() & 0xff));
  out->insert(out->end(), buf.begin(), buf.end());
}

void Write(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

// The seed messages of the controllers' channels and the command.
struct ControlMessages {
  uvms::nav_t nav{};
  uvms::wrench_t ft{};
  uvms::joint_state_t joints{};
  uvms::tick_t tick{};
  uvms::actuator_cmd_t cmd{}, servo{};
};

ControlMessages MakeControlMessages() {
  ControlMessages c;
  auto& nav = c.nav;
  auto& ft = c.ft;
  auto& joints = c.joints;
  auto& tick = c.tick;
  auto& cmd = c.cmd;
  nav.utime = 100000;
  nav.position[0] = 1.0;
  nav.position[2] = 10.0;
  nav.rpy[2] = 0.5;
  nav.altitude = 9.5;
  ft.utime = 100000;
  ft.force[2] = -12.0;
  joints.utime = 100000;
  joints.num_joints = 4;
  joints.position = {0.0, 2.5, 1.5, 0.0};
  joints.velocity = {0.0, 0.0, 0.0, 0.0};
  joints.effort = {0.1, 0.2, 0.3, 0.4};
  tick.utime = 100000;
  tick.tick = 1;
  tick.dt = 0.1;
  tick.lockstep = true;
  cmd.utime = 100000;
  cmd.tick = 1;
  cmd.num_thrusters = 8;
  cmd.thrust.assign(8, 1.5);
  cmd.num_joints = 4;
  cmd.joint_torque.assign(4, 0.1);
  c.servo = cmd;
  c.servo.num_joint_refs = 4;
  c.servo.joint_position = {0.0, 2.5, 1.5, 0.0};

  return c;
}

// The seed messages of the raw sensor buses: ticks 0, 1 and 2 (dt 0.1 s) and a status.
struct RawMessages {
  uvms::imu_t imu0, imu1, imu2;
  uvms::dvl_t dvl{};
  uvms::depth_t depth{};
  uvms::ahrs_t ahrs{};
  uvms::usbl_t usbl0{}, usbl1{}, usbl2{};
  uvms::nav_status_t status{};
};

RawMessages MakeRawMessages() {
  RawMessages r;
  auto imu = [](int64_t seq) {
    uvms::imu_t m{};
    m.seq = seq;
    m.utime = seq * 100000;
    m.status = uvms::imu_t::STATUS_OK;
    m.num_samples = 2;
    m.sample_utime = {m.utime - 5000, m.utime};
    m.specific_force = {{0.0, 0.1, -9.81}, {0.01, 0.1, -9.8}};
    m.angular_rate = {{0.0, 0.0, 0.01}, {0.0, 0.001, 0.01}};
    return m;
  };
  r.imu0 = imu(0);
  r.imu1 = imu(1);
  r.imu2 = imu(2);
  auto& imu0 = r.imu0;
  imu0.num_samples = 1;  // the first packet: only the sample at t = 0
  imu0.sample_utime = {0};
  imu0.specific_force.resize(1);
  imu0.angular_rate.resize(1);
  auto& dvl = r.dvl;
  dvl.utime = 100000;
  dvl.seq = 0;
  dvl.velocity_valid = true;
  dvl.velocity[0] = 0.3;
  dvl.altitude = 4.5;
  dvl.num_beams = 4;
  dvl.beam_range = {4.9, 5.0, -1.0, 4.8};
  dvl.beam_velocity = {0.2, -0.2, 0.0, 0.21};
  dvl.beam_valid = {true, true, false, true};
  auto& depth = r.depth;
  depth.utime = 100000;
  depth.valid = true;
  depth.depth = 10.02;
  auto& ahrs = r.ahrs;
  ahrs.utime = 100000;
  ahrs.valid = true;
  ahrs.rpy[2] = 0.5;
  auto& usbl0 = r.usbl0;  // the first packet: the initial fix at t = 0
  usbl0.utime = 0;
  usbl0.num_fixes = 1;
  usbl0.fix_utime = {0};
  usbl0.fix_delivery_utime = {0};
  usbl0.fix_valid = {1};
  usbl0.position = {{1.0, 0.0, 10.0}};
  usbl0.slant_range = {10.05};
  usbl0.sigma = {0.1};
  auto& usbl1 = r.usbl1;  // an empty packet
  usbl1.utime = 100000;
  usbl1.seq = 1;
  r.usbl2 = usbl0;  // two fixes, the second one flagged bad
  auto& usbl2 = r.usbl2;
  usbl2.utime = 200000;
  usbl2.seq = 2;
  usbl2.num_fixes = 2;
  usbl2.fix_utime = {120000, 150000};
  usbl2.fix_delivery_utime = {190000, 200000};
  usbl2.fix_valid = {1, 0};
  usbl2.position = {{1.02, 0.0, 10.0}, {1.5, 0.3, 9.0}};
  usbl2.slant_range = {10.06, 9.2};
  usbl2.sigma = {0.1, 0.1};
  auto& status = r.status;
  status.utime = 100000;
  status.health = uvms::nav_status_t::HEALTH_OK;
  status.num_sensors = 5;
  status.accepted = {2, 1, 1, 1, 1};
  status.rejected = {0, 0, 0, 0, 0};
  status.last_nis = {0.0, 1.2, 0.3, 0.8, 2.1};
  status.last_innovation.assign(5, std::vector<double>(3, 0.01));
  status.time_since_usbl = 0.1;
  return r;
}

// A tick naming the raw messages of tick k.
uvms::tick_t RawTick(const uvms::tick_t& tick, int64_t k, bool lockstep) {
  uvms::tick_t t = tick;
  t.utime = k * 100000;
  t.tick = k;
  t.lockstep = lockstep;
  t.nav_utime = t.ft_utime = t.joints_utime = -1;
  t.imu_utime = t.usbl_utime = k * 100000;
  t.dvl_utime = t.depth_utime = t.ahrs_utime = k >= 1 ? 100000 : -1;
  return t;
}

// Every shipped scenario, merged, as a seed of the config fuzzer.
void WriteConfigSeeds(const fs::path& src, const fs::path& out) {
  fs::create_directories(out / "config");
  fs::create_directories(out / "messages");
  for (const auto& e : fs::directory_iterator(src / "config" / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    std::ofstream(out / "config" / e.path().filename())
        << uvms::config::Node::LoadFile(e.path()).Dump();
  }
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: uvms_fuzz_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path src = argv[1], out = argv[2];
  WriteConfigSeeds(src, out);
  const ControlMessages c = MakeControlMessages();
  const auto& [nav, ft, joints, tick, cmd, servo] = c;
  const RawMessages r = MakeRawMessages();
  const auto& [imu0, imu1, imu2, dvl, depth, ahrs, usbl0, usbl1, usbl2, status] = r;
  auto raw_tick = [&c](int64_t k, bool lockstep) { return RawTick(c.tick, k, lockstep); };

  auto records = [](auto... add) {  // each `add` appends one record
    std::vector<uint8_t> b;
    (add(&b), ...);
    return b;
  };
  auto rec = [](uint8_t selector, const auto& msg) {
    return [selector, msg](std::vector<uint8_t>* b) { Append(b, selector, msg); };
  };
  const std::vector<std::pair<std::string, std::vector<uint8_t>>> seeds = {
      {"sensors_tick_cmd",
       records(rec(1, nav), rec(2, ft), rec(3, joints), rec(4, tick), rec(0, cmd))},
      {"cmd", records(rec(0, cmd))},
      {"servo_cmd", records(rec(0, servo))},
      {"nav_tick", records(rec(1, nav), rec(4, tick))},
      {"joints_tick", records(rec(3, joints), rec(4, tick))},
      {"ft", records(rec(2, ft))},
      {"raw_sensors_ticks",
       records(rec(5, imu0), rec(9, usbl0), rec(4, raw_tick(0, true)), rec(5, imu1),
               rec(6, dvl), rec(7, depth), rec(8, ahrs), rec(9, usbl1), rec(4, raw_tick(1, true)),
               rec(10, status), rec(5, imu2), rec(9, usbl2), rec(4, raw_tick(2, true)))},
      // IMU 1 and USBL 1 arrive after the tick that names them (seq gap until then).
      {"raw_sensors_late",
       records(rec(5, imu0), rec(9, usbl0), rec(5, imu2), rec(6, dvl), rec(7, depth),
               rec(8, ahrs), rec(4, raw_tick(1, true)), rec(5, imu1), rec(9, usbl1),
               rec(4, raw_tick(1, true)), rec(4, raw_tick(1, true)))},
      // Real time: IMU 1 lost, skipped over.
      {"raw_sensors_realtime_gap",
       records(rec(5, imu0), rec(5, imu2), rec(9, usbl0), rec(9, usbl2),
               rec(4, raw_tick(2, false)), rec(5, imu1))},
      {"imu", records(rec(5, imu1))},
      {"dvl", records(rec(6, dvl))},
      {"depth_ahrs", records(rec(7, depth), rec(8, ahrs))},
      {"usbl_two_fixes", records(rec(9, usbl2))},
      {"nav_status", records(rec(10, status))},
  };
  for (const auto& [name, bytes] : seeds) Write(out / "messages" / (name + ".bin"), bytes);
  std::cout << "uvms_fuzz_seeds: seeds in " << out << "\n";
  return 0;
}
