// uvms_inject_bad: a third party on the bus that publishes invalid messages during a run, for
// test/faults_input/bad_messages.sh. On every EVERY-th SIM_TICK (first publication, from tick
// FROM on) it publishes one bad message of each requested kind, cycling through the variants
// below (NaN, infinity, wrong array lengths, negative times), until COUNT of each are out; then
// it waits for the end tick and prints what it sent: "KIND SENT" per line.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/bus/channels.h"
#include "uvms/joint_state_t.hpp"
#include "uvms/nav_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/wrench_t.hpp"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr const char* kUsage =
    "usage: uvms_inject_bad --lcm-url URL [--cmd V] [--nav V] [--ft V] [--joints V] [--tick]\n"
    "                       [--from K] [--every N] [--count C]\n"
    "  --cmd V     bad V_CMD (answering the tick just seen) into the plant\n"
    "  --nav/--ft/--joints V   bad V_NAV / V_FT / V_JOINTS into V's controller\n"
    "  --tick      bad SIM_TICK into every controller\n"
    "  defaults: --from 20 --every 10 --count 8\n";

struct Injector {
  lcm::LCM* lcm;
  std::string cmd, nav, ft, joints;
  bool tick = false;
  int64_t from = 20, every = 10;
  int count = 8;
  std::map<std::string, int> sent;
  bool done = false;

  bool Due(const std::string& kind) {
    if (sent[kind] >= count) return false;
    ++sent[kind];
    return true;
  }

  void OnTick(const lcm::ReceiveBuffer*, const std::string&, const uvms::tick_t* t) {
    if (t->end) {
      done = true;
      return;
    }
    if (t->attempt != 0 || t->tick < from || (t->tick - from) % every != 0) return;
    if (!cmd.empty() && Due("cmd")) {
      const int i = sent["cmd"] - 1;
      uvms::actuator_cmd_t c{};
      c.utime = t->utime;
      c.tick = t->tick;
      c.num_thrusters = i % 4 == 1 ? 3 : 8;  // variant 1: wrong length
      c.thrust.assign(c.num_thrusters, 1.0);
      c.num_joints = 4;
      c.joint_torque.assign(4, 0.0);
      if (i % 4 == 0) c.thrust[5] = kNaN;
      if (i % 4 == 2) c.joint_torque[1] = kInf;
      if (i % 4 == 3) {  // variant 3: a joint-servo reference of the wrong length
        c.num_joint_refs = 2;
        c.joint_position.assign(2, 0.0);
      }
      lcm->publish(uvms::bus::CmdChannel(cmd), &c);
    }
    if (!nav.empty() && Due("nav")) {
      const int i = sent["nav"] - 1;
      uvms::nav_t n{};
      n.utime = t->utime;
      n.altitude = 5.0;
      if (i % 4 == 0) n.position[0] = kNaN;
      if (i % 4 == 1) n.rpy[2] = kInf;
      if (i % 4 == 2) n.angular_velocity[1] = kNaN;
      if (i % 4 == 3) n.utime = -1;
      lcm->publish(uvms::bus::NavChannel(nav), &n);
    }
    if (!ft.empty() && Due("ft")) {
      uvms::wrench_t w{};
      w.utime = t->utime;
      if (sent["ft"] % 2 == 1) w.force[1] = kNaN; else w.torque[2] = -kInf;
      lcm->publish(uvms::bus::FtChannel(ft), &w);
    }
    if (!joints.empty() && Due("joints")) {
      const int i = sent["joints"] - 1;
      uvms::joint_state_t j{};
      j.utime = t->utime;
      j.num_joints = i % 3 == 0 ? 3 : i % 3 == 1 ? 5 : 4;
      j.position.assign(j.num_joints, 0.1);
      j.velocity.assign(j.num_joints, 0.0);
      j.effort.assign(j.num_joints, 0.0);
      if (i % 3 == 2) j.velocity[2] = kNaN;
      lcm->publish(uvms::bus::JointsChannel(joints), &j);
    }
    if (tick && Due("tick")) {
      const int i = sent["tick"] - 1;
      uvms::tick_t b = *t;
      b.tick = t->tick + 1;
      if (i % 3 == 0) b.dt = kNaN;
      if (i % 3 == 1) b.dt = 0.0;
      if (i % 3 == 2) b.tick = -7;
      lcm->publish(uvms::bus::kTickChannel, &b);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string url;
  Injector inj;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "uvms_inject_bad: error: " << a << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--lcm-url") url = value();
    else if (a == "--cmd") inj.cmd = value();
    else if (a == "--nav") inj.nav = value();
    else if (a == "--ft") inj.ft = value();
    else if (a == "--joints") inj.joints = value();
    else if (a == "--tick") inj.tick = true;
    else if (a == "--from") inj.from = std::atoll(value().c_str());
    else if (a == "--every") inj.every = std::max(1LL, std::atoll(value().c_str()));
    else if (a == "--count") inj.count = std::atoi(value().c_str());
    else {
      std::cerr << "uvms_inject_bad: error: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (url.empty()) {
    std::cerr << "uvms_inject_bad: error: --lcm-url is required\n" << kUsage;
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "uvms_inject_bad: error: cannot open " << url << "\n";
    return 3;
  }
  inj.lcm = &lcm;
  lcm.subscribe(uvms::bus::kTickChannel, &Injector::OnTick, &inj);
  int idle_ms = 0;
  while (!inj.done && idle_ms < 120000) {
    idle_ms = lcm.handleTimeout(100) > 0 ? 0 : idle_ms + 100;
  }
  for (const auto& [kind, n] : inj.sent) std::cout << kind << " " << n << "\n";
  return inj.done ? 0 : 4;
}
