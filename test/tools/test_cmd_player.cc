// The real uvms_cmd_player binary, forked and exec'd: it answers a LockstepServer in this
// process over UDP multicast on loopback with the zero-order-hold values of its CSV script (or
// the recorded commands of a log), exits 0 on the end tick, 2 on a bad CSV (with file:line on
// stderr, before opening LCM) and 4 when no plant ever ticks.
//
// Ports (README: one per test): 17720 CSV run, 17721 log run, 17722 idle timeout,
// 17723 bad CSV (never opened).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"

#ifndef UVMS_CMD_PLAYER_PATH
#error "UVMS_CMD_PLAYER_PATH (the uvms_cmd_player binary) must be defined by CMake"
#endif

namespace uvms::tools {
namespace {

constexpr int64_t kDtUs = 100000;  // 0.1 s control period

// $UVMS_CMD_PLAYER overrides the binary built with the tests.
std::string PlayerPath() {
  const char* env = std::getenv("UVMS_CMD_PLAYER");
  return env != nullptr && *env != '\0' ? env : UVMS_CMD_PLAYER_PATH;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "uvms_cmd_player_" + std::to_string(::getpid()) + "_" + name;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// A running player process; its stdout and stderr go to files.
struct Player {
  pid_t pid = -1;
  std::string stderr_path;
  std::string stdout_path;
};

void RemoveOutputs(const Player& p) {
  std::remove(p.stderr_path.c_str());
  std::remove(p.stdout_path.c_str());
}

Player StartPlayer(const std::vector<std::string>& args, const std::string& tag) {
  Player p;
  p.stderr_path = TempPath(tag + ".stderr");
  p.stdout_path = TempPath(tag + ".stdout");
  const std::string binary = PlayerPath();
  p.pid = ::fork();
  if (p.pid == 0) {
    const int err = ::open(p.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int out = ::open(p.stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (err >= 0) ::dup2(err, 2);
    if (out >= 0) ::dup2(out, 1);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(binary.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);  // exec failed
  }
  return p;
}

// Exit code of the player, or -1 if it is still running after `timeout_s` (then killed).
int WaitPlayer(const Player& p, double timeout_s) {
  int status = 0;
  for (int i = 0; i < static_cast<int>(timeout_s / 0.02); ++i) {
    if (::waitpid(p.pid, &status, WNOHANG) == p.pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    ::usleep(20000);
  }
  ::kill(p.pid, SIGKILL);
  ::waitpid(p.pid, &status, 0);
  return -1;
}

std::string Header() {
  return "t,vehicle,thrust_0,thrust_1,thrust_2,thrust_3,thrust_4,thrust_5,thrust_6,thrust_7,"
         "tau_0,tau_1,tau_2,tau_3\n";
}

// Row values: thrust_j = base + j, tau_j = base + 0.5 + j.
std::string Row(const std::string& t, const std::string& vehicle, double base) {
  std::ostringstream out;
  out << t << "," << vehicle;
  for (int j = 0; j < 8; ++j) out << "," << base + j;
  for (int j = 0; j < 4; ++j) out << "," << base + 0.5 + j;
  out << "\n";
  return out.str();
}

// The CSV's zero-order-hold value at time t_us, worked out by hand from the rows below:
// base of the row that applies, or NaN-free "no row yet" (-1 -> zero command).
double ExpectedBase(const std::string& vehicle, int64_t t_us) {
  if (vehicle == "UVMS0") {  // rows at 0, 0.25, 1.0, 2.05 s
    if (t_us >= 2050000) return 40;
    if (t_us >= 1000000) return 30;
    if (t_us >= 250000) return 20;
    return 10;
  }
  // UVMS1: rows at 0.3, 0.7, 1.55 s; nothing before 0.3 s.
  if (t_us >= 1550000) return 70;
  if (t_us >= 700000) return 60;
  if (t_us >= 300000) return 50;
  return -1;
}

std::vector<double> ExpectedThrust(double base) {
  std::vector<double> v(8, 0.0);
  if (base >= 0) {
    for (int j = 0; j < 8; ++j) v[static_cast<size_t>(j)] = base + j;
  }
  return v;
}

std::vector<double> ExpectedTorque(double base) {
  std::vector<double> v(4, 0.0);
  if (base >= 0) {
    for (int j = 0; j < 4; ++j) v[static_cast<size_t>(j)] = base + 0.5 + j;
  }
  return v;
}

bus::LockstepServerConfig ServerConfig(const std::vector<std::string>& vehicles) {
  bus::LockstepServerConfig cfg;
  cfg.vehicles = vehicles;
  for (const auto& name : vehicles) cfg.counts[name] = bus::ActuatorCounts{8, 4};
  cfg.retransmit_timeout_s = 0.05;
  cfg.lost_limit_s = 5.0;
  cfg.hello_timeout_s = 10.0;
  cfg.source = "test_cmd_player";
  return cfg;
}

TEST(CmdPlayer, PlaysCsvZeroOrderHoldInLockstepAndExitsOnEndTick) {
  const std::string url = "udpm://239.255.76.67:17720?ttl=0";
  const std::string csv = TempPath("two.csv");
  {
    std::ofstream out(csv);
    out << "# two vehicles, interleaved, times off the 0.1 s grid\n"
        << Header() << Row("0", "UVMS0", 10) << Row("0.3", "UVMS1", 50)
        << Row("0.25", "UVMS0", 20) << Row("0.7", "UVMS1", 60) << Row("1.0", "UVMS0", 30)
        << Row("1.55", "UVMS1", 70) << Row("2.05", "UVMS0", 40);
  }
  const Player player = StartPlayer(
      {"--vehicles", "UVMS0,UVMS1", "--csv", csv, "--lcm-url", url, "--idle-timeout", "10"},
      "csv");
  ASSERT_GT(player.pid, 0);

  auto lcm = bus::OpenLcm(url);
  const std::vector<std::string> vehicles = {"UVMS0", "UVMS1"};
  bus::LockstepServer server(lcm.get(), ServerConfig(vehicles));
  const std::vector<std::string> no_hello = server.WaitForHellos();
  ASSERT_TRUE(no_hello.empty()) << "no hello from the player; its stderr:\n"
                                << ReadFile(player.stderr_path);
  constexpr int kTicks = 30;
  for (int64_t k = 0; k < kTicks; ++k) {
    const int64_t utime = k * kDtUs;
    const bus::TickResult r = server.RunTick(k, utime, false, nullptr);
    ASSERT_EQ(r.status, bus::TickResult::Status::kOk) << "tick " << k;
    for (const auto& v : vehicles) {
      const actuator_cmd_t& c = r.commands.at(v);
      const double base = ExpectedBase(v, utime);
      EXPECT_EQ(c.tick, k) << v;
      EXPECT_EQ(c.utime, utime) << v;
      ASSERT_EQ(c.num_thrusters, 8) << v << " tick " << k;
      ASSERT_EQ(c.num_joints, 4) << v << " tick " << k;
      EXPECT_EQ(c.thrust, ExpectedThrust(base)) << v << " tick " << k;
      EXPECT_EQ(c.joint_torque, ExpectedTorque(base)) << v << " tick " << k;
    }
  }
  server.RunTick(kTicks, kTicks * kDtUs, true, nullptr);
  EXPECT_EQ(WaitPlayer(player, 5.0), 0) << "player stderr:\n" << ReadFile(player.stderr_path);
  // UVMS1 had no row for ticks 0..2 (t < 0.3 s): reported, not an error.
  EXPECT_NE(ReadFile(player.stderr_path).find("UVMS1: 3 of 30 ticks had no scripted command"),
            std::string::npos)
      << ReadFile(player.stderr_path);
  RemoveOutputs(player);
  std::remove(csv.c_str());
}

TEST(CmdPlayer, ReplaysALogByTick) {
  const std::string url = "udpm://239.255.76.67:17721?ttl=0";
  const std::string log_path = TempPath("replay.lcm");
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    for (int64_t k = -1; k < 10; ++k) {  // hello, then ticks 0..9 except 4
      if (k == 4) continue;
      actuator_cmd_t c{};
      c.tick = k;
      c.utime = k * kDtUs;
      if (k >= 0) {
        c.num_thrusters = 8;
        c.thrust.assign(8, static_cast<double>(k));
        c.num_joints = 4;
        c.joint_torque.assign(4, -static_cast<double>(k));
      }
      std::vector<unsigned char> buf(static_cast<size_t>(c.getEncodedSize()));
      c.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent ev{};
      ev.timestamp = 1000 + k;
      ev.channel = "UVMS3_CMD";
      ev.datalen = static_cast<int32_t>(buf.size());
      ev.data = buf.data();
      ASSERT_EQ(log.writeEvent(&ev), 0);
    }
  }
  const Player player =
      StartPlayer({"--vehicles=UVMS3", "--log=" + log_path, "--lcm-url=" + url}, "log");
  ASSERT_GT(player.pid, 0);
  auto lcm = bus::OpenLcm(url);
  bus::LockstepServer server(lcm.get(), ServerConfig({"UVMS3"}));
  ASSERT_TRUE(server.WaitForHellos().empty()) << ReadFile(player.stderr_path);
  for (int64_t k = 0; k < 12; ++k) {
    const bus::TickResult r = server.RunTick(k, k * kDtUs, false, nullptr);
    ASSERT_EQ(r.status, bus::TickResult::Status::kOk) << "tick " << k;
    const actuator_cmd_t& c = r.commands.at("UVMS3");
    // Tick 4 holds tick 3; ticks 10, 11 hold tick 9.
    const double recorded = k == 4 ? 3.0 : (k > 9 ? 9.0 : static_cast<double>(k));
    EXPECT_EQ(c.tick, k);
    EXPECT_EQ(c.thrust, std::vector<double>(8, recorded)) << "tick " << k;
    EXPECT_EQ(c.joint_torque, std::vector<double>(4, -recorded)) << "tick " << k;
  }
  server.RunTick(12, 12 * kDtUs, true, nullptr);
  EXPECT_EQ(WaitPlayer(player, 5.0), 0) << ReadFile(player.stderr_path);
  EXPECT_NE(ReadFile(player.stderr_path).find("UVMS3: 3 of 12 ticks had no scripted command"),
            std::string::npos)
      << ReadFile(player.stderr_path);
  RemoveOutputs(player);
  std::remove(log_path.c_str());
}

TEST(CmdPlayer, BadCsvExits2WithFileAndLine) {
  const std::string csv = TempPath("bad.csv");
  {
    std::ofstream out(csv);
    out << Header() << Row("0", "UVMS0", 1) << "0.5,UVMS0,1,2,x,4,5,6,7,8,0,0,0,0\n";
  }
  const Player player = StartPlayer(
      {"--vehicles", "UVMS0", "--csv", csv, "--lcm-url", "udpm://239.255.76.67:17723?ttl=0"},
      "bad");
  ASSERT_GT(player.pid, 0);
  EXPECT_EQ(WaitPlayer(player, 5.0), 2);
  const std::string err = ReadFile(player.stderr_path);
  EXPECT_NE(err.find(csv + ":3: column 5 (thrust_2): 'x' is not a number"), std::string::npos)
      << err;
  RemoveOutputs(player);
  std::remove(csv.c_str());

  // Bad flags are exit 2 as well.
  const Player no_source = StartPlayer({"--vehicles", "UVMS0"}, "flags");
  EXPECT_EQ(WaitPlayer(no_source, 5.0), 2);
  EXPECT_NE(ReadFile(no_source.stderr_path).find("exactly one of --csv FILE and --log FILE"),
            std::string::npos)
      << ReadFile(no_source.stderr_path);
  RemoveOutputs(no_source);
}

TEST(CmdPlayer, ExitsWith4WhenNoPlantTicks) {
  const std::string csv = TempPath("idle.csv");
  {
    std::ofstream out(csv);
    out << Header() << Row("0", "UVMS0", 1);
  }
  const Player player =
      StartPlayer({"--vehicles", "UVMS0", "--csv", csv, "--lcm-url",
                   "udpm://239.255.76.67:17722?ttl=0", "--idle-timeout", "0.5"},
                  "idle");
  ASSERT_GT(player.pid, 0);
  EXPECT_EQ(WaitPlayer(player, 10.0), 4) << ReadFile(player.stderr_path);
  EXPECT_NE(ReadFile(player.stderr_path).find("no SIM_TICK for 0.5 s"), std::string::npos)
      << ReadFile(player.stderr_path);
  RemoveOutputs(player);
  std::remove(csv.c_str());
}

}  // namespace
}  // namespace uvms::tools
