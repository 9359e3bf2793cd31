// The real uvms_logger binary, forked and exec'd, records a bus on loopback multicast: the
// data channels are in its log, the start-up self-test channels (LCM_SELF_TEST,
// UVMS_SELFTEST_*) are not. Port (README: one per test): 17724.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/lcm_open.h"

#ifndef UVMS_LOGGER_PATH
#error "UVMS_LOGGER_PATH (the uvms_logger binary) must be defined by CMake"
#endif

namespace uvms::tools {
namespace {

constexpr const char* kUrl = "udpm://239.255.76.67:17724?ttl=0";

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "uvms_logger_" + std::to_string(::getpid()) + "_" + name;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Exit code of `pid`, or -1 if it is still running after `timeout_s` (then killed).
int Wait(pid_t pid, double timeout_s) {
  int status = 0;
  for (int i = 0; i < static_cast<int>(timeout_s / 0.02); ++i) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    ::usleep(20000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

TEST(UvmsLogger, RecordsDataButNoSelfTestChannel) {
  const std::string log_path = TempPath("run.lcm");
  const std::string err_path = TempPath("stderr");
  const std::string binary = UVMS_LOGGER_PATH;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (err >= 0) ::dup2(err, 2);
    ::execl(binary.c_str(), binary.c_str(), "--lcm-url", kUrl, log_path.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Until the logger has subscribed (it says so on stderr).
  for (int i = 0; i < 250 && ReadFile(err_path).find("recording") == std::string::npos; ++i) {
    ::usleep(20000);
  }
  ASSERT_NE(ReadFile(err_path).find("recording"), std::string::npos) << ReadFile(err_path);

  // A process opening the bus: LCM's own self test and OpenLcm's UVMS_SELFTEST_<pid>_<n>.
  auto lcm = uvms::bus::OpenLcm(kUrl);
  const uint8_t payload[4] = {1, 2, 3, 4};
  for (int i = 0; i < 5; ++i) {
    lcm->publish("LCM_SELF_TEST", payload, sizeof payload);
    lcm->publish("UVMS_SELFTEST_1_2", payload, sizeof payload);
    lcm->publish("SIM_EVENT", payload, sizeof payload);
    lcm->publish("UVMS_SELFTESTING", payload, sizeof payload);  // not a self-test channel
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGTERM);
  ASSERT_EQ(Wait(pid, 10.0), 0) << ReadFile(err_path);

  std::map<std::string, int> channels;
  {
    lcm::LogFile log(log_path, "r");
    ASSERT_TRUE(log.good());
    while (const lcm::LogEvent* e = log.readNextEvent()) ++channels[e->channel];
  }
  std::string seen;
  for (const auto& [c, n] : channels) seen += c + " x" + std::to_string(n) + "; ";
  EXPECT_EQ(channels["SIM_EVENT"], 5) << seen;
  EXPECT_EQ(channels["UVMS_SELFTESTING"], 5) << seen;
  for (const auto& [c, n] : channels) {
    EXPECT_FALSE(uvms::bus::IsSelfTestChannel(c)) << "self-test channel recorded: " << c;
    EXPECT_EQ(c.rfind("UVMS_SELFTEST_", 0), std::string::npos) << c;
    EXPECT_NE(c, "LCM_SELF_TEST");
  }
  // At least the 10 published here (plus the self tests of opening the bus) were seen.
  const std::string err = ReadFile(err_path);
  const auto at = err.find(" self-test messages not recorded");
  ASSERT_NE(at, std::string::npos) << err;
  const auto open = err.rfind('(', at);
  ASSERT_NE(open, std::string::npos) << err;
  EXPECT_GE(std::atoi(err.c_str() + open + 1), 10) << err;
  std::remove(log_path.c_str());
  std::remove(err_path.c_str());
}

}  // namespace
}  // namespace uvms::tools
