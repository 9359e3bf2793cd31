// uvms_bus_inject: an intruder on the bus, for the security tests (docs/SECURITY.md).
//
// Plays one of three attacks for --duration seconds of wall time, then prints what it sent:
//   --forge-cmd V[,V...]  answers every SIM_TICK it hears with a <V>_CMD of that tick for
//                   each V (full thrust on every thruster), racing V's controller; forging every
//                   vehicle's command at once completes the tick before the controllers answer;
//   --forge-tick    re-publishes every SIM_TICK it hears as the end tick (end = true), which
//                   would stop every controller;
//   --replay LOG    re-publishes, byte for byte, the messages of LOG on the channels named by
//                   --channel (a recording of genuine, signed messages: a replay).
// With --key FILE --as SENDER the forged messages carry a trailer made with that key and
// sender id (a forger with a wrong key, or one claiming another's identity); without, they
// carry none. Not a tool for runs; it exists to show that the receivers drop such messages.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/replay/log_reader.h"
#include "uvms/tick_t.hpp"

namespace {

constexpr const char* kProcess = "uvms_bus_inject";
constexpr const char* kUsage =
    "usage: uvms_bus_inject (--forge-cmd V | --forge-tick | --replay LOG --channel CH[,CH...])\n"
    "                       [--key FILE --as SENDER] [--lcm-url URL] [--duration S]\n"
    "                       [--thrusters N] [--joints N] [--thrust F] [--rate HZ]\n"
    "  --forge-cmd V[,V...]  answer every SIM_TICK heard with a forged <V>_CMD of that tick,\n"
    "                   one per V, all at once\n"
    "  --forge-tick     re-publish every SIM_TICK heard with end = true\n"
    "  --replay LOG     re-publish LOG's messages on --channel, unchanged, at --rate (200 Hz)\n"
    "  --key FILE       sign the forged messages with this key (a wrong key) as --as SENDER\n"
    "  --duration S     wall seconds to run at most (10); a forger also stops 1.5 s after the\n"
    "                   last SIM_TICK it heard (the run is over)\n"
    "  --last-tick K    forge only in answer to ticks 0..K (so that every forgery reaches a\n"
    "                   receiver that is still running; default: every tick)\n"
    "  --thrusters N, --joints N, --thrust F  the forged command (8, 4, 80 N)\n"
    "prints 'uvms_bus_inject: sent N messages' at the end; exit 0, 2 bad arguments\n";

struct Options {
  std::string replay, key, as, lcm_url = uvms::bus::DefaultLcmUrl();
  std::vector<std::string> forge_cmd, channels;  // vehicles (--forge-cmd), channels (--replay)
  bool forge_tick = false;
  double duration_s = 10.0, thrust = 80.0, rate_hz = 200.0;
  int64_t last_tick = -1;  // -1: every tick
  int thrusters = 8, joints = 4;
};

[[noreturn]] void Usage(const std::string& why) {
  std::cerr << kProcess << ": error: " << why << "\n" << kUsage;
  std::exit(2);
}

double Number(const std::string& name, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v > 0)) Usage(name + " expects a number > 0, got '" + text + "'");
  return v;
}

// "A,B,,C" -> {A, B, C}.
std::vector<std::string> List(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (size_t p = 0; p <= text.size(); ++p) {
    if (p == text.size() || text[p] == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item += text[p];
    }
  }
  return out;
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--forge-cmd") o.forge_cmd = List(value());
    else if (a == "--forge-tick") o.forge_tick = true;
    else if (a == "--replay") o.replay = value();
    else if (a == "--channel") o.channels = List(value());
    else if (a == "--key") o.key = value();
    else if (a == "--as") o.as = value();
    else if (a == "--lcm-url") o.lcm_url = value();
    else if (a == "--duration") o.duration_s = Number(a, value());
    else if (a == "--thrust") o.thrust = Number(a, value());
    else if (a == "--rate") o.rate_hz = Number(a, value());
    else if (a == "--thrusters") o.thrusters = static_cast<int>(Number(a, value()));
    else if (a == "--joints") o.joints = static_cast<int>(Number(a, value()));
    else if (a == "--last-tick") o.last_tick = static_cast<int64_t>(Number(a, value()));
    else if (a == "-h" || a == "--help") { std::cout << kUsage; std::exit(0); }
    else Usage("unknown argument '" + a + "'");
  }
  const int modes = !o.forge_cmd.empty() + o.forge_tick + !o.replay.empty();
  if (modes != 1) Usage("give exactly one of --forge-cmd V, --forge-tick, --replay LOG");
  if (!o.replay.empty() && o.channels.empty()) Usage("--replay needs --channel");
  if (!o.key.empty() && o.as.empty()) Usage("--key needs --as SENDER (e.g. plant, ctrl:UVMS1)");
  return o;
}

// Publishes with the forger's trailer (or none).
class Forger {
 public:
  Forger(lcm::LCM* lcm, const Options& o) : lcm_(lcm) {
    if (!o.key.empty()) {
      try {
        auth_ = std::make_unique<uvms::bus::BusAuth>(uvms::bus::ReadBusKeyFile(o.key), o.as);
      } catch (const std::exception& e) {
        std::cerr << kProcess << ": error: --key: " << e.what() << std::endl;
        std::exit(2);
      }
    }
  }
  template <class T>
  void Publish(const std::string& channel, const T& msg) {
    std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    if (auth_) {
      std::vector<uint8_t> signed_buf;
      auth_->Sign(channel, buf.data(), buf.size(), &signed_buf);
      buf.swap(signed_buf);
    }
    lcm_->publish(channel, buf.data(), static_cast<unsigned int>(buf.size()));
    ++sent_;
  }
  int64_t sent_ = 0;

 private:
  lcm::LCM* lcm_;
  std::unique_ptr<uvms::bus::BusAuth> auth_;
};

struct TickListener {
  Forger* forger;
  const Options* o;
  int64_t last_tick = -2;
  std::chrono::steady_clock::time_point last_wall{};
  bool heard = false;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    uvms::tick_t tick;
    if (tick.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return;
    if (tick.end || tick.tick == last_tick) return;  // once per tick (not its re-publications)
    heard = true;
    last_wall = std::chrono::steady_clock::now();
    if (o->last_tick >= 0 && tick.tick > o->last_tick) return;
    last_tick = tick.tick;
    if (!o->forge_cmd.empty()) {
      uvms::actuator_cmd_t cmd{};
      cmd.utime = tick.utime;
      cmd.tick = tick.tick;
      cmd.num_thrusters = o->thrusters;
      cmd.thrust.assign(static_cast<size_t>(o->thrusters), o->thrust);
      cmd.num_joints = o->joints;
      cmd.joint_torque.assign(static_cast<size_t>(o->joints), 0.0);
      cmd.num_joint_refs = 0;
      for (const std::string& v : o->forge_cmd) forger->Publish(uvms::bus::CmdChannel(v), cmd);
    } else {
      uvms::tick_t forged = tick;
      forged.end = true;
      forger->Publish(uvms::bus::kTickChannel, forged);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  std::unique_ptr<lcm::LCM> lcm = uvms::bus::OpenLcmOrExit(o.lcm_url, kProcess);
  Forger forger(lcm.get(), o);
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(o.duration_s));
  if (!o.replay.empty()) {
    // Read the recording first (the messages as they were on the wire, trailers included).
    std::vector<std::pair<std::string, std::vector<uint8_t>>> msgs;
    uvms::replay::LogReader reader(o.replay);
    while (const uvms::replay::LogEvent* ev = reader.Next()) {
      for (const std::string& c : o.channels) {
        if (ev->channel == c) {
          const auto* d = static_cast<const uint8_t*>(ev->data);
          msgs.emplace_back(ev->channel, std::vector<uint8_t>(d, d + ev->datalen));
        }
      }
    }
    if (!reader.error().empty() && reader.events() == 0) {
      std::cerr << kProcess << ": error: " << reader.error() << std::endl;
      return 2;
    }
    std::cerr << kProcess << ": replaying " << msgs.size() << " recorded messages" << std::endl;
    const auto period = std::chrono::duration<double>(1.0 / o.rate_hz);
    for (const auto& m : msgs) {
      if (std::chrono::steady_clock::now() >= end) break;
      lcm->publish(m.first, m.second.data(), static_cast<unsigned int>(m.second.size()));
      ++forger.sent_;
      std::this_thread::sleep_for(period);
    }
  } else {
    TickListener listener{&forger, &o};
    lcm->subscribe(uvms::bus::kTickChannel, &TickListener::Handle, &listener);
    std::cout << kProcess << ": listening" << std::endl;  // the tests wait for this line
    while (std::chrono::steady_clock::now() < end) {
      lcm->handleTimeout(50);
      if (listener.heard &&
          std::chrono::steady_clock::now() - listener.last_wall > std::chrono::milliseconds(1500)) {
        break;
      }
    }
  }
  std::cout << kProcess << ": sent " << forger.sent_ << " messages" << std::endl;
  return 0;
}
