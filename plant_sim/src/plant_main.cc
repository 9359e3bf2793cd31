// uvms_plant: the ocean and the hardware on the LCM bus. A thin front end around
// uvms::plant::Plant: parse flags, load the scenario, run the lockstep (or real-time) loop,
// convert readings and commands to and from the bus types (docs/ICD.md).
#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>

#include "uvms/bus/channels.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/sensor_messages.h"
#include "uvms/common/cpu_time.h"
#include "uvms/config/config.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/raw_sensor_suite.h"
#include "uvms/modem_geometry_t.hpp"
#include "uvms/replay/logged_commands.h"
#include "uvms/truth_t.hpp"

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
    "  --check      load the scenario, build the world and the start, then exit (0 = valid)\n"
    "  --list-vehicles  print 'NAME ROLE' per vehicle and exit\n"
    "  --nav-source     print sensors.nav.source (plant or onboard) and exit\n"
    "  --comms          print 'acoustic' if the scenario has a comms section (uvms_acomms), else 'none'\n"
    "  --key-report F   with --check: write how the loader used each key to F (test/faults_input)\n"
    "  --print-config   print the merged config (the file with its includes, as the loader\n"
    "                   reads it) as JSON on stdout and exit; checks the syntax and the\n"
    "                   includes only (--check checks the settings); numbers are numbers,\n"
    "                   true/false booleans, other scalars strings (config.h Node::ToJson)\n"
    "exit codes: 0 done, 2 bad config or arguments, 3 LCM unusable, 4 a controller never said\n"
    "hello, 5 a controller was lost (on_lost: abort), 130/143 interrupted\n"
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

int64_t ToUtime(double t) { return static_cast<int64_t>(std::llround(t * 1e6)); }

void Copy3(double* dst, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) dst[i] = v(i);
}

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
  std::string key_report;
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
    else if (a == "--key-report") o->key_report = value("--key-report");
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
  return true;
}

uvms::truth_t ToMessage(const uvms::plant::TruthSample& s, const uvms::plant::PlantConfig& cfg,
                        int64_t tick, int rejected) {
  uvms::truth_t m{};
  m.utime = ToUtime(s.t);
  m.tick = tick;
  m.has_object = s.has_object;
  Copy3(m.object_position, s.p_WO);
  Copy3(m.object_rpy, s.rpy_WO);
  Copy3(m.object_velocity, s.v_WO_W);
  Copy3(m.object_angular_velocity, s.w_WO_W);
  const int n = static_cast<int>(s.p_WB.size());
  m.num_vehicles = n;
  m.num_joints = 4;
  m.num_thrusters = 8;
  for (int v = 0; v < n; ++v) {
    m.vehicle_name.push_back(cfg.vehicles[v].name);
    m.vehicle_position.push_back({s.p_WB[v].x(), s.p_WB[v].y(), s.p_WB[v].z()});
    m.vehicle_rpy.push_back({s.rpy_WB[v].x(), s.rpy_WB[v].y(), s.rpy_WB[v].z()});
    m.vehicle_velocity.push_back({s.v_WB_B[v].x(), s.v_WB_B[v].y(), s.v_WB_B[v].z()});
    m.joint_position.push_back({s.q_m[v](0), s.q_m[v](1), s.q_m[v](2), s.q_m[v](3)});
    m.thrust.emplace_back(s.thrust[v].data(), s.thrust[v].data() + s.thrust[v].size());
    m.vehicle_clearance.push_back(s.vehicle_clearance[v]);
  }
  Copy3(m.current_velocity, s.current_W);
  m.min_clearance = s.min_clearance;
  m.object_clearance = s.has_object ? s.object_clearance : -1.0;
  m.collision_count = s.collision_count;
  m.max_grasp_error = s.max_grasp_error;
  m.rejected_cmd_count = rejected;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!ParseArgs(argc, argv, &opt)) return 2;

  // 1. Config and plant: every error here ends with exit code 2, before anything starts.
  uvms::plant::PlantConfig cfg;
  std::unique_ptr<uvms::plant::Plant> plant;
  if (opt.print_config) {
    // The merged tree only: also for a file that is not a whole scenario (config/params/).
    try {
      std::cout << uvms::config::Node::LoadFile(opt.config).ToJson() << std::flush;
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
    if (opt.duration > 0) cfg.sim.duration_s = opt.duration;
    plant = std::make_unique<uvms::plant::Plant>(cfg);
  } catch (const uvms::config::ConfigError& e) {
    std::cerr << "uvms_plant: config error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "uvms_plant: config error: " << opt.config << ": " << e.what() << std::endl;
    return 2;
  }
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
  if (opt.check) {
    if (!opt.key_report.empty()) uvms::config::WriteKeyUses(opt.key_report);
    std::cout << "uvms_plant: " << opt.config << ": valid (" << cfg.vehicles.size()
              << " vehicles, " << plant->world().OccupiedLeaves().size() << " occupied leaves)\n";
    return 0;
  }
  if (!opt.world_out.empty()) {
    try {
      plant->world().Save(opt.world_out);
    } catch (const std::exception& e) {
      std::cerr << "uvms_plant: error: cannot save the world to '" << opt.world_out
                << "': " << e.what() << std::endl;
      return 2;
    }
  }

  std::unique_ptr<uvms::replay::LoggedCommands> replay;
  if (!opt.commands_from.empty()) {
    std::vector<std::string> names;
    for (const auto& v : cfg.vehicles) names.push_back(v.name);
    try {
      replay = std::make_unique<uvms::replay::LoggedCommands>(uvms::replay::LoggedCommands::Load(
          opt.commands_from, names, {"--commands-from", "the scenario's vehicles"}));
    } catch (const std::exception& e) {
      std::cerr << "uvms_plant: error: --commands-from: " << e.what() << std::endl;
      return 2;
    }
  }

  // 2. The bus.
  auto lcm = uvms::bus::OpenLcmOrExit(opt.lcm_url, "uvms_plant");
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  uvms::bus::LockstepServerConfig lcfg;
  for (const auto& v : cfg.vehicles) lcfg.vehicles.push_back(v.name);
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
  LockstepServer server(lcm.get(), lcfg);
  // The bus is read in the thread that runs the ticks, and only the commands wake the process
  // (not its own sensor and truth datagrams, nor the controllers' status).
  if (const std::string why = server.ReceiveInline(); !why.empty()) {
    std::cerr << "uvms_plant: note: " << why << std::endl;
  }

  std::cerr << "uvms_plant: " << cfg.name << ": " << cfg.vehicles.size() << " vehicle(s), "
            << (opt.realtime ? "real time" : "lockstep") << ", waiting for controllers on "
            << opt.lcm_url << std::endl;
  const auto missing = replay ? std::vector<std::string>{} : server.WaitForHellos();
  if (!missing.empty()) {
    std::cerr << "uvms_plant: error: no hello from";
    for (const auto& v : missing) std::cerr << " " << v;
    std::cerr << " within " << cfg.sim.hello_timeout_s
              << " s; start one uvms_ctrl per vehicle on the same --lcm-url" << std::endl;
    server.RunTick(0, 0, true, nullptr);
    return 4;
  }

  const int n = plant->num_vehicles();
  const double T = cfg.sim.control_period_s;
  const int substeps = static_cast<int>(std::llround(T / cfg.sim.physics_step_s));
  const int64_t ticks = static_cast<int64_t>(std::llround(cfg.sim.duration_s / T));
  auto due = [&](double rate_hz, int64_t k) {
    const int64_t every = std::max<int64_t>(1, std::llround(1.0 / (rate_hz * T)));
    return k % every == 0;
  };
  int rejected = 0;
  int replay_missing = 0;  // --commands-from: ticks without a recorded command (held)
  std::vector<bool> failsafe(n, false);
  auto publish_truth = [&](const uvms::plant::TruthSample& s, int64_t k) {
    const uvms::truth_t m = ToMessage(s, cfg, k, rejected);
    lcm->publish(uvms::bus::kTruthChannel, &m);
  };
  publish_truth(plant->Truth(), 0);

  // Onboard navigation: the raw sensor buses of every vehicle, sampled after every physics
  // step; each tick publishes those of (t_{k-1}, t_k] (docs/ICD.md, "Onboard navigation").
  const bool onboard = cfg.sensors.onboard();
  std::unique_ptr<uvms::plant::RawSensorSuite> raw_suite;
  if (onboard) {
    raw_suite = std::make_unique<uvms::plant::RawSensorSuite>(cfg, plant->world());
    raw_suite->Sample(*plant);
  }
  struct RawMessages {
    std::vector<uvms::imu_t> imu;
    std::vector<uvms::dvl_t> dvl;
    std::vector<uvms::depth_t> depth;
    std::vector<uvms::ahrs_t> ahrs;
    std::vector<uvms::usbl_t> usbl;
    int64_t imu_seq = 0, dvl_seq = 0, depth_seq = 0, ahrs_seq = 0, usbl_seq = 0;
  };
  std::vector<RawMessages> raw(n);
  uvms::plant::FtDriftSet ft_drift(cfg);
  const bool ft_drifts = cfg.sensors.ft_force_bias_walk > 0.0 || cfg.sensors.ft_torque_bias_walk > 0.0;

  // Sensor messages of tick k, built once so that a re-publication repeats them exactly.
  std::vector<uvms::nav_t> nav(n);
  std::vector<uvms::wrench_t> ft(n);
  std::vector<uvms::joint_state_t> joints(n);
  // utime of the newest of each kind published so far: tick_t.nav_utime, ... name them so
  // that a controller that lost one waits for the re-publication (docs/RELIABILITY.md).
  uvms::bus::SensorStamps stamps;
  uvms::modem_geometry_t geometry{};  // acoustic communication: the modems at t_k

  const auto wall0 = std::chrono::steady_clock::now();
  int exit_code = 0;
  int64_t k = 0;
  std::vector<uvms::plant::TruthSample> truth;
  for (; k < ticks && g_stop == 0; ++k) {
    const int64_t utime = ToUtime(plant->time());
    const bool nd = due(cfg.sensors.nav_rate_hz, k), fd = due(cfg.sensors.ft_rate_hz, k),
               jd = due(cfg.sensors.joints_rate_hz, k);
    for (int v = 0; v < n; ++v) {
      if (nd && !onboard) {
        const auto r = plant->ReadNav(v);
        nav[v].utime = utime;
        Copy3(nav[v].position, r.p_WB);
        Copy3(nav[v].rpy, r.rpy);
        Copy3(nav[v].linear_velocity, r.v_WB_B);
        Copy3(nav[v].angular_velocity, r.w_WB_B);
        nav[v].altitude = r.altitude;
      }
      if (fd) {
        auto r = plant->ReadFt(v);
        if (ft_drifts) {
          const auto [bias_force, bias_torque] = ft_drift.Step(v, k > 0 ? 1.0 / cfg.sensors.ft_rate_hz : 0.0);
          r.force_E += bias_force;
          r.torque_E += bias_torque;
        }
        ft[v].utime = utime;
        Copy3(ft[v].force, r.force_E);
        Copy3(ft[v].torque, r.torque_E);
      }
      if (jd) {
        const auto r = plant->ReadJoints(v);
        joints[v].utime = utime;
        joints[v].num_joints = 4;
        joints[v].position.assign(r.q.data(), r.q.data() + 4);
        joints[v].velocity.assign(r.qdot.data(), r.qdot.data() + 4);
        joints[v].effort.assign(r.tau.data(), r.tau.data() + 4);
      }
    }
    if (cfg.comms) {
      // Acoustic communication: every tick names the <V>_MODEM_RX of t_k, and the modems'
      // positions at t_k go to uvms_acomms with the sensors (again with a re-publication).
      stamps.modem = utime;
      geometry.utime = utime;
      geometry.tick = k;
      geometry.num_modems = n;
      geometry.position.assign(static_cast<size_t>(n), std::vector<double>(3, 0.0));
      const auto now = plant->Truth();
      for (int v = 0; v < n; ++v) {
        for (int i = 0; i < 3; ++i) geometry.position[v][i] = now.p_WB[v](i);
      }
    }
    if (nd) stamps.nav = utime;  // onboard: uvms_nav publishes it, from the raw sensors up to t_k
    if (fd) stamps.ft = utime;
    if (jd) stamps.joints = utime;
    if (onboard) {
      auto samples = raw_suite->Take(plant->time());
      for (int v = 0; v < n; ++v) {
        auto& m = raw[v];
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
      const auto& m0 = raw[0];
      stamps.imu = m0.imu.back().utime;
      stamps.usbl = m0.usbl.back().utime;
      if (!m0.dvl.empty()) stamps.dvl = m0.dvl.back().utime;
      if (!m0.depth.empty()) stamps.depth = m0.depth.back().utime;
      if (!m0.ahrs.empty()) stamps.ahrs = m0.ahrs.back().utime;
    }
    // The first publication of tick k carries the sensors due at k; a re-publication repeats
    // the newest of every kind, so that a controller that lost one (or restarted) gets it.
    int publications = 0;
    auto publish_sensors = [&] {
      const bool all = publications++ > 0;
      if (cfg.comms) lcm->publish(uvms::bus::kModemGeometryChannel, &geometry);
      for (int v = 0; v < n; ++v) {
        const std::string& name = cfg.vehicles[v].name;
        if (onboard) {
          // Every raw message of the tick, on a re-publication too (uvms_nav needs them all).
          const auto& m = raw[v];
          for (const auto& x : m.imu) lcm->publish(uvms::bus::ImuChannel(name), &x);
          for (const auto& x : m.dvl) lcm->publish(uvms::bus::DvlChannel(name), &x);
          for (const auto& x : m.depth) lcm->publish(uvms::bus::DepthChannel(name), &x);
          for (const auto& x : m.ahrs) lcm->publish(uvms::bus::AhrsChannel(name), &x);
          for (const auto& x : m.usbl) lcm->publish(uvms::bus::UsblChannel(name), &x);
        } else if (nd || (all && stamps.nav >= 0)) {
          lcm->publish(uvms::bus::NavChannel(name), &nav[v]);
        }
        if (fd || (all && stamps.ft >= 0)) lcm->publish(uvms::bus::FtChannel(name), &ft[v]);
        if (jd || (all && stamps.joints >= 0)) {
          lcm->publish(uvms::bus::JointsChannel(name), &joints[v]);
        }
      }
    };
    if (opt.realtime) {
      // Pace: tick k is due at wall time k T / speed.
      const auto target = wall0 + std::chrono::duration<double>(k * T / opt.speed);
      const double wait =
          std::chrono::duration<double>(target - std::chrono::steady_clock::now()).count();
      if (wait > 0) server.Pump(wait);
    }
    TickResult r = server.RunTick(k, utime, false, publish_sensors, stamps);
    if (replay) {
      for (const auto& v : cfg.vehicles) {
        const auto c = replay->CommandFor(v.name, k, utime);
        r.commands[v.name] = c.cmd;
        replay_missing += c.missing ? 1 : 0;
      }
      r.missing.clear();
    }
    for (const auto& u : server.TakeRejectedCommands()) {
      ++rejected;
      server.PublishEvent(utime, uvms::event_t::SEVERITY_WARNING, "CMD_REJECTED", u.vehicle,
                          u.reason + "; command rejected" +
                              (opt.realtime ? ", the last valid one is held"
                                            : ", waiting for a valid one for this tick"));
    }
    if (r.status == TickResult::Status::kLost) {
      std::cerr << "uvms_plant: error: controller(s) lost at tick " << k << ":";
      for (const auto& v : r.missing) std::cerr << " " << v;
      std::cerr << " (no " << "<V>_CMD for " << cfg.sim.lost_limit_s
                << " s); ending the run (sim.lockstep.on_lost: abort)" << std::endl;
      exit_code = 5;
      break;
    }
    for (int v = 0; v < n; ++v) {
      const std::string& name = cfg.vehicles[v].name;
      const auto it = r.commands.find(name);
      const bool stale = it == r.commands.end() ||
                         (opt.realtime && r.command_age_s.at(name) > cfg.sim.stale_command_limit_s);
      if (stale) {
        if (!failsafe[v] && (k > 0 || !opt.realtime)) {
          failsafe[v] = true;
          // Zero thrust; the arm's own joint loop holds the joints where they are.
          plant->SetJointServo(v, plant->Truth().q_m[v]);
          server.PublishEvent(utime, uvms::event_t::SEVERITY_ERROR, "FAILSAFE", name,
                              name + ": no fresh command (" + uvms::bus::CmdChannel(name) +
                                  "); thrusters zeroed, arm holding its joints, until a fresh "
                                  "command arrives");
        }
        plant->SetCommand(v, Eigen::VectorXd::Zero(8), Eigen::Vector4d::Zero());
        continue;
      }
      if (failsafe[v]) {
        failsafe[v] = false;
        server.PublishEvent(utime, uvms::event_t::SEVERITY_INFO, "FAILSAFE_CLEARED", name,
                            name + ": fresh commands again");
      }
      Eigen::VectorXd thrust(8);
      for (int i = 0; i < 8; ++i) thrust(i) = it->second.thrust[i];
      Eigen::Vector4d tau;
      for (int i = 0; i < 4; ++i) tau(i) = it->second.joint_torque[i];
      plant->SetCommand(v, thrust, tau);
      if (it->second.num_joint_refs == 4) {
        Eigen::Vector4d q_ref;
        for (int i = 0; i < 4; ++i) q_ref(i) = it->second.joint_position[i];
        plant->SetJointServo(v, q_ref);
      } else {
        plant->ClearJointServo(v);
      }
    }
    // Step by step, so that each truth sample goes on the bus while the physics goes on: the
    // other processes handle it then, on the other core, not in the next lockstep round trip.
    for (int i = 0; i < substeps; ++i) {
      truth.clear();
      plant->Advance(1, &truth);
      if (raw_suite) raw_suite->Sample(*plant);
      for (const auto& s : truth) publish_truth(s, k + 1);
    }
  }
  server.RunTick(k, ToUtime(plant->time()), true, nullptr);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::cerr << "uvms_plant: " << (g_stop ? "interrupted" : "finished") << " at t = "
            << plant->time() << " s (" << k << " ticks) in " << wall << " s wall, real-time factor "
            << (wall > 0 ? plant->time() / wall : 0.0) << ", " << rejected
            << " command(s) rejected, " << server.republications() << " tick re-publication(s)"
            << ", cpu " << CpuSeconds() << " s" << RoundTripSummary(server.round_trips_s());
  if (replay) std::cerr << ", " << replay_missing << " command(s) missing from the log (held)";
  if (server.link().config().active()) {
    std::cerr << "; lossy bus: dropped " << server.link().dropped() << " of "
              << server.link().received() << " datagrams received";
  }
  std::cerr << std::endl;
  if (g_stop != 0) return 128 + g_stop;
  return exit_code;
}
