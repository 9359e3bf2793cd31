// uvms_plant: the ocean and the hardware on the LCM bus. A thin front end around
// uvms::plant::Plant: parse flags, load the scenario, run the lockstep (or real-time) loop,
// convert readings and commands to and from the bus types (docs/ICD.md).
#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iomanip>
#include <sstream>
#include <iostream>
#include <string>
#include <thread>

#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/command_messages.h"
#include "uvms/bus/events.h"
#include "uvms/bus/host_sockets.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/plant_messages.h"
#include "uvms/bus/sensor_messages.h"
#include "uvms/bus/validate.h"
#include "uvms/common/cpu_time.h"
#include "uvms/common/progress.h"
#include "uvms/config/config.h"
#include "uvms/config/models.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/raw_sensor_suite.h"
#include "uvms/plant/truth_perturbation.h"
#include "uvms/replay/logged_commands.h"

namespace {

using uvms::bus::LockstepServer;
using uvms::bus::TickResult;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int sig) { g_stop = sig; }

constexpr const char* kUsage =
    "usage: uvms_plant --config SCENARIO.yaml [--realtime [--speed X]] [--duration S]\n"
    "                  [--lcm-url URL] [--world-out FILE.bt] [--commands-from RUN.lcm]\n"
    "  --config     scenario file (config/scenarios/*.yaml)\n"
    "  --realtime   pace ticks to the wall clock and use the newest commands (default: lockstep)\n"
    "  --speed X    real-time factor target in --realtime mode (default 1)\n"
    "  --duration S simulated seconds (default: sim.duration_s of the scenario)\n"
    "  --lcm-url    LCM URL (default $UVMS_LCM_URL or udpm://239.255.76.67:7667?ttl=0)\n"
    "  --world-out  where to save the rasterised OctoMap (default world.bt; '' = do not save)\n"
    "  --commands-from RUN.lcm  play the <V>_CMD of a recorded run instead of waiting for\n"
    "               controllers (tick k gets the command recorded for tick k); everything is\n"
    "               published as in lockstep, nothing is awaited (benchmarks: the plant alone)\n"
    "  --receiver-wait on|off  lockstep: before a tick, wait while another process's socket on\n"
    "               the bus (this host) holds >= 1/4 of the logger's receive buffer unread, so that\n"
    "               a logger that falls behind loses nothing (default on; docs/RELIABILITY.md)\n"
    "  --check      load the scenario, build the world and the start, then exit (0 = valid)\n"
    "  --list-vehicles  print 'NAME ROLE' per vehicle and exit\n"
    "  --nav-source     print sensors.nav.source (plant or onboard) and exit\n"
    "  --comms          print 'acoustic' if the scenario has a comms section (uvms_acomms), else 'none'\n"
    "  --key-report F   with --check: write how the loader used each key to F (test/faults_input)\n"
    "  --print-config   print the merged config (the file with its includes, as the loader\n"
    "                   reads it) as JSON on stdout and exit; checks the syntax and the\n"
    "                   includes only (--check checks the settings); numbers are numbers,\n"
    "                   true/false booleans, other scalars strings (config.h Node::ToJson)\n"
    "  --print-truth    print the truth the plant simulates (each vehicle's and the object's\n"
    "                   dynamic parameters after truth_perturbation, the factors applied, the\n"
    "                   faults, degraded_vehicles) as JSON and exit (a run's truth.json)\n"
    "  --print-belief   print what the controllers and navigation processes may read: the\n"
    "                   merged config with its nominal: sections, without the truth sections\n"
    "                   (config/models.h BeliefOnly), as JSON, and exit (a run's belief.json,\n"
    "                   the config run_scenario.sh gives every uvms_ctrl and uvms_nav)\n"
    "  --bus-key FILE   authenticated bus: sign every message with the run's key (FILE: 32..4096\n"
    "                   bytes, mode 0600), drop received ones that fail (docs/SECURITY.md)\n"
    "  --bus-allow-sources CH=ADDR[,ADDR][;CH=...]  accept CH only from these IPv4 addresses\n"
    "exit codes: 0 done, 2 bad config or arguments, 3 LCM unusable, 4 a controller never said\n"
    "hello, 5 a controller was lost (sim.lockstep.on_lost: abort; lockstep or real time), 130/143\n"
    "interrupted\n"
    "real time: the end lines give the deadline misses (physics late, commands late per vehicle)\n"
    "and the achieved speed; below 0.9 x --speed over 3 s it says 'cannot keep real time' once\n"
    "environment: UVMS_BUS_DROP, UVMS_BUS_DELAY_MS, UVMS_BUS_SEED make the bus lossy (tests;\n"
    "docs/RELIABILITY.md)\n";

// CPU seconds of this process (user + system).
constexpr auto& CpuSeconds = uvms::cpu::ProcessSeconds;

// "median X us, p99 Y us, total Z s" of the lockstep round trips (empty if none).
std::string RoundTripSummary(std::vector<double> s) {
  if (s.empty()) return "";
  std::sort(s.begin(), s.end());
  auto at = [&](double q) { return s[std::min(s.size() - 1, static_cast<size_t>(q * s.size()))]; };
  double total = 0.0;
  for (double x : s) total += x;
  return ", lockstep round trip median " + std::to_string(at(0.5) * 1e6) + " us, p99 " +
         std::to_string(at(0.99) * 1e6) + " us, total " + std::to_string(total) + " s";
}

using uvms::bus::ToUtime;

struct Options {
  std::string config;
  bool realtime = false;
  double speed = 1.0;
  double duration = -1.0;
  std::string lcm_url = uvms::bus::DefaultLcmUrl();
  std::string world_out = "world.bt";
  std::string commands_from;
  bool check = false;
  bool list_vehicles = false;
  bool nav_source = false;
  bool comms = false;
  bool print_config = false;
  bool print_truth = false;
  bool print_belief = false;
  std::string key_report;
  std::string bus_key, bus_allow_sources;
  bool receiver_wait = true;
};

bool ParseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "uvms_plant: error: " << name << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](const char* name) {
      const std::string s = value(name);
      char* end = nullptr;
      const double d = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !std::isfinite(d) || d <= 0) {
        std::cerr << "uvms_plant: error: " << name << " expects a number > 0, got '" << s << "'\n";
        std::exit(2);
      }
      return d;
    };
    if (a == "--config") o->config = value("--config");
    else if (a == "--realtime") o->realtime = true;
    else if (a == "--speed") o->speed = number("--speed");
    else if (a == "--duration") o->duration = number("--duration");
    else if (a == "--lcm-url") o->lcm_url = value("--lcm-url");
    else if (a == "--world-out") o->world_out = value("--world-out");
    else if (a == "--commands-from") o->commands_from = value("--commands-from");
    else if (a == "--check") o->check = true;
    else if (a == "--list-vehicles") o->list_vehicles = true;
    else if (a == "--nav-source") o->nav_source = true;
    else if (a == "--comms") o->comms = true;
    else if (a == "--print-config") o->print_config = true;
    else if (a == "--print-truth") o->print_truth = true;
    else if (a == "--print-belief") o->print_belief = true;
    else if (a == "--key-report") o->key_report = value("--key-report");
    else if (a == "--bus-key") o->bus_key = value("--bus-key");
    else if (a == "--bus-allow-sources") o->bus_allow_sources = value("--bus-allow-sources");
    else if (a == "--receiver-wait") {
      const std::string v = value("--receiver-wait");
      if (v != "on" && v != "off") {
        std::cerr << "uvms_plant: error: --receiver-wait expects on or off, got '" << v << "'\n";
        std::exit(2);
      }
      o->receiver_wait = v == "on";
    }
    else if (a == "-h" || a == "--help") { std::cout << kUsage; std::exit(0); }
    else {
      std::cerr << "uvms_plant: error: unknown argument '" << a << "'\n" << kUsage;
      return false;
    }
  }
  if (!o->commands_from.empty() && o->realtime) {
    std::cerr << "uvms_plant: error: --commands-from and --realtime exclude each other\n";
    return false;
  }
  if (o->config.empty()) {
    std::cerr << "uvms_plant: error: --config SCENARIO.yaml is required\n" << kUsage;
    return false;
  }
  // A bad key file or allowlist is refused before anything else (also with --check).
  uvms::bus::CheckBusSecurityOrExit(o->bus_key, o->bus_allow_sources, "uvms_plant");
  return true;
}

// The plant's truth sample as the bus's plain values (uvms/bus/plant_messages.h).
uvms::bus::TruthValues ToTruthValues(const uvms::plant::TruthSample& s) {
  uvms::bus::TruthValues m;
  m.t = s.t;
  m.has_object = s.has_object;
  m.p_WO = s.p_WO;
  m.rpy_WO = s.rpy_WO;
  m.v_WO_W = s.v_WO_W;
  m.w_WO_W = s.w_WO_W;
  m.p_WB = s.p_WB;
  m.rpy_WB = s.rpy_WB;
  m.v_WB_B = s.v_WB_B;
  m.q_m = s.q_m;
  m.thrust = s.thrust;
  m.vehicle_clearance = s.vehicle_clearance;
  m.current_W = s.current_W;
  m.min_clearance = s.min_clearance;
  m.object_clearance = s.object_clearance;
  m.collision_count = s.collision_count;
  m.max_grasp_error = s.max_grasp_error;
  return m;
}

// What main works with once the scenario is loaded.
struct Setup {
  uvms::plant::PlantConfig cfg;
  std::unique_ptr<uvms::plant::Plant> plant;
  std::unique_ptr<uvms::replay::LoggedCommands> replay;  // --commands-from
};

// 1. Config and plant: every error here ends with exit code 2, before anything starts; the
// query flags (--print-config, --nav-source, --comms, --list-vehicles, --check) answer and end
// with 0.
// Returns -1 to go on, else the exit code.
int LoadScenario(const Options& opt, Setup* setup) {
  auto& cfg = setup->cfg;
  // The merged tree as JSON: also for a file that is not a whole scenario (config/params/).
  // --print-config with the belief sections defaulted (config::WithNominalDefaults: config.json
  // records what the controllers believe as well as the truth); --print-belief without the
  // truth sections (config::BeliefOnly: what a controller is given).
  if (opt.print_config || opt.print_belief) {
    try {
      const auto root = uvms::config::Node::LoadFile(opt.config);
      std::cout << (opt.print_belief ? uvms::config::BeliefOnly(root)
                                     : uvms::config::WithNominalDefaults(root))
                       .ToJson()
                << std::flush;
    } catch (const uvms::config::ConfigError& e) {
      std::cerr << "uvms_plant: config error: " << e.what() << std::endl;
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "uvms_plant: config error: " << opt.config << ": " << e.what() << std::endl;
      return 2;
    }
    return std::cout ? 0 : 1;
  }
  if (!opt.key_report.empty()) uvms::config::StartKeyUseLog();
  try {
    const auto root = uvms::config::Node::LoadFile(opt.config);
    cfg = uvms::plant::LoadPlantConfig(root);
    if (opt.print_truth) {  // the config alone (the world need not be built)
      std::cout << uvms::plant::TruthJson(cfg) << std::flush;
      return std::cout ? 0 : 1;
    }
    // The queries of the config alone answer before the world is built (run_scenario.sh asks
    // them after --check, which builds it).
    if (opt.nav_source) {
      std::cout << cfg.sensors.nav_source << "\n";
      return 0;
    }
    if (opt.comms) {
      std::cout << (cfg.comms ? "acoustic" : "none") << "\n";
      return 0;
    }
    if (opt.list_vehicles) {
      for (const auto& v : cfg.vehicles) std::cout << v.name << " " << v.role << "\n";
      return 0;
    }
    if (opt.duration > 0) cfg.sim.duration_s = opt.duration;
    setup->plant = std::make_unique<uvms::plant::Plant>(cfg);
  } catch (const uvms::config::ConfigError& e) {
    std::cerr << "uvms_plant: config error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "uvms_plant: config error: " << opt.config << ": " << e.what() << std::endl;
    return 2;
  }
  if (opt.check) {
    if (!opt.key_report.empty()) uvms::config::WriteKeyUses(opt.key_report);
    std::cout << "uvms_plant: " << opt.config << ": valid (" << cfg.vehicles.size() << " vehicles, "
              << setup->plant->world().OccupiedLeaves().size() << " occupied leaves)\n";
    return 0;
  }
  if (!opt.world_out.empty()) {
    try {
      setup->plant->world().Save(opt.world_out);
    } catch (const std::exception& e) {
      std::cerr << "uvms_plant: error: cannot save the world to '" << opt.world_out
                << "': " << e.what() << std::endl;
      return 2;
    }
  }
  return -1;
}

// --commands-from: the recorded <V>_CMD of every vehicle. Returns -1 to go on, else 2.
int LoadReplay(const Options& opt, Setup* setup) {
  if (opt.commands_from.empty()) return -1;
  std::vector<std::string> names;
  for (const auto& v : setup->cfg.vehicles) names.push_back(v.name);
  try {
    setup->replay = std::make_unique<uvms::replay::LoggedCommands>(uvms::replay::LoggedCommands::Load(
        opt.commands_from, names, {"--commands-from", "the scenario's vehicles"}));
  } catch (const std::exception& e) {
    std::cerr << "uvms_plant: error: --commands-from: " << e.what() << std::endl;
    return 2;
  }
  // Every recorded command must fit its vehicle as this scenario builds it (its thrusters, its
  // arm), as the lockstep server would check it on the bus.
  for (size_t i = 0; i < names.size(); ++i) {
    const int v = static_cast<int>(i);
    const uvms::bus::ActuatorCounts counts{setup->plant->num_thrusters(v), setup->plant->num_joints(v)};
    for (const auto& [tick, cmd] : setup->replay->commands(names[i])) {
      const std::string bad = uvms::bus::CheckCommand(cmd, uvms::bus::CmdChannel(names[i]), counts);
      if (!bad.empty()) {
        std::cerr << "uvms_plant: error: --commands-from: " << opt.commands_from << ": tick " << tick
                  << ": " << bad << std::endl;
        return 2;
      }
    }
  }
  return -1;
}

// 2. The bus: the lockstep server's settings from the scenario and the flags.
// Each vehicle's commands are checked against its own thrusters and joints, as the plant built
// them (its ThrusterBank, its arm), never a stack-wide count.
uvms::bus::LockstepServerConfig ServerConfig(const Options& opt, const uvms::plant::PlantConfig& cfg,
                                             const uvms::plant::Plant& plant, bool replay) {
  uvms::bus::LockstepServerConfig lcfg;
  for (size_t i = 0; i < cfg.vehicles.size(); ++i) {
    const std::string& name = cfg.vehicles[i].name;
    lcfg.vehicles.push_back(name);
    const int v = static_cast<int>(i);
    lcfg.counts[name] = uvms::bus::ActuatorCounts{plant.num_thrusters(v), plant.num_joints(v)};
  }
  lcfg.dt = cfg.sim.control_period_s;
  lcfg.lockstep = !opt.realtime && !replay;  // a replay awaits nothing
  lcfg.retransmit_timeout_s = cfg.sim.retransmit_timeout_s;
  lcfg.lost_limit_s = cfg.sim.lost_limit_s;
  lcfg.hello_timeout_s = cfg.sim.hello_timeout_s;
  lcfg.lost_policy = cfg.sim.on_lost == "failsafe" ? uvms::bus::LostPolicy::kFailsafe
                                                   : uvms::bus::LostPolicy::kAbort;
  lcfg.rejoin = cfg.sim.rejoin;
  // Real time: wait for the commands of tick k at most half a (wall-clock) period.
  // A replay (--commands-from) waits for nothing: its commands come from the log.
  lcfg.realtime_command_wait_s =
      replay ? 0.0 : std::min(cfg.sim.command_wait_s, 0.5 * cfg.sim.control_period_s / opt.speed);
  return lcfg;
}

// Waits for every controller's hello (not with a replay); false (exit code 4) if one is
// missing, after ending the run on the bus.
bool WaitForControllers(const Options& opt, const Setup& setup, LockstepServer* server) {
  const auto& cfg = setup.cfg;
  std::cerr << "uvms_plant: " << cfg.name << ": " << cfg.vehicles.size() << " vehicle(s), "
            << (opt.realtime ? "real time" : "lockstep") << ", waiting for controllers on "
            << opt.lcm_url << std::endl;
  if (cfg.truth_perturbed) {
    std::cerr << "uvms_plant: the truth is perturbed (truth_perturbation, seed " << cfg.truth_seed
              << "; the controllers do not know it: truth.json of the run)" << std::endl;
    for (const auto& v : cfg.vehicles) {
      for (const auto& f : v.faults) {
        std::cerr << "uvms_plant: fault of " << v.name << ": " << f.kind;
        if (f.index >= 0) std::cerr << " " << f.index;
        if (f.kind != "ft_bias") std::cerr << " = " << f.value;
        std::cerr << std::endl;
      }
    }
  }
  const auto missing = setup.replay ? std::vector<std::string>{} : server->WaitForHellos();
  if (missing.empty()) return true;
  std::cerr << "uvms_plant: error: no hello from";
  for (const auto& v : missing) std::cerr << " " << v;
  std::cerr << " within " << cfg.sim.hello_timeout_s
            << " s; start one uvms_ctrl per vehicle on the same --lcm-url" << std::endl;
  server->RunTick(0, 0, true, nullptr);
  return false;
}

// 3. The run: the tick loop, the sensors of each tick, the commands, the physics, the summary.
class PlantRun {
 public:
  PlantRun(const Options& opt, Setup* setup, lcm::LCM* lcm, LockstepServer* server)
      : opt_(opt), cfg_(setup->cfg), plant_(*setup->plant), replay_(setup->replay.get()),
        lcm_(lcm), server_(*server), n_(plant_.num_vehicles()), T_(cfg_.sim.control_period_s),
        substeps_(static_cast<int>(std::llround(T_ / cfg_.sim.physics_step_s))),
        ticks_(static_cast<int64_t>(std::llround(cfg_.sim.duration_s / T_))),
        failsafe_(static_cast<size_t>(n_), false), onboard_(cfg_.sensors.onboard()),
        raw_(static_cast<size_t>(n_)), ft_drift_(cfg_),
        ft_drifts_(cfg_.sensors.ft_force_bias_walk > 0.0 || cfg_.sensors.ft_torque_bias_walk > 0.0),
        nav_(static_cast<size_t>(n_)), ft_(static_cast<size_t>(n_)), joints_(static_cast<size_t>(n_)) {
    for (const auto& v : cfg_.vehicles) names_.push_back(v.name);
    PublishTruth(plant_.Truth(), 0);
    // Onboard navigation: the raw sensor buses of every vehicle, sampled after every physics
    // step; each tick publishes those of (t_{k-1}, t_k] (docs/ICD.md, "Onboard navigation").
    if (onboard_) {
      raw_suite_ = std::make_unique<uvms::plant::RawSensorSuite>(cfg_, plant_.world());
      raw_suite_->Sample(plant_);
    }
    // Lockstep: the other receivers of this host may not fall behind (the logger).
    if (opt_.receiver_wait && !opt_.realtime && replay_ == nullptr) backlog_ = uvms::bus::ReceiverBacklog::For(lcm_);
    if (backlog_) {
      backlog_->warn = [](const std::string& text) { std::cerr << "uvms_plant: warning: " << text << std::endl; };
    }
  }

  // Runs the ticks and ends the run on the bus; returns the exit code (0, or 5: a controller
  // was lost).
  int Run() {
    wall0_ = std::chrono::steady_clock::now();
    int exit_code = 0;
    for (; k_ < ticks_ && g_stop == 0; ++k_) {
      const int64_t utime = ToUtime(plant_.time());
      ReadSensors(k_, utime);
      // The first publication of tick k carries the sensors due at k; a re-publication repeats
      // the newest of every kind, so that a controller that lost one (or restarted) gets it.
      int publications = 0;
      auto publish_sensors = [&] { PublishSensors(publications++ > 0); };
      Pace(k_);
      if (backlog_) backlog_->Wait(k_);
      TickResult r = server_.RunTick(k_, utime, false, publish_sensors, stamps_);
      if (replay_) ReplayCommands(k_, utime, &r);
      ReportRejectedCommands(utime);
      if (r.status == TickResult::Status::kLost) {
        std::cerr << "uvms_plant: error: controller(s) lost at tick " << k_ << ":";
        for (const auto& v : r.missing) std::cerr << " " << v;
        std::cerr << " (no " << "<V>_CMD for " << cfg_.sim.lost_limit_s
                  << " s); ending the run (sim.lockstep.on_lost: abort)" << std::endl;
        exit_code = 5;
        break;
      }
      CountCommandMisses(r, k_);
      ApplyCommands(r, k_, utime);
      StepPhysics(k_);
      WatchRealTime(k_, utime);
      ReportProgress(k_ + 1);
    }
    wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    // A run shorter than the speed window that did not keep up is told so at its end.
    if (opt_.realtime && !said_slow_ && wall_s_ >= 1.0 &&
        plant_.time() / wall_s_ < kSlowFraction * opt_.speed) {
      std::ostringstream over;
      over << std::fixed << std::setprecision(1) << "the whole run (" << wall_s_ << " s of wall time)";
      SaySlow(plant_.time() / wall_s_, over.str(), k_, ToUtime(plant_.time()));
    }
    if (opt_.realtime) {
      server_.PublishEvent(ToUtime(plant_.time()), uvms::bus::kSeverityInfo, "REALTIME_REPORT", "",
                           DeadlineReport());
    }
    server_.RunTick(k_, ToUtime(plant_.time()), true, nullptr);
    return exit_code;
  }

  // A line at each tenth of the run (simulated time), for scripts/run_scenario.sh to show.
  void ReportProgress(int64_t ticks_done) {
    const double wall = progress_.Elapsed();
    char extra[64];
    std::snprintf(extra, sizeof(extra), ", real-time factor %.1f",
                  wall > 0 ? static_cast<double>(ticks_done) * T_ / wall : 0.0);
    progress_.Update(static_cast<double>(ticks_done) * T_, extra);
  }

  // The end-of-run line on stderr.
  void PrintSummary() const {
    const double wall = wall_s_;
    std::cerr << "uvms_plant: " << (g_stop ? "interrupted" : "finished") << " at t = "
              << plant_.time() << " s (" << k_ << " ticks) in " << wall << " s wall, real-time factor "
              << (wall > 0 ? plant_.time() / wall : 0.0) << ", " << rejected_
              << " command(s) rejected, " << server_.republications() << " tick re-publication(s)"
              << ", cpu " << CpuSeconds() << " s" << RoundTripSummary(server_.round_trips_s());
    if (replay_) std::cerr << ", " << replay_missing_ << " command(s) missing from the log (held)";
    if (server_.link().config().active()) {
      std::cerr << "; lossy bus: dropped " << server_.link().dropped() << " of "
                << server_.link().received() << " datagrams received";
    }
    std::cerr << std::endl;
    if (opt_.realtime) std::cerr << "uvms_plant: " << DeadlineReport() << std::endl;
    if (backlog_ && backlog_->waits() > 0) {
      std::cerr << "uvms_plant: waited " << backlog_->waited_s() << " s of wall time before " << backlog_->waits()
                << " tick(s) for a receiver on this host that fell behind (the logger, typically)" << std::endl;
    }
  }

  // Real time: "deadline misses: physics N of K ticks, ..." (one line, read by
  // tools/uvms_summary.py from logs/plant.log, and the text of the REALTIME_REPORT event).
  std::string DeadlineReport() const {
    std::ostringstream o;
    const double wall = wall_s_ > 0 ? wall_s_ : 0.0;
    o << "deadline misses: physics " << physics_late_ << " of " << k_ << " ticks; commands late or missing:";
    int64_t total = 0;
    for (int v = 0; v < n_; ++v) {
      o << " " << names_[static_cast<size_t>(v)] << " " << cmd_late_[static_cast<size_t>(v)];
      total += cmd_late_[static_cast<size_t>(v)];
    }
    o << " (total " << total << "); achieved speed " << (wall > 0 ? plant_.time() / wall : 0.0)
      << "x of " << opt_.speed << "x; slowest " << kSpeedWindowS << " s window ";
    if (slowest_speed_ < 1e9) {
      o << slowest_speed_ << "x";
    } else {
      o << "none (shorter run)";
    }
    o << "; cannot-keep-real-time notices " << (said_slow_ ? 1 : 0);
    return o.str();
  }

 private:
  struct RawMessages {
    std::vector<uvms::imu_t> imu;
    std::vector<uvms::dvl_t> dvl;
    std::vector<uvms::depth_t> depth;
    std::vector<uvms::ahrs_t> ahrs;
    std::vector<uvms::usbl_t> usbl;
    int64_t imu_seq = 0, dvl_seq = 0, depth_seq = 0, ahrs_seq = 0, usbl_seq = 0;
  };

  bool Due(double rate_hz, int64_t k) const {
    const int64_t every = std::max<int64_t>(1, std::llround(1.0 / (rate_hz * T_)));
    return k % every == 0;
  }

  void PublishTruth(const uvms::plant::TruthSample& s, int64_t k) {
    const auto m = uvms::bus::ToTruthMessage(ToTruthValues(s), names_, k, rejected_);
    uvms::bus::Publish(lcm_, uvms::bus::kTruthChannel, &m);
  }

  // The sensor messages of tick k, built once so that a re-publication repeats them exactly,
  // and the stamps that name the newest of each kind (tick_t.nav_utime, ...: a controller that
  // lost one waits for the re-publication, docs/RELIABILITY.md).
  void ReadSensors(int64_t k, int64_t utime) {
    nav_due_ = Due(cfg_.sensors.nav_rate_hz, k);
    ft_due_ = Due(cfg_.sensors.ft_rate_hz, k);
    joints_due_ = Due(cfg_.sensors.joints_rate_hz, k);
    for (int v = 0; v < n_; ++v) {
      const size_t i = static_cast<size_t>(v);
      if (nav_due_ && !onboard_) {
        const auto r = plant_.ReadNav(v);
        nav_[i] = uvms::bus::ToNavMessage(utime, r.p_WB, r.rpy, r.v_WB_B, r.w_WB_B, r.altitude);
      }
      if (ft_due_) {
        auto r = plant_.ReadFt(v);
        if (ft_drifts_) {
          const auto [bias_force, bias_torque] = ft_drift_.Step(v, k > 0 ? 1.0 / cfg_.sensors.ft_rate_hz : 0.0);
          r.force_E += bias_force;
          r.torque_E += bias_torque;
        }
        ft_[i] = uvms::bus::ToWrenchMessage(utime, r.force_E, r.torque_E);
      }
      if (joints_due_) {
        const auto r = plant_.ReadJoints(v);
        joints_[i] = uvms::bus::ToJointStateMessage(utime, r.q, r.qdot, r.tau);
      }
    }
    if (cfg_.comms) {
      // Acoustic communication: every tick names the <V>_MODEM_RX of t_k, and the modems'
      // positions at t_k go to uvms_acomms with the sensors (again with a re-publication).
      stamps_.modem = utime;
      geometry_ = uvms::bus::ToModemGeometryMessage(utime, k, plant_.Truth().p_WB);
    }
    if (nav_due_) stamps_.nav = utime;  // onboard: uvms_nav publishes it, from the raw sensors up to t_k
    if (ft_due_) stamps_.ft = utime;
    if (joints_due_) stamps_.joints = utime;
    if (onboard_) TakeRawSensors(utime);
  }

  // Onboard navigation: the raw messages of (t_{k-1}, t_k], per vehicle.
  void TakeRawSensors(int64_t utime) {
    auto samples = raw_suite_->Take(plant_.time());
    for (size_t v = 0; v < raw_.size(); ++v) {
      auto& m = raw_[v];
      const auto& s = samples[v];
      m.imu = {uvms::bus::ToImuMessage(s.imu, m.imu_seq++, utime)};
      m.usbl = {uvms::bus::ToUsblMessage(s.usbl, m.usbl_seq++, utime)};
      m.dvl.clear();
      m.depth.clear();
      m.ahrs.clear();
      for (const auto& x : s.dvl) m.dvl.push_back(uvms::bus::ToDvlMessage(x, m.dvl_seq++));
      for (const auto& x : s.depth) m.depth.push_back(uvms::bus::ToDepthMessage(x, m.depth_seq++));
      for (const auto& x : s.ahrs) m.ahrs.push_back(uvms::bus::ToAhrsMessage(x, m.ahrs_seq++));
    }
    // Every vehicle samples at the same times: one stamp per kind names them all.
    const auto& m0 = raw_[0];
    stamps_.imu = m0.imu.back().utime;
    stamps_.usbl = m0.usbl.back().utime;
    if (!m0.dvl.empty()) stamps_.dvl = m0.dvl.back().utime;
    if (!m0.depth.empty()) stamps_.depth = m0.depth.back().utime;
    if (!m0.ahrs.empty()) stamps_.ahrs = m0.ahrs.back().utime;
  }

  // One publication of the tick's sensors; `all` (a re-publication): the newest of every kind.
  void PublishSensors(bool all) {
    if (cfg_.comms) uvms::bus::Publish(lcm_, uvms::bus::kModemGeometryChannel, &geometry_);
    for (int v = 0; v < n_; ++v) {
      const size_t i = static_cast<size_t>(v);
      const std::string& name = cfg_.vehicles[i].name;
      if (onboard_) {
        // Every raw message of the tick, on a re-publication too (uvms_nav needs them all).
        const auto& m = raw_[i];
        for (const auto& x : m.imu) uvms::bus::Publish(lcm_, uvms::bus::ImuChannel(name), &x);
        for (const auto& x : m.dvl) uvms::bus::Publish(lcm_, uvms::bus::DvlChannel(name), &x);
        for (const auto& x : m.depth) uvms::bus::Publish(lcm_, uvms::bus::DepthChannel(name), &x);
        for (const auto& x : m.ahrs) uvms::bus::Publish(lcm_, uvms::bus::AhrsChannel(name), &x);
        for (const auto& x : m.usbl) uvms::bus::Publish(lcm_, uvms::bus::UsblChannel(name), &x);
      } else if (nav_due_ || (all && stamps_.nav >= 0)) {
        uvms::bus::Publish(lcm_, uvms::bus::NavChannel(name), &nav_[i]);
      }
      if (ft_due_ || (all && stamps_.ft >= 0)) uvms::bus::Publish(lcm_, uvms::bus::FtChannel(name), &ft_[i]);
      if (joints_due_ || (all && stamps_.joints >= 0)) {
        uvms::bus::Publish(lcm_, uvms::bus::JointsChannel(name), &joints_[i]);
      }
    }
  }

  // Real time: tick k is due at wall time k T / speed.
  void Pace(int64_t k) {
    if (!opt_.realtime) return;
    const auto target = wall0_ + std::chrono::duration<double>(k * T_ / opt_.speed);
    const double wait =
        std::chrono::duration<double>(target - std::chrono::steady_clock::now()).count();
    if (wait > 0) server_.Pump(wait);
  }

  // Real time: a deadline miss of the commands is a tick whose command of a vehicle (one not
  // lost) had not arrived when the physics of the tick started (the plant used an older one,
  // or none).
  void CountCommandMisses(const TickResult& r, int64_t k) {
    if (!opt_.realtime) return;
    for (int v = 0; v < n_; ++v) {
      const std::string& name = names_[static_cast<size_t>(v)];
      if (std::find(server_.lost().begin(), server_.lost().end(), name) != server_.lost().end()) continue;
      const auto it = r.commands.find(name);
      if (it == r.commands.end() || it->second.tick < k) ++cmd_late_[static_cast<size_t>(v)];
    }
  }

  // Real time: a deadline miss of the physics is a tick whose physics ended after the wall time
  // at which the next tick was due. When the achieved speed over the last kSpeedWindowS of wall
  // time is below kSlowFraction of the target, the plant says so once (stderr and a SIM_EVENT
  // REALTIME_OVERRUN) with the achieved speed; the run goes on as fast as it can.
  static constexpr double kSpeedWindowS = 3.0;
  static constexpr double kSlowFraction = 0.9;
  void WatchRealTime(int64_t k, int64_t utime) {
    if (!opt_.realtime) return;
    const auto now = std::chrono::steady_clock::now();
    const auto due = wall0_ + std::chrono::duration<double>((k + 1) * T_ / opt_.speed);
    if (now > due) ++physics_late_;
    const double wall = std::chrono::duration<double>(now - wall0_).count();
    const double sim = plant_.time();
    speed_samples_.emplace_back(wall, sim);
    while (speed_samples_.size() > 2 && wall - speed_samples_[1].first >= kSpeedWindowS) {
      speed_samples_.pop_front();
    }
    const auto& [w0, s0] = speed_samples_.front();
    if (wall - w0 < kSpeedWindowS) return;
    const double speed = (sim - s0) / (wall - w0);
    slowest_speed_ = std::min(slowest_speed_, speed);
    if (speed >= kSlowFraction * opt_.speed || said_slow_) return;
    std::ostringstream over;
    over << std::fixed << std::setprecision(1) << "the last " << (wall - w0) << " s of wall time";
    SaySlow(speed, over.str(), k + 1, utime);
  }

  // "cannot keep real time: achieved ..." on stderr and as SIM_EVENT REALTIME_OVERRUN (once).
  void SaySlow(double speed, const std::string& over, int64_t ticks, int64_t utime) {
    said_slow_ = true;
    std::ostringstream o;
    o << std::fixed << std::setprecision(2) << "cannot keep real time: achieved " << speed << "x over "
      << over << " (target " << opt_.speed << "x, t = " << plant_.time()
      << " s); deadline misses so far: physics "
      << physics_late_ << " of " << ticks << " ticks, commands";
    int64_t total = 0;
    for (auto c : cmd_late_) total += c;
    o << " " << total << " (all vehicles); the run goes on as fast as it can (fewer vehicles, "
      << "idle cores or a lower --speed would keep it)";
    std::cerr << "uvms_plant: " << o.str() << std::endl;
    server_.PublishEvent(utime, uvms::bus::kSeverityWarning, "REALTIME_OVERRUN", "", o.str());
  }

  // --commands-from: the recorded command of tick k for every vehicle.
  void ReplayCommands(int64_t k, int64_t utime, TickResult* r) {
    for (const auto& v : cfg_.vehicles) {
      const auto c = replay_->CommandFor(v.name, k, utime);
      r->commands[v.name] = c.cmd;
      replay_missing_ += c.missing ? 1 : 0;
    }
    r->missing.clear();
  }

  void ReportRejectedCommands(int64_t utime) {
    for (const auto& u : server_.TakeRejectedCommands()) {
      ++rejected_;
      server_.PublishEvent(utime, uvms::bus::kSeverityWarning, "CMD_REJECTED", u.vehicle,
                           u.reason + "; command rejected" +
                               (opt_.realtime ? ", the last valid one is held"
                                              : ", waiting for a valid one for this tick"));
    }
  }

  // Each vehicle's command of tick k to the plant; without a fresh one, the failsafe.
  void ApplyCommands(const TickResult& r, int64_t k, int64_t utime) {
    for (int v = 0; v < n_; ++v) {
      const size_t i = static_cast<size_t>(v);
      const std::string& name = cfg_.vehicles[i].name;
      const auto it = r.commands.find(name);
      // Real time: stale is older than stale_command_limit_s of simulated time and, so that a
      // controller that is alive but slow (an overloaded machine: its commands come, but a few
      // ticks late) is not taken for a dead one, nothing heard from it for as long in wall time.
      const bool stale =
          it == r.commands.end() ||
          (opt_.realtime && r.command_age_s.at(name) > cfg_.sim.stale_command_limit_s &&
           (r.silent_s.count(name) == 0 ||
            r.silent_s.at(name) > cfg_.sim.stale_command_limit_s / opt_.speed));
      if (stale) {
        if (!failsafe_[i] && (k > 0 || !opt_.realtime)) {
          failsafe_[i] = true;
          // Zero thrust; the arm's own joint loop holds the joints where they are.
          plant_.SetJointServo(v, plant_.Truth().q_m[i]);
          server_.PublishEvent(utime, uvms::bus::kSeverityError, "FAILSAFE", name,
                               name + ": no fresh command (" + uvms::bus::CmdChannel(name) +
                                   "); thrusters zeroed, arm holding its joints, until a fresh "
                                   "command arrives");
        }
        plant_.SetCommand(v, Eigen::VectorXd::Zero(plant_.num_thrusters(v)),
                          Eigen::VectorXd::Zero(plant_.num_joints(v)));
        continue;
      }
      if (failsafe_[i]) {
        failsafe_[i] = false;
        server_.PublishEvent(utime, uvms::bus::kSeverityInfo, "FAILSAFE_CLEARED", name,
                             name + ": fresh commands again");
      }
      const uvms::bus::ActuatorCommand c = uvms::bus::FromCommandMessage(it->second);
      plant_.SetCommand(v, c.thrust, c.joint_torque);
      if (c.joint_servo) {
        plant_.SetJointServo(v, c.joint_position);
      } else {
        plant_.ClearJointServo(v);
      }
    }
  }

  // Step by step, so that each truth sample goes on the bus while the physics goes on: the
  // other processes handle it then, on the other core, not in the next lockstep round trip.
  void StepPhysics(int64_t k) {
    for (int i = 0; i < substeps_; ++i) {
      truth_.clear();
      plant_.Advance(1, &truth_);
      if (raw_suite_) raw_suite_->Sample(plant_);
      for (const auto& s : truth_) PublishTruth(s, k + 1);
    }
  }

  const Options& opt_;
  const uvms::plant::PlantConfig& cfg_;
  uvms::plant::Plant& plant_;
  uvms::replay::LoggedCommands* replay_;
  lcm::LCM* lcm_;
  LockstepServer& server_;
  const int n_;
  const double T_;
  const int substeps_;
  const int64_t ticks_;
  std::vector<std::string> names_;
  int rejected_ = 0;
  int replay_missing_ = 0;  // --commands-from: ticks without a recorded command (held)
  std::vector<bool> failsafe_;
  const bool onboard_;
  std::unique_ptr<uvms::plant::RawSensorSuite> raw_suite_;
  std::unique_ptr<uvms::bus::ReceiverBacklog> backlog_;  // lockstep: --receiver-wait
  std::vector<RawMessages> raw_;
  uvms::plant::FtDriftSet ft_drift_;
  const bool ft_drifts_;
  // Sensor messages of the current tick and which kinds are due at it.
  std::vector<uvms::nav_t> nav_;
  std::vector<uvms::wrench_t> ft_;
  std::vector<uvms::joint_state_t> joints_;
  bool nav_due_ = false, ft_due_ = false, joints_due_ = false;
  uvms::bus::SensorStamps stamps_;
  uvms::modem_geometry_t geometry_{};  // acoustic communication: the modems at t_k
  std::vector<uvms::plant::TruthSample> truth_;
  std::chrono::steady_clock::time_point wall0_;
  double wall_s_ = 0.0;
  // Real time: deadline misses and the achieved speed (WatchRealTime, CountCommandMisses).
  int64_t physics_late_ = 0;
  std::vector<int64_t> cmd_late_ = std::vector<int64_t>(static_cast<size_t>(n_), 0);
  std::deque<std::pair<double, double>> speed_samples_;  // (wall, sim) after each tick
  double slowest_speed_ = 1e9;
  bool said_slow_ = false;
  int64_t k_ = 0;
  uvms::progress::Progress progress_{"uvms_plant", static_cast<double>(ticks_) * T_,
                                     "s simulated", uvms::progress::Mode::kLines};
};

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!ParseArgs(argc, argv, &opt)) return 2;
  Setup setup;
  if (const int rc = LoadScenario(opt, &setup); rc >= 0) return rc;
  if (const int rc = LoadReplay(opt, &setup); rc >= 0) return rc;

  uvms::bus::ApplyBusSecurityOrExit(opt.bus_key, opt.bus_allow_sources,
                                    uvms::bus::PlantSender(), "uvms_plant");
  auto lcm = uvms::bus::OpenLcmOrExit(opt.lcm_url, "uvms_plant");
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  LockstepServer server(lcm.get(), ServerConfig(opt, setup.cfg, *setup.plant, setup.replay != nullptr));
  // The bus is read in the thread that runs the ticks, and only the commands wake the process
  // (not its own sensor and truth datagrams, nor the controllers' status).
  if (const std::string why = server.ReceiveInline(); !why.empty()) {
    std::cerr << "uvms_plant: note: " << why << std::endl;
  }
  if (!WaitForControllers(opt, setup, &server)) return 4;

  PlantRun run(opt, &setup, lcm.get(), &server);
  const int exit_code = run.Run();
  run.PrintSummary();
  if (g_stop != 0) return 128 + g_stop;
  return exit_code;
}
