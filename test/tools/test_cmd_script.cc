// The command sources of uvms_cmd_player without any LCM process: CSV parsing with its
// zero-order-hold lookup and its error messages (file:line, column, what is expected), and
// reading <V>_CMD back from a small LCM log written here with lcm::LogFile.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "cmd_script.h"
#include "uvms/tick_t.hpp"

namespace uvms::tools {
namespace {

const std::vector<std::string> kTwo = {"UVMS0", "UVMS1"};
// How uvms_cmd_player names the log and the vehicle list in its messages.
const LogOptionNames kPlayer = {"--log", "--vehicles"};
// The scripts below are for BlueROV2 Heavy vehicles (8 thrusters) with 4-joint arms.
constexpr int kScriptThrusters = 8;
constexpr int kScriptJoints = 4;
constexpr bus::ActuatorCounts kCounts{kScriptThrusters, kScriptJoints};

std::string Header() {
  return "t,vehicle,thrust_0,thrust_1,thrust_2,thrust_3,thrust_4,thrust_5,thrust_6,thrust_7,"
         "tau_0,tau_1,tau_2,tau_3\n";
}

// A row whose thrusts are base + j and torques base + 10 + j.
std::string Row(const std::string& t, const std::string& vehicle, double base) {
  std::ostringstream out;
  out << t << "," << vehicle;
  for (int j = 0; j < kScriptThrusters; ++j) out << "," << base + j;
  for (int j = 0; j < kScriptJoints; ++j) out << "," << base + 10 + j;
  out << "\n";
  return out.str();
}

CsvCommandScript ParseCsv(const std::string& text,
                          const std::vector<std::string>& vehicles = kTwo) {
  std::istringstream in(text);
  return CsvCommandScript::Parse(in, "script.csv", vehicles);
}

// The message of the CmdScriptError thrown by parsing `text`, or "" if none is thrown.
std::string CsvError(const std::string& text, const std::vector<std::string>& vehicles = kTwo) {
  try {
    ParseCsv(text, vehicles);
  } catch (const CmdScriptError& e) {
    return e.what();
  }
  return "";
}

double Thrust0(const CommandSource& s, const std::string& v, int64_t utime) {
  return s.CommandFor(v, 0, utime).cmd.thrust.at(0);
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "uvms_cmd_script_" + std::to_string(::getpid()) + "_" + name;
}

TEST(CsvCommandScript, ZeroOrderHoldLookup) {
  const CsvCommandScript s = ParseCsv(Header() + Row("0", "UVMS0", 100) +
                                      Row("0.5", "UVMS1", 200) +  // vehicles interleave
                                      Row("0.25", "UVMS0", 110) + Row("1.0", "UVMS0", 120) +
                                      Row("1.5", "UVMS1", 210));
  ASSERT_EQ(s.rows("UVMS0").size(), 3u);
  ASSERT_EQ(s.rows("UVMS1").size(), 2u);
  // UVMS0: the last row at or before the tick's time.
  EXPECT_EQ(Thrust0(s, "UVMS0", 0), 100);
  EXPECT_EQ(Thrust0(s, "UVMS0", 200000), 100);
  EXPECT_EQ(Thrust0(s, "UVMS0", 249999), 100);
  EXPECT_EQ(Thrust0(s, "UVMS0", 250000), 110);  // a row applies from its own t on
  EXPECT_EQ(Thrust0(s, "UVMS0", 999999), 110);
  EXPECT_EQ(Thrust0(s, "UVMS0", 1000000), 120);
  EXPECT_EQ(Thrust0(s, "UVMS0", 100000000), 120);  // the last row holds forever
  // UVMS1: zero before its first row, flagged as missing.
  const ScriptedCommand before = s.CommandFor("UVMS1", 4, 400000);
  EXPECT_TRUE(before.missing);
  EXPECT_EQ(before.cmd.thrust, std::vector<double>(8, 0.0));
  EXPECT_EQ(before.cmd.joint_torque, std::vector<double>(4, 0.0));
  const ScriptedCommand at = s.CommandFor("UVMS1", 5, 500000);
  EXPECT_FALSE(at.missing);
  EXPECT_EQ(at.cmd.tick, 5);
  EXPECT_EQ(at.cmd.utime, 500000);
  ASSERT_EQ(at.cmd.num_thrusters, 8);
  ASSERT_EQ(at.cmd.num_joints, 4);
  EXPECT_EQ(at.cmd.thrust, (std::vector<double>{200, 201, 202, 203, 204, 205, 206, 207}));
  EXPECT_EQ(at.cmd.joint_torque, (std::vector<double>{210, 211, 212, 213}));
  EXPECT_EQ(Thrust0(s, "UVMS1", 1499999), 200);
  EXPECT_EQ(Thrust0(s, "UVMS1", 1500000), 210);
  EXPECT_THROW(s.CommandFor("UVMS7", 0, 0), std::out_of_range);
}

TEST(CsvCommandScript, TimesAreComparedInWholeMicroseconds) {
  // 0.3 and 0.7 are not representable in binary; a tick at exactly 300000 us must see them.
  const CsvCommandScript s = ParseCsv(Header() + Row("0.1", "UVMS0", 1) + Row("0.3", "UVMS0", 3) +
                                      Row("0.7", "UVMS0", 7) + Row("0", "UVMS1", 0));
  EXPECT_EQ(s.rows("UVMS0")[1].utime_us, 300000);
  EXPECT_EQ(Thrust0(s, "UVMS0", 299999), 1);
  EXPECT_EQ(Thrust0(s, "UVMS0", 300000), 3);
  EXPECT_EQ(Thrust0(s, "UVMS0", 700000), 7);
  EXPECT_EQ(Thrust0(s, "UVMS0", 3 * 100000), 3);  // t_k = k * dt as the plant computes it
}

TEST(CsvCommandScript, AcceptsBomCommentsBlankLinesSpacesAndCrlf) {
  std::string text = "\xEF\xBB\xBF# a scripted step test (UTF-8 BOM first)\n\n" + Header();
  text += "  0.0 , UVMS0 ,+1,2,3,4,5,6,7,8, 0.5,-0.5,1e-1,0 \r\n";
  text += "# UVMS1 stays idle\n";
  text += Row("0", "UVMS1", 0);
  const CsvCommandScript s = ParseCsv(text);
  const auto& r = s.rows("UVMS0").at(0);
  EXPECT_EQ(r.line, 4);
  EXPECT_EQ(r.cmd.thrust, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(r.cmd.joint_torque, (std::vector<double>{0.5, -0.5, 0.1, 0}));
}

TEST(CsvCommandScript, LoadReadsAFile) {
  const std::string path = TempPath("load.csv");
  {
    std::ofstream out(path);
    out << Header() << Row("0", "UVMS0", 5) << Row("2", "UVMS1", 6);
  }
  const CsvCommandScript s = CsvCommandScript::Load(path, kTwo);
  EXPECT_EQ(Thrust0(s, "UVMS1", 2000000), 6);
  std::remove(path.c_str());
}

TEST(CsvCommandScriptErrors, MissingFileNamesThePath) {
  const std::string path = TempPath("does_not_exist.csv");
  try {
    CsvCommandScript::Load(path, kTwo);
    FAIL() << "no error for a missing file";
  } catch (const CmdScriptError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path + ": cannot open"), std::string::npos) << m;
    EXPECT_NE(m.find("No such file"), std::string::npos) << m;
  }
}

// The header sets the counts: a script for 6-thruster vehicles with 5-joint arms.
TEST(CsvCommandScript, CountsComeFromTheHeader) {
  const bus::ActuatorCounts standard{6, 5};
  std::string text = CsvHeader(standard) + "\n0,UVMS0,1,2,3,4,5,6,0.1,0.2,0.3,0.4,0.5\n";
  text += "0,UVMS1,0,0,0,0,0,0,0,0,0,0,0\n";
  const CsvCommandScript s = ParseCsv(text);
  EXPECT_EQ(s.counts("UVMS0").thrusters, 6);
  EXPECT_EQ(s.counts("UVMS0").joints, 5);
  const actuator_cmd_t c = s.CommandFor("UVMS0", 3, 300000).cmd;
  EXPECT_EQ(c.num_thrusters, 6);
  EXPECT_EQ(c.thrust, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(c.num_joints, 5);
  EXPECT_EQ(c.joint_torque[4], 0.5);
  // A row of the heavy layout under this header is refused.
  const std::string m = CsvError(text + Row("1", "UVMS0", 1));
  EXPECT_NE(m.find("fields, expected 13"), std::string::npos) << m;
}

TEST(CsvCommandScriptErrors, HeaderMustBePresentAndExact) {
  EXPECT_NE(CsvError("").find("script.csv: no header line"), std::string::npos);
  EXPECT_NE(CsvError("# only a comment\n").find("no header line"), std::string::npos);
  // A data row in place of the header: 14 fields, but column 1 is not 't'.
  const std::string data_first = CsvError(Row("0", "UVMS0", 1));
  EXPECT_NE(data_first.find("script.csv:1: header column 1 is '0', expected 't'"),
            std::string::npos)
      << data_first;
  std::string bad = Header();
  bad.replace(bad.find("thrust_3"), 8, "thrust3");
  const std::string misnamed = CsvError("# comment\n" + bad + Row("0", "UVMS0", 1));
  EXPECT_NE(misnamed.find("script.csv:2: header column 6 is 'thrust3', expected 'thrust_3'"),
            std::string::npos)
      << misnamed;
  const std::string short_header = CsvError("t,vehicle,thrust_0\n");
  EXPECT_NE(short_header.find("script.csv:1: the header has 3 columns"), std::string::npos)
      << short_header;
  EXPECT_NE(short_header.find(CsvHeader(kCounts)), std::string::npos) << short_header;
}

TEST(CsvCommandScriptErrors, NonNumberNamesLineAndColumn) {
  std::string row = Row("0", "UVMS0", 1);
  row.replace(row.find(",3,"), 3, ",abc,");  // thrust_2
  const std::string m = CsvError(Header() + Row("0", "UVMS1", 0) + row);
  EXPECT_NE(m.find("script.csv:3: column 5 (thrust_2): 'abc' is not a number"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("thrust setpoint in N"), std::string::npos) << m;

  const std::string torque = CsvError(Header() + "0,UVMS0,1,2,3,4,5,6,7,8,9,nan,11,12\n");
  EXPECT_NE(torque.find("script.csv:2: column 12 (tau_1): 'nan' is not a number"),
            std::string::npos)
      << torque;
  EXPECT_NE(torque.find("joint torque setpoint in N m"), std::string::npos) << torque;

  const std::string time = CsvError(Header() + Row("1s", "UVMS0", 1));
  EXPECT_NE(time.find("script.csv:2: column 1 (t): '1s' is not a number"), std::string::npos)
      << time;
  const std::string negative = CsvError(Header() + Row("-0.1", "UVMS0", 1));
  EXPECT_NE(negative.find("script.csv:2: column 1 (t): -0.1 s is out of range"),
            std::string::npos)
      << negative;
  const std::string empty = CsvError(Header() + "0,UVMS0,1,2,3,4,5,6,7,8,9,10,11,\n");
  EXPECT_NE(empty.find("script.csv:2: column 14 (tau_3): '' is not a number"), std::string::npos)
      << empty;
}

TEST(CsvCommandScriptErrors, WrongColumnCount) {
  const std::string m = CsvError(Header() + "0,UVMS0,1,2,3\n");
  EXPECT_NE(m.find("script.csv:2: 5 fields, expected 14"), std::string::npos) << m;
  const std::string extra = CsvError(Header() + "0,UVMS0,1,2,3,4,5,6,7,8,9,10,11,12,13\n");
  EXPECT_NE(extra.find("script.csv:2: 15 fields, expected 14"), std::string::npos) << extra;
}

TEST(CsvCommandScriptErrors, UnknownVehicle) {
  const std::string m = CsvError(Header() + Row("0", "UVMS0", 1) + Row("0", "UVMS5", 1));
  EXPECT_NE(m.find("script.csv:3: column 2 (vehicle): 'UVMS5' is not one of the vehicles "
                   "played (UVMS0, UVMS1)"),
            std::string::npos)
      << m;
}

TEST(CsvCommandScriptErrors, VehicleWithoutRows) {
  const std::string m = CsvError(Header() + Row("0", "UVMS0", 1) + Row("1", "UVMS0", 2));
  EXPECT_NE(m.find("script.csv: no rows for vehicle UVMS1"), std::string::npos) << m;
}

TEST(CsvCommandScriptErrors, UnsortedRowsNameBothLines) {
  const std::string m = CsvError(Header() + Row("0", "UVMS1", 0) + Row("2", "UVMS0", 1) +
                                 Row("1", "UVMS1", 0) + Row("1.5", "UVMS0", 2));
  EXPECT_NE(m.find("script.csv:5: column 1 (t): t = 1.5 s for UVMS0 is not after its previous "
                   "row (script.csv:3, t = 2 s)"),
            std::string::npos)
      << m;
  const std::string duplicate = CsvError(Header() + Row("1", "UVMS0", 1) + Row("1.0", "UVMS0", 2));
  EXPECT_NE(duplicate.find("script.csv:3:"), std::string::npos) << duplicate;
  EXPECT_NE(duplicate.find("strictly increasing t"), std::string::npos) << duplicate;
}

TEST(CsvCommandScriptErrors, BadVehicleListIsAProgrammingError) {
  EXPECT_THROW(ParseCsv(Header(), {}), std::invalid_argument);
  EXPECT_THROW(ParseCsv(Header(), {"UVMS0", "UVMS0"}), std::invalid_argument);
  EXPECT_THROW(ParseCsv(Header(), {"0bad"}), std::invalid_argument);
}

// ---- LCM log -------------------------------------------------------------------------------

template <typename Msg>
void WriteEvent(lcm::LogFile* log, const std::string& channel, const Msg& msg, int64_t time) {
  std::vector<unsigned char> buf(static_cast<size_t>(msg.getEncodedSize()));
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())),
            static_cast<int>(buf.size()));
  lcm::LogEvent ev{};
  ev.timestamp = time;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(log->writeEvent(&ev), 0);
}

actuator_cmd_t Cmd(int64_t tick, double base) {
  actuator_cmd_t c = ZeroCommand(tick, tick * 100000, kCounts);
  for (int j = 0; j < kScriptThrusters; ++j) c.thrust[static_cast<size_t>(j)] = base + j;
  for (int j = 0; j < kScriptJoints; ++j) c.joint_torque[static_cast<size_t>(j)] = base + 10 + j;
  return c;
}

class LoggedCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("run.lcm");
    lcm::LogFile log(path_, "w");
    ASSERT_TRUE(log.good());
    int64_t time = 1700000000000000;
    actuator_cmd_t hello{};
    hello.tick = -1;
    WriteEvent(&log, "UVMS0_CMD", hello, time++);
    WriteEvent(&log, "UVMS1_CMD", hello, time++);
    for (int64_t k = 0; k < 5; ++k) {
      tick_t tick{};
      tick.tick = k;
      tick.utime = k * 100000;
      tick.dt = 0.1;
      WriteEvent(&log, "SIM_TICK", tick, time++);
      if (k != 2) WriteEvent(&log, "UVMS0_CMD", Cmd(k, 100 * k), time++);  // tick 2 lost
      WriteEvent(&log, "UVMS1_CMD", Cmd(k, 1000 + 100 * k), time++);
      WriteEvent(&log, "UVMS9_CMD", Cmd(k, -1), time++);  // a vehicle not played
    }
    // A re-sent command for tick 1 (after a re-published tick): the first one is kept.
    WriteEvent(&log, "UVMS1_CMD", Cmd(1, 5555), time++);
    tick_t end{};
    end.tick = 5;
    end.end = true;
    WriteEvent(&log, "SIM_TICK", end, time++);
  }
  void TearDown() override { std::remove(path_.c_str()); }

  std::string path_;
};

TEST_F(LoggedCommandsTest, ReplaysRecordedCommandsByTick) {
  const LoggedCommands s = LoggedCommands::Load(path_, kTwo, kPlayer);
  EXPECT_EQ(s.commands("UVMS0").size(), 4u);  // hello skipped, tick 2 absent
  EXPECT_EQ(s.commands("UVMS1").size(), 5u);
  for (int64_t k = 0; k < 5; ++k) {
    const ScriptedCommand c = s.CommandFor("UVMS1", k, k * 100000);
    EXPECT_FALSE(c.missing);
    EXPECT_EQ(c.cmd.tick, k);
    EXPECT_EQ(c.cmd.utime, k * 100000);
    EXPECT_EQ(c.cmd.thrust, Cmd(k, 1000 + 100 * k).thrust) << "tick " << k;
    EXPECT_EQ(c.cmd.joint_torque, Cmd(k, 1000 + 100 * k).joint_torque) << "tick " << k;
  }
  EXPECT_EQ(s.CommandFor("UVMS0", 3, 300000).cmd.thrust, Cmd(3, 300).thrust);
  EXPECT_THROW(s.CommandFor("UVMS9", 0, 0), std::out_of_range);
}

TEST_F(LoggedCommandsTest, MissingTickHoldsThePreviousCommand) {
  const LoggedCommands s = LoggedCommands::Load(path_, kTwo, kPlayer);
  const ScriptedCommand held = s.CommandFor("UVMS0", 2, 200000);
  EXPECT_TRUE(held.missing);
  EXPECT_EQ(held.cmd.tick, 2);  // echoes the tick being answered
  EXPECT_EQ(held.cmd.utime, 200000);
  EXPECT_EQ(held.cmd.thrust, Cmd(1, 100).thrust);
  // After the last recorded tick the last command holds.
  const ScriptedCommand after = s.CommandFor("UVMS1", 9, 900000);
  EXPECT_TRUE(after.missing);
  EXPECT_EQ(after.cmd.thrust, Cmd(4, 1400).thrust);
}

TEST_F(LoggedCommandsTest, VehicleNotInTheLogIsAnError) {
  try {
    LoggedCommands::Load(path_, {"UVMS0", "UVMS2"}, kPlayer);
    FAIL() << "no error for a vehicle without commands";
  } catch (const CmdScriptError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path_ + ": no UVMS2_CMD command"), std::string::npos) << m;
    EXPECT_NE(m.find("UVMS0_CMD, UVMS1_CMD, UVMS9_CMD"), std::string::npos) << m;
    EXPECT_NE(m.find("check --vehicles"), std::string::npos) << m;
  }
}

// The messages name the caller's options, not the player's (uvms_plant --commands-from).
TEST_F(LoggedCommandsTest, ErrorsNameTheCallersOptions) {
  const LogOptionNames plant = {"--commands-from", "the scenario's vehicles"};
  try {
    LoggedCommands::Load(path_, {"UVMS0", "UVMS2"}, plant);
    FAIL() << "no error for a vehicle without commands";
  } catch (const CmdScriptError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("check the scenario's vehicles"), std::string::npos) << m;
    EXPECT_EQ(m.find("--vehicles"), std::string::npos) << m;
  }
  const std::string missing = TempPath("none_plant.lcm");
  try {
    LoggedCommands::Load(missing, kTwo, plant);
    FAIL() << "no error for a missing log";
  } catch (const CmdScriptError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("(--commands-from FILE)"), std::string::npos) << m;
    EXPECT_EQ(m.find("--log"), std::string::npos) << m;
  }
}

TEST(LoggedCommandsErrors, MissingFileAndUndecodableEvent) {
  const std::string missing = TempPath("none.lcm");
  try {
    LoggedCommands::Load(missing, kTwo, kPlayer);
    FAIL() << "no error for a missing log";
  } catch (const CmdScriptError& e) {
    EXPECT_NE(std::string(e.what()).find(missing + ": no such file"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("(--log FILE)"), std::string::npos) << e.what();
  }

  const std::string path = TempPath("garbage.lcm");
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    tick_t tick{};  // a tick_t on a _CMD channel: wrong fingerprint
    WriteEvent(&log, "UVMS0_CMD", tick, 1);
  }
  try {
    LoggedCommands::Load(path, {"UVMS0"}, kPlayer);
    FAIL() << "no error for an undecodable event";
  } catch (const CmdScriptError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path + ": event 0 on UVMS0_CMD"), std::string::npos) << m;
    EXPECT_NE(m.find("does not decode as uvms.actuator_cmd_t"), std::string::npos) << m;
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace uvms::tools
