// uvms_ctrl: one vehicle's controller on the LCM bus. A thin front end around
// uvms::ctrl::UvmsController: it hears SIM_TICK and its own <V>_NAV, <V>_FT, <V>_JOINTS only,
// answers every tick with <V>_CMD and reports <V>_CTRL. Time comes from the messages.

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/command_messages.h"
#include "uvms/bus/ctrl_messages.h"
#include "uvms/bus/events.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/modem_messages.h"
#include "uvms/bus/validate.h"
#include "uvms/common/cpu_time.h"
#include "uvms/config/config.h"
#include "uvms/ctrl/controller_config.h"
#include "uvms/ctrl/uvms_controller.h"

namespace {

constexpr const char* kUsage =
    "usage: uvms_ctrl --config SCENARIO.yaml --vehicle NAME [--lcm-url URL]\n"
    "                 [--idle-timeout S] [--print-subscriptions] [--report-compute-time]\n"
    "       uvms_ctrl --config SCENARIO.yaml [--vehicle NAME] --check [--key-report FILE]\n"
    "  --config               scenario file; the vehicle's role (leader/follower) comes from it\n"
    "  --vehicle              vehicle name, e.g. UVMS1 (channel prefix)\n"
    "  --lcm-url              LCM URL (default $UVMS_LCM_URL or udpm://239.255.76.67:7667?ttl=0)\n"
    "  --idle-timeout S       exit with code 4 when the first SIM_TICK does not arrive within S\n"
    "                         wall seconds (60); after it, sim.lockstep.tick_timeout_s applies\n"
    "  --print-subscriptions  print the channels this controller listens to and exit\n"
    "  --check                load the controller config (of NAME, or of every vehicle) and exit\n"
    "  --key-report FILE      with --check: write how the loader used each key to FILE\n"
    "  --report-compute-time  fill ctrl_status_t.step_compute_time (wall clock; makes <V>_CTRL\n"
    "                         differ between runs)\n"
    "  --bus-key FILE         authenticated bus: sign every message with the run's key (FILE:\n"
    "                         32..4096 bytes, mode 0600), drop received ones that fail\n"
    "                         (docs/SECURITY.md)\n"
    "  --bus-allow-sources CH=ADDR[,ADDR][;CH=...]  accept CH only from these IPv4 addresses\n"
    "exit codes: 0 end of run, 2 bad config or arguments, 3 LCM unusable, 4 no SIM_TICK\n"
    "(the plant is gone)\n"
    "environment: UVMS_BUS_DROP, UVMS_BUS_DELAY_MS, UVMS_BUS_SEED make the bus lossy (tests;\n"
    "docs/RELIABILITY.md)\n";

// Loads the controller of `vehicle` (of every vehicle if empty, as --check does) from the
// scenario at `path`; on a bad config prints the error (naming the file and key) and returns
// nullptr (exit code 2). Returns the controller of the last vehicle loaded.
std::unique_ptr<uvms::ctrl::UvmsController> LoadControllers(const std::string& path,
                                                            const std::string& vehicle) {
  std::string who = "uvms_ctrl";
  try {
    const auto root = uvms::config::Node::LoadFile(path);
    const std::vector<std::string> names =
        vehicle.empty() ? uvms::ctrl::VehicleNames(root) : std::vector<std::string>{vehicle};
    std::unique_ptr<uvms::ctrl::UvmsController> controller;
    for (const auto& v : names) {
      who = "uvms_ctrl[" + v + "]";
      controller = std::make_unique<uvms::ctrl::UvmsController>(
          uvms::ctrl::LoadControllerConfig(root, v));
    }
    return controller;
  } catch (const uvms::config::ConfigError& e) {
    std::cerr << who << ": config error: " << e.what() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << who << ": config error: " << path << ": " << e.what() << std::endl;
  }
  return nullptr;
}

// --check: exit 0 if the controller config (of `vehicle`, or of every vehicle) loads, else 2;
// with a key report, how the loader used every key (test/faults_input/config_cases.py).
int CheckConfig(const std::string& path, const std::string& vehicle,
                const std::string& key_report) {
  if (!key_report.empty()) uvms::config::StartKeyUseLog();
  if (!LoadControllers(path, vehicle)) return 2;
  try {
    if (!key_report.empty()) uvms::config::WriteKeyUses(key_report);
  } catch (const uvms::config::ConfigError& e) {
    std::cerr << "uvms_ctrl: error: " << e.what() << std::endl;
    return 2;
  }
  std::cout << "uvms_ctrl: " << path << ": valid controller config for "
            << (vehicle.empty() ? "every vehicle" : vehicle) << "\n";
  return 0;
}

// The command line. ParseArgs returns -1 to go on, else the exit code (help, bad arguments).
struct Args {
  std::string config_path, vehicle, url = uvms::bus::DefaultLcmUrl();
  double idle_timeout = 60.0;
  bool print_subscriptions = false, report_compute = false, check = false;
  std::string key_report;
  std::string bus_key, bus_allow_sources;
};

int ParseArgs(int argc, char** argv, Args* args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "uvms_ctrl: error: " << a << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--config") args->config_path = value();
    else if (a == "--vehicle") args->vehicle = value();
    else if (a == "--lcm-url") args->url = value();
    else if (a == "--idle-timeout") {
      const std::string s = value();
      char* end = nullptr;
      args->idle_timeout = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !(args->idle_timeout > 0)) {
        std::cerr << "uvms_ctrl: error: --idle-timeout expects seconds > 0, got '" << s << "'\n";
        return 2;
      }
    } else if (a == "--print-subscriptions") args->print_subscriptions = true;
    else if (a == "--report-compute-time") args->report_compute = true;
    else if (a == "--check") args->check = true;
    else if (a == "--key-report") args->key_report = value();
    else if (a == "--bus-key") args->bus_key = value();
    else if (a == "--bus-allow-sources") args->bus_allow_sources = value();
    else if (a == "-h" || a == "--help") { std::cout << kUsage; return 0; }
    else {
      std::cerr << "uvms_ctrl: error: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (args->config_path.empty() || (args->vehicle.empty() && !args->check)) {
    std::cerr << "uvms_ctrl: error: --config and --vehicle are required\n" << kUsage;
    return 2;
  }
  return -1;
}

// The controller's inputs from the tick's sensor messages; false if the joints message does
// not carry the arm's m joints. Preconditions: s.nav and s.joints present.
bool FillInputs(const uvms::tick_t& tick, const uvms::bus::SensorSnapshot& s, int m,
                uvms::ctrl::ControllerInputs* in) {
  in->t = static_cast<double>(tick.utime) * 1e-6;
  for (int i = 0; i < 3; ++i) {
    in->p_WB(i) = s.nav->position[i];
    in->rpy_WB(i) = s.nav->rpy[i];
    in->v_WB_B(i) = s.nav->linear_velocity[i];
    in->w_WB_B(i) = s.nav->angular_velocity[i];
  }
  if (s.joints->num_joints != m || static_cast<int>(s.joints->position.size()) != m ||
      static_cast<int>(s.joints->velocity.size()) != m) {
    return false;
  }
  in->q_m.resize(m);
  in->qdot_m.resize(m);
  for (int i = 0; i < m; ++i) {
    in->q_m(i) = s.joints->position[i];
    in->qdot_m(i) = s.joints->velocity[i];
  }
  if (s.ft) {
    for (int i = 0; i < 3; ++i) {
      in->force_E(i) = s.ft->force[i];
      in->torque_E(i) = s.ft->torque[i];
    }
  }
  return true;
}

// A fault of the control step: a fatal CONTROLLER_FAULT event on the bus and on stderr.
void PublishFault(lcm::LCM* lcm, const uvms::tick_t& tick, const std::string& who, const std::string& vehicle,
                  const std::string& what) {
  const std::string text = what + "; actuators zeroed";
  uvms::bus::PublishEvent(lcm, tick.utime, uvms::bus::kSeverityFatal, who, "CONTROLLER_FAULT",
                          vehicle, text);
  std::cerr << who << ": error: " << text << std::endl;
}

// The step covers the time since the last tick stepped (utime last_step_utime, -1: none):
// tick.dt in lockstep, more in real time after a lost or skipped tick [s].
double StepDt(const uvms::tick_t& tick, int64_t last_step_utime) {
  const int64_t gap = last_step_utime >= 0 ? tick.utime - last_step_utime : 0;
  return gap > std::llround(tick.dt * 1e6) ? static_cast<double>(gap) * 1e-6 : tick.dt;
}

// <V>_CMD from the step's outputs.
uvms::actuator_cmd_t Command(const uvms::ctrl::ControllerOutputs& last) {
  uvms::bus::ActuatorCommand c;
  c.thrust = last.thrust;
  c.joint_torque = last.joint_torque;
  c.joint_servo = last.joint_servo;
  c.joint_position = last.joint_position_ref;
  return uvms::bus::ToCommandMessage(c);
}

// <V>_CTRL of a tick from the step's outputs (the counters and the compute time are filled
// by the caller).
uvms::bus::CtrlStatusValues StatusValues(bool leader, const uvms::ctrl::ControllerOutputs& last) {
  uvms::bus::CtrlStatusValues st;
  st.leader = leader;
  st.x_desired = last.x_desired;
  st.xdot_desired = last.xdot_desired;
  st.xddot_desired = last.xddot_desired;
  st.x_object = last.x_object;
  st.v_object = last.v_object;
  st.pose_error = last.pose_error;
  st.estimation_error = last.estimation_error;
  st.rho = last.rho;
  st.z = last.z;
  st.theta_norm = last.theta_norm;
  st.theta_d_norm = last.theta_d_norm;
  st.external_wrench = last.external_wrench;
  st.measured_wrench = last.measured_wrench;
  st.u = last.u;
  st.vehicle_disturbance = last.vehicle_disturbance;
  st.desired_source = static_cast<int8_t>(last.desired_source);
  st.comm_age = last.comm_age;
  return st;
}

// The end-of-run line on stderr.
void ReportEnd(const std::string& who, int rc, const uvms::bus::LockstepClient& client) {
  const double cpu_s = uvms::cpu::ProcessSeconds();
  std::cerr << who << ": " << (rc == 0 ? "end of run" : "stopped") << " after " << client.steps()
            << " ticks, cpu " << cpu_s << " s";
  if (client.skipped_ticks() > 0) {
    std::cerr << ", real time: " << client.skipped_ticks() << " tick(s) skipped (deadline misses)";
  }
  if (client.link().config().active()) {
    std::cerr << "; lossy bus: dropped " << client.link().dropped() << " of "
              << client.link().received() << " datagrams received, " << client.sensor_waits()
              << " tick(s) waited for a lost sensor message, " << client.republished_commands()
              << " command(s) re-sent";
  }
  std::cerr << std::endl;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const int rc = ParseArgs(argc, argv, &args); rc >= 0) return rc;
  const std::string &config_path = args.config_path, &vehicle = args.vehicle, &url = args.url;
  const bool print_subscriptions = args.print_subscriptions, report_compute = args.report_compute;
  if (args.check) return CheckConfig(config_path, vehicle, args.key_report);
  const std::string who = "uvms_ctrl[" + vehicle + "]";

  const std::unique_ptr<uvms::ctrl::UvmsController> controller =
      LoadControllers(config_path, vehicle);
  if (!controller) return 2;
  const bool leader = controller->config().leader;

  std::unique_ptr<lcm::LCM> lcm;
  if (print_subscriptions) {
    lcm = std::make_unique<lcm::LCM>("memq://");
  } else {
    uvms::bus::ApplyBusSecurityOrExit(args.bus_key, args.bus_allow_sources,
                                      uvms::bus::CtrlSender(vehicle), who);
    lcm = uvms::bus::OpenLcmOrExit(url, who);
  }
  bool failed = false;
  uvms::ctrl::ControllerOutputs last;
  int64_t last_utime = 0;
  int64_t last_step_utime = -1;  // utime of the last tick stepped
  double compute_s = 0.0;
  // A fault of the control step: report it once, zero the actuators for the rest of the run.
  auto fault = [&](const uvms::tick_t& tick, const std::string& what) {
    failed = true;
    PublishFault(lcm.get(), tick, who, vehicle, what);
  };
  // Acoustic communication (a `comms:` section): the modem's packets. <V>_MODEM_TX goes out
  // every tick after the command (empty in lean mode); the newest is re-sent whenever a tick
  // cannot be stepped yet (uvms_acomms may be waiting for it, docs/ICD.md).
  const auto& ccfg = controller->config();
  uvms::modem_packet_t tx{};
  bool has_tx = false;
  int64_t tx_seq = 0;
  int32_t frames_sent = 0, frames_received = 0;
  std::vector<uint8_t> outgoing;  // the frame the controller handed its modem at this tick
  const std::string tx_channel = uvms::bus::ModemTxChannel(vehicle);
  // This vehicle's own counts: its thruster layout and its arm (the plant checks them too).
  const uvms::bus::ActuatorCounts counts{controller->num_thrusters(), controller->num_joints()};
  uvms::bus::LockstepClient client(
      lcm.get(), vehicle, counts.joints, [&](const uvms::tick_t& tick, const uvms::bus::SensorSnapshot& s) {
        outgoing.clear();
        if (ccfg.comms && s.modem_rx && s.modem_rx->utime == tick.utime) {
          const std::vector<std::vector<uint8_t>> payloads =
              uvms::bus::PayloadsFor(*s.modem_rx, ccfg.vehicle_index);
          frames_received += static_cast<int32_t>(payloads.size());
          if (ccfg.explicit_comms) controller->ReceiveFrames(payloads);
        }
        const uvms::actuator_cmd_t cmd = uvms::bus::OffCommand(counts);
        if (!s.nav || !s.joints || (controller->config().has_object && !s.ft) || failed) {
          return cmd;  // nothing to act on yet: actuators off
        }
        uvms::ctrl::ControllerInputs in;
        if (!FillInputs(tick, s, counts.joints, &in)) return cmd;
        // The step covers the time since the last one stepped: tick.dt in lockstep, more in
        // real time after a tick that was lost or skipped (docs/RELIABILITY.md).
        const double dt = StepDt(tick, last_step_utime);
        last_step_utime = tick.utime;
        const auto t0 = std::chrono::steady_clock::now();
        try {
          last = controller->Step(in, dt);
          outgoing = controller->TakeOutgoingFrame();
        } catch (const std::exception& e) {
          fault(tick, std::string("controller step failed: ") + e.what());
          return cmd;
        }
        compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const uvms::actuator_cmd_t out = Command(last);
        // Never publish what the plant would reject (a NaN from the control law).
        const std::string bad = uvms::bus::CheckCommand(out, uvms::bus::CmdChannel(vehicle), counts);
        if (!bad.empty()) {
          fault(tick, "the control step produced an invalid command (" + bad + ")");
          return cmd;
        }
        last_utime = tick.utime;
        return out;
      });
  // Test option (docs/RELIABILITY.md, crash loop): UVMS_TEST_CTRL_ABORT_AFTER=V:N makes the
  // controller of vehicle V abort (SIGABRT) after it has published N commands.
  int64_t abort_after = -1;
  if (const char* e = std::getenv("UVMS_TEST_CTRL_ABORT_AFTER")) {
    const std::string spec = e;
    const auto colon = spec.find(':');
    char* end = nullptr;
    const long n = colon == std::string::npos ? -1 : std::strtol(spec.c_str() + colon + 1, &end, 10);
    if (colon == std::string::npos || n < 1 || *end != '\0') {
      std::cerr << who << ": error: UVMS_TEST_CTRL_ABORT_AFTER expects VEHICLE:N (N >= 1), got '"
                << spec << "'" << std::endl;
      return 2;
    }
    if (spec.substr(0, colon) == vehicle) {
      abort_after = n;
      std::cerr << who << ": test option: aborting after " << n
                << " commands (UVMS_TEST_CTRL_ABORT_AFTER)" << std::endl;
    }
  }
  client.after_command = [&](const uvms::tick_t& tick) {
    if (abort_after > 0 && client.steps() >= abort_after) {
      std::cerr << who << ": test option UVMS_TEST_CTRL_ABORT_AFTER: aborting at tick " << tick.tick
                << std::endl;
      std::abort();
    }
    if (ccfg.comms) {
      tx = uvms::bus::ModemTxPacket(tick.utime, tx_seq++, tick.tick, ccfg.vehicle_index, outgoing);
      if (!outgoing.empty()) ++frames_sent;
      has_tx = true;
      uvms::bus::Publish(lcm.get(), tx_channel, &tx);
    }
    if (last_utime != tick.utime) return;
    uvms::bus::CtrlStatusValues values = StatusValues(leader, last);
    values.step_compute_time = report_compute ? compute_s : 0.0;
    values.rejected_msg_count = client.rejected_messages();
    values.frames_sent = frames_sent;
    values.frames_received = frames_received;
    const auto st = uvms::bus::ToCtrlStatusMessage(tick.utime, tick.tick, values);
    uvms::bus::Publish(lcm.get(), uvms::bus::CtrlChannel(vehicle), &st);
  };
  if (ccfg.comms) {
    client.EnableModem(ccfg.team_size);
    client.on_tick_not_stepped = [&](const uvms::tick_t&) {
      if (has_tx) uvms::bus::Publish(lcm.get(), tx_channel, &tx);
    };
  }
  if (print_subscriptions) {
    for (const auto& c : client.SubscribedChannels()) std::cout << c << "\n";
    return 0;
  }
  // The bus is read in this thread, and only this vehicle's datagrams wake the process (the
  // bus carries every vehicle's sensors).
  if (const std::string why = client.ReceiveInline(); !why.empty()) {
    std::cerr << who << ": note: " << why << std::endl;
  }
  std::cerr << who << ": " << (leader ? "leader" : "follower") << " ready on " << url
            << " (load share c_i " << controller->config().load_share << ", "
            << controller->config().thrusters.size() << " thrusters, "
            << controller->config().arm.num_joints() << " joints)" << std::endl;
  const int rc = client.Run(args.idle_timeout, controller->config().tick_timeout_s);
  ReportEnd(who, rc, client);
  return rc;
}
