// uvms::progress::Progress (common/include/uvms/common/progress.h): the lines a log gets (one per
// tenth of the work, then the 100% line) and the terminal form (a rewritten line).
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "uvms/common/progress.h"

namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(Progress, LinesModePrintsTheStartEachTenthOnceAndTheEnd) {
  testing::internal::CaptureStderr();
  uvms::progress::Progress p("job", 1000.0, "items", uvms::progress::Mode::kLines);
  for (int i = 1; i <= 1000; ++i) p.Update(i);  // 1000 updates, 10 tenths
  p.Done();
  const auto lines = Lines(testing::internal::GetCapturedStderr());
  // The first update (0%: the work has started), 10%, ..., 90% once each (100% only from
  // Done), then the 100% line.
  ASSERT_EQ(lines.size(), 11u);
  const std::regex form(R"(job: +(\d+)% \((\d+) of 1000 items\), \d+ s elapsed, ETA (\d+ s|-))");
  for (size_t k = 0; k < lines.size(); ++k) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(lines[k], m, form)) << lines[k];
    const int tenth = k == 0 ? 0 : static_cast<int>(k);
    EXPECT_EQ(std::stoi(m[1]), 10 * tenth) << lines[k];
    EXPECT_EQ(std::stoi(m[2]), k == 0 ? 1 : 100 * tenth) << lines[k];
  }
}

TEST(Progress, TerminalModeRewritesOneLine) {
  testing::internal::CaptureStderr();
  uvms::progress::Progress p("job", 10.0, "s", uvms::progress::Mode::kTerminal);
  for (int i = 1; i <= 10; ++i) p.Update(i);  // within 0.2 s: at most one rewrite
  p.Done();
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(Lines(out).size(), 1u) << out;           // one line, ended by Done
  EXPECT_EQ(out.front(), '\r');
  EXPECT_NE(out.find("100% (10 of 10 s)"), std::string::npos) << out;
}

TEST(Progress, NoneIsSilentAndModesParse) {
  testing::internal::CaptureStderr();
  uvms::progress::Progress p("job", 10.0, "s", uvms::progress::Mode::kNone);
  for (int i = 1; i <= 10; ++i) p.Update(i);
  p.Done();
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  uvms::progress::Mode m = uvms::progress::Mode::kNone;
  EXPECT_TRUE(uvms::progress::ParseMode("lines", &m));
  EXPECT_EQ(m, uvms::progress::Mode::kLines);
  EXPECT_TRUE(uvms::progress::ParseMode("terminal", &m));
  EXPECT_EQ(m, uvms::progress::Mode::kTerminal);
  EXPECT_FALSE(uvms::progress::ParseMode("loud", &m));
}

}  // namespace
