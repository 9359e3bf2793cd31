// The real uvms_ctrl process: a controller hears SIM_TICK and its own <V>_* sensor channels
// only (docs/ICD.md, "Channels"), and an unknown vehicle name is a configuration error (exit 2).
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout, or stdout + stderr
};

// Runs `args` after the uvms_ctrl binary through the shell; stderr is merged when asked.
RunResult RunCtrl(const std::string& args, bool merge_stderr) {
  const std::string cmd = std::string("'") + UVMS_CTRL_PATH + "' " + args +
                          (merge_stderr ? " 2>&1" : " 2>/dev/null");
  RunResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

const std::string kScenario = std::string(UVMS_SOURCE_DIR) + "/config/scenarios/paper_4uvms.yaml";

TEST(CtrlSubscriptionsTest, FollowerListensToTheTickAndItsOwnSensorsOnly) {
  const RunResult r =
      RunCtrl("--config '" + kScenario + "' --vehicle UVMS2 --print-subscriptions", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> expected = {"SIM_TICK", "UVMS2_NAV", "UVMS2_FT", "UVMS2_JOINTS"};
  EXPECT_EQ(Lines(r.output), expected) << r.output;
}

TEST(CtrlSubscriptionsTest, LeaderListensToNothingMore) {
  // The leader's goal and obstacles come from its config, never over the bus.
  const RunResult r =
      RunCtrl("--config '" + kScenario + "' --vehicle UVMS0 --print-subscriptions", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> expected = {"SIM_TICK", "UVMS0_NAV", "UVMS0_FT", "UVMS0_JOINTS"};
  EXPECT_EQ(Lines(r.output), expected) << r.output;
}

TEST(CtrlSubscriptionsTest, UnknownVehicleExitsTwoNamingIt) {
  const RunResult r =
      RunCtrl("--config '" + kScenario + "' --vehicle NOPE --print-subscriptions", true);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'NOPE'"), std::string::npos) << r.output;
}

}  // namespace
