// uvms_cmd_player: answers SIM_TICK with scripted <V>_CMD messages in lockstep, in place of the
// controllers, so that the plant runs alone (system identification, tests, benchmarks).
// The parsing lives in cmd_script.{h,cc}; this file only parses flags and runs the loop.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "cmd_script.h"
#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"

namespace uvms::tools {
namespace {

constexpr const char* kProcess = "uvms_cmd_player";
constexpr int kExitEnd = 0;          // the end tick arrived
constexpr int kExitBadInput = 2;     // bad flags, bad CSV or log
constexpr int kExitIdle = 4;         // no SIM_TICK for --idle-timeout
constexpr int kExitLcmFailed = 5;    // lcm handle() failed
constexpr double kDefaultIdleTimeout_s = 10.0;
constexpr auto kHelloPeriod = std::chrono::milliseconds(200);
constexpr int kHandleTimeout_ms = 50;

void PrintHelp(std::ostream& out) {
  out << "Usage: " << kProcess
      << " --vehicles V1[,V2...] (--csv FILE | --log FILE.lcm) [--lcm-url URL]\n"
         "                       [--idle-timeout S]\n"
         "\n"
         "Plays <V>_CMD in lockstep in place of the controllers (uvms_ctrl), so that the plant\n"
         "runs alone: system identification, tests, benchmarks. One lockstep client per vehicle\n"
         "says hello (<V>_CMD with tick -1) every 0.2 s until the first SIM_TICK, then answers\n"
         "every tick k with that vehicle's scripted command (tick and utime echoed).\n"
         "\n"
         "Options:\n"
         "  --vehicles LIST     comma-separated vehicle names, e.g. UVMS0,UVMS1 (required)\n"
         "  --csv FILE          commands from a CSV script (format below)\n"
         "  --log FILE.lcm      commands from the <V>_CMD messages of an LCM log (lcm-logger);\n"
         "                      tick k is answered with the recorded command of tick k; a tick\n"
         "                      missing from the log holds the previous recorded command (counted\n"
         "                      and reported at the end); hellos (tick -1) are skipped\n"
         "  --lcm-url URL       LCM URL (default: $UVMS_LCM_URL, else $LCM_DEFAULT_URL, else\n"
         "                      " << bus::kDefaultLcmUrl << ")\n"
         "  --idle-timeout S    exit 4 when no SIM_TICK arrives for S seconds of wall time\n"
         "                      (default " << kDefaultIdleTimeout_s << ")\n"
         "  --bus-key FILE      authenticated bus (docs/SECURITY.md): sign each <V>_CMD as V's\n"
         "                      controller with the run's key, verify SIM_TICK\n"
         "  -h, --help          this text\n"
         "\n"
         "CSV script:\n"
         "  The first line that is not blank and not a '#' comment is the header,\n"
         "  t,vehicle,thrust_0,...,thrust_<n-1>,tau_0,...,tau_<m-1>: n thrusters and m joints,\n"
         "  the played vehicles' own (the plant refuses other counts), e.g. for the\n"
         "  BlueROV2 Heavy with the 4-joint arm:\n"
         "    " << CsvHeader(bus::ActuatorCounts{8, 4}) << "\n"
         "  Each further line is one row of 2 + n + m fields:\n"
         "    t          simulation time [s], finite, >= 0: the row applies from t on\n"
         "    vehicle    one of --vehicles\n"
         "    thrust_j   setpoint of thruster j [N] (n values, the vehicle's thruster order;\n"
         "               n = the vehicles' thrusters.layout, e.g. 8 for the BlueROV2 Heavy)\n"
         "    tau_j      torque setpoint of arm joint j [N m] (m values, the arm's DH rows)\n"
         "  Zero-order hold: a tick at time t_k gets the last row of its vehicle with t <= t_k\n"
         "  (times compared in whole microseconds); before a vehicle's first row its command is\n"
         "  zero. Each vehicle needs at least one row; the rows of one vehicle must have strictly\n"
         "  increasing t (vehicles may interleave). Blank lines and lines starting with '#' are\n"
         "  ignored. Example:\n"
         "    t,vehicle,thrust_0,thrust_1,thrust_2,thrust_3,thrust_4,thrust_5,thrust_6,thrust_7,"
         "tau_0,tau_1,tau_2,tau_3\n"
         "    0,UVMS0,0,0,0,0,0,0,0,0,0,0,0,0\n"
         "    # from t = 1.5 s: surge ahead (default BlueROV2 Heavy thruster layout)\n"
         "    1.5,UVMS0,10,10,-10,-10,0,0,0,0,0,0,0,0\n"
         "\n"
         "Exit codes: 0 after the end tick; 2 bad flags or bad input (reported as FILE:LINE,\n"
         "before LCM is opened); 3 LCM does not work (cause and fix printed); 4 idle timeout;\n"
         "5 LCM handle error.\n";
}

[[noreturn]] void UsageError(const std::string& what) {
  std::cerr << kProcess << ": error: " << what << " (see " << kProcess << " --help)"
            << std::endl;
  std::exit(kExitBadInput);
}

struct Options {
  std::vector<std::string> vehicles;
  std::string csv;
  std::string log;
  std::string lcm_url;
  double idle_timeout_s = kDefaultIdleTimeout_s;
  std::string bus_key;
};

std::vector<std::string> SplitVehicles(const std::string& list) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  size_t start = 0;
  for (;;) {
    const size_t comma = list.find(',', start);
    const std::string name = list.substr(start, comma == std::string::npos ? comma : comma - start);
    if (!bus::IsValidVehicleName(name)) {
      UsageError("--vehicles: '" + name +
                 "' is not a vehicle name ([A-Za-z][A-Za-z0-9_]*, at most 48 characters)");
    }
    if (!seen.insert(name).second) UsageError("--vehicles: '" + name + "' is listed twice");
    out.push_back(name);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Options ParseArgs(int argc, char** argv) {
  Options o;
  o.lcm_url = bus::DefaultLcmUrl();
  bool have_vehicles = false;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      PrintHelp(std::cout);
      std::exit(0);
    }
    std::string value;
    bool inline_value = false;
    const auto eq = arg.find('=');
    if (arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    auto next = [&]() -> std::string {
      if (inline_value) return value;
      if (i + 1 >= argc) UsageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--vehicles") {
      o.vehicles = SplitVehicles(next());
      have_vehicles = true;
    } else if (arg == "--csv") {
      o.csv = next();
      if (o.csv.empty()) UsageError("--csv needs a file name");
    } else if (arg == "--log") {
      o.log = next();
      if (o.log.empty()) UsageError("--log needs a file name");
    } else if (arg == "--lcm-url") {
      o.lcm_url = next();
    } else if (arg == "--bus-key") {
      o.bus_key = next();
    } else if (arg == "--idle-timeout") {
      const std::string text = next();
      char* end = nullptr;
      o.idle_timeout_s = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(o.idle_timeout_s) ||
          o.idle_timeout_s <= 0.0) {
        UsageError("--idle-timeout: '" + text + "' is not a positive number of seconds");
      }
    } else {
      UsageError("unknown argument '" + std::string(argv[i]) + "'");
    }
  }
  if (!have_vehicles) UsageError("--vehicles is required");
  if (o.csv.empty() == o.log.empty()) UsageError("give exactly one of --csv FILE and --log FILE");
  return o;
}

// Records when SIM_TICK last arrived (wall clock, for the hello and idle logic only).
struct TickWatch {
  bool got_tick = false;
  std::chrono::steady_clock::time_point last_wall{};
  void Handle(const lcm::ReceiveBuffer*, const std::string&, const tick_t*) {
    got_tick = true;
    last_wall = std::chrono::steady_clock::now();
  }
};

int DoMain(int argc, char** argv) {
  const Options options = ParseArgs(argc, argv);
  // The key first: a bad key file is refused before anything is read.
  if (!options.bus_key.empty()) {
    bus::ApplyBusSecurityOrExit(options.bus_key, "", "tool:uvms_cmd_player", kProcess);
    bus::ProcessBusAuth()->set_sign_as_owner(true);  // it stands in for the controllers
  }

  // Read and check the whole script before touching the network.
  std::unique_ptr<CommandSource> source;
  try {
    if (!options.csv.empty()) {
      source = std::make_unique<CsvCommandScript>(
          CsvCommandScript::Load(options.csv, options.vehicles));
    } else {
      source =
          std::make_unique<LoggedCommands>(LoggedCommands::Load(options.log, options.vehicles, {"--log", "--vehicles"}));
    }
  } catch (const CmdScriptError& e) {
    std::cerr << kProcess << ": error: " << e.what() << std::endl;
    return kExitBadInput;
  }

  std::unique_ptr<lcm::LCM> lcm = bus::OpenLcmOrExit(options.lcm_url, kProcess);
  TickWatch watch;
  lcm::Subscription* watch_sub = lcm->subscribe(bus::kTickChannel, &TickWatch::Handle, &watch);

  std::map<std::string, int> missing;  // per vehicle: ticks without a script entry
  std::vector<std::unique_ptr<bus::LockstepClient>> clients;
  for (const auto& v : options.vehicles) {
    missing[v] = 0;
    clients.push_back(std::make_unique<bus::LockstepClient>(
        lcm.get(), v, source->counts(v).joints, [&source, &missing, v](const tick_t& tick, const bus::SensorSnapshot&) {
          ScriptedCommand c = source->CommandFor(v, tick.tick, tick.utime);
          if (c.missing) ++missing[v];
          return c.cmd;
        }));
  }

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto next_hello = start;
  auto all_finished = [&clients] {
    for (const auto& c : clients) {
      if (!c->finished()) return false;
    }
    return true;
  };
  int rc = kExitEnd;
  while (!all_finished()) {
    const auto now = Clock::now();
    if (!watch.got_tick && now >= next_hello) {
      for (auto& c : clients) c->SendHello();
      next_hello = now + kHelloPeriod;
    }
    const double idle_s =
        std::chrono::duration<double>(now - (watch.got_tick ? watch.last_wall : start)).count();
    if (idle_s > options.idle_timeout_s) {
      std::cerr << kProcess << ": error: no " << bus::kTickChannel << " for "
                << options.idle_timeout_s << " s on " << options.lcm_url << " ("
                << (watch.got_tick ? "last tick " + std::to_string(clients.front()->last_tick())
                                   : std::string("none heard yet"))
                << "): the plant is gone or on another LCM URL; exiting" << std::endl;
      rc = kExitIdle;
      break;
    }
    if (lcm->handleTimeout(kHandleTimeout_ms) < 0) {
      std::cerr << kProcess << ": error: LCM handle failed on " << options.lcm_url
                << "; exiting" << std::endl;
      rc = kExitLcmFailed;
      break;
    }
  }

  for (size_t i = 0; i < clients.size(); ++i) {
    // The step function runs once per tick, so each tick without an entry counts once.
    const std::string& v = options.vehicles[i];
    if (missing[v] > 0) {
      std::cerr << kProcess << ": warning: " << v << ": " << missing[v] << " of "
                << clients[i]->steps()
                << " ticks had no scripted command ("
                << (options.csv.empty() ? "not in the log: held the previous recorded command"
                                        : "before the vehicle's first CSV row: zero command")
                << ")" << std::endl;
    }
  }
  if (rc == kExitEnd) {
    std::cout << kProcess << ": end tick received after " << clients.front()->steps()
              << " ticks" << std::endl;
  }
  clients.clear();
  lcm->unsubscribe(watch_sub);
  return rc;
}

}  // namespace
}  // namespace uvms::tools

int main(int argc, char** argv) { return uvms::tools::DoMain(argc, argv); }
