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
#include "uvms/config/config.h"
#include "uvms/joint_state_t.hpp"
#include "uvms/nav_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/wrench_t.hpp"

namespace {

namespace fs = std::filesystem;

// Selectors as in fuzz_messages.cc: 0 CMD, 1 NAV, 2 FT, 3 JOINTS, 4 SIM_TICK.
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

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: uvms_fuzz_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path src = argv[1], out = argv[2];
  fs::create_directories(out / "config");
  fs::create_directories(out / "messages");
  for (const auto& e : fs::directory_iterator(src / "config" / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    std::ofstream(out / "config" / e.path().filename())
        << uvms::config::Node::LoadFile(e.path()).Dump();
  }
  uvms::nav_t nav{};
  nav.utime = 100000;
  nav.position[0] = 1.0;
  nav.position[2] = 10.0;
  nav.rpy[2] = 0.5;
  nav.altitude = 9.5;
  uvms::wrench_t ft{};
  ft.utime = 100000;
  ft.force[2] = -12.0;
  uvms::joint_state_t joints{};
  joints.utime = 100000;
  joints.num_joints = 4;
  joints.position = {0.0, 2.5, 1.5, 0.0};
  joints.velocity = {0.0, 0.0, 0.0, 0.0};
  joints.effort = {0.1, 0.2, 0.3, 0.4};
  uvms::tick_t tick{};
  tick.utime = 100000;
  tick.tick = 1;
  tick.dt = 0.1;
  tick.lockstep = true;
  uvms::actuator_cmd_t cmd{};
  cmd.utime = 100000;
  cmd.tick = 1;
  cmd.num_thrusters = 8;
  cmd.thrust.assign(8, 1.5);
  cmd.num_joints = 4;
  cmd.joint_torque.assign(4, 0.1);
  uvms::actuator_cmd_t servo = cmd;
  servo.num_joint_refs = 4;
  servo.joint_position = {0.0, 2.5, 1.5, 0.0};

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
  };
  for (const auto& [name, bytes] : seeds) Write(out / "messages" / (name + ".bin"), bytes);
  std::cout << "uvms_fuzz_seeds: seeds in " << out << "\n";
  return 0;
}
