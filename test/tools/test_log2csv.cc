// The real uvms_log2csv binary on small logs written here with lcm::LogFile (no network):
// one CSV per known channel with headers from the field names (arrays flattened, 2-D arrays
// name_i_j), values that round-trip to 1e-15, CSV-quoted strings, unknown channels skipped
// with a note, a missing log (exit 2, path named), a truncated last event (exit 2, the rest
// written); variable-length arrays: the header from the largest sizes of the channel (two
// passes), empty cells where a message has fewer elements (a controller's hello <V>_CMD with
// empty arrays before the full commands, torque mode without joint references, a vehicle that
// appears), exit 0; a message that does not decode is reported (exit 2, channel and event named).
// --follow: the same files, byte for byte, from a log that grows while it is converted (cut
// anywhere, channels that widen), 'stop' leaves nothing, a cut last event is reported as
// without --follow.
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/event_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/truth_t.hpp"
#include "uvms/wrench_t.hpp"

#ifndef UVMS_LOG2CSV_PATH
#error "UVMS_LOG2CSV_PATH (the uvms_log2csv binary) must be defined by CMake"
#endif

namespace uvms::tools {
namespace {

namespace fs = std::filesystem;

// $UVMS_LOG2CSV overrides the binary built with the tests.
std::string BinaryPath() {
  const char* env = std::getenv("UVMS_LOG2CSV");
  return env != nullptr && *env != '\0' ? env : UVMS_LOG2CSV_PATH;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// A fresh scratch directory per test, removed at its end unless the test failed.
std::string ScratchDir(const std::string& tag) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("uvms_log2csv_" + std::to_string(::getpid()) + "_" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

struct RunResult {
  int code = -1;
  std::string out;
  std::string err;
};

std::string Quote(const std::string& s) { return "'" + s + "'"; }

RunResult RunTool(const std::string& log, const std::string& outdir, const std::string& scratch,
                  const std::string& extra = "") {
  const std::string o = scratch + "/tool.stdout", e = scratch + "/tool.stderr";
  const std::string cmd = Quote(BinaryPath()) + " " + Quote(log) + " " + Quote(outdir) + extra +
                          " >" + Quote(o) + " 2>" + Quote(e);
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(o);
  r.err = ReadFile(e);
  return r;
}

// RFC 4180 reader: rows of cells; quoted cells may hold commas, quotes ("") and newlines.
struct Cell {
  std::string text;
  bool quoted = false;
};
using Table = std::vector<std::vector<Cell>>;

Table ParseCsv(const std::string& s) {
  Table rows;
  std::vector<Cell> row;
  Cell cell;
  size_t i = 0;
  bool at_cell_start = true;
  while (i < s.size()) {
    const char c = s[i];
    if (at_cell_start && c == '"') {
      cell.quoted = true;
      ++i;
      while (i < s.size()) {
        if (s[i] == '"') {
          if (i + 1 < s.size() && s[i + 1] == '"') {
            cell.text += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        cell.text += s[i++];
      }
      at_cell_start = false;
      continue;
    }
    if (c == ',') {
      row.push_back(cell);
      cell = Cell();
      at_cell_start = true;
    } else if (c == '\n') {
      row.push_back(cell);
      rows.push_back(row);
      row.clear();
      cell = Cell();
      at_cell_start = true;
    } else {
      cell.text += c;
      at_cell_start = false;
    }
    ++i;
  }
  if (!at_cell_start || !row.empty()) {
    row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

// A CSV file as a header and rows of cells by column name.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, Cell>> rows;
};

Csv LoadCsv(const std::string& path) {
  Csv csv;
  const Table t = ParseCsv(ReadFile(path));
  if (t.empty()) return csv;
  for (const auto& c : t[0]) csv.header.push_back(c.text);
  for (size_t r = 1; r < t.size(); ++r) {
    EXPECT_EQ(t[r].size(), csv.header.size()) << path << " row " << r;
    std::map<std::string, Cell> m;
    for (size_t k = 0; k < t[r].size() && k < csv.header.size(); ++k) m[csv.header[k]] = t[r][k];
    csv.rows.push_back(m);
  }
  return csv;
}

double Num(const std::map<std::string, Cell>& row, const std::string& col) {
  const auto it = row.find(col);
  if (it == row.end()) {
    ADD_FAILURE() << "no column '" << col << "'";
    return NAN;
  }
  EXPECT_FALSE(it->second.quoted) << col << " is a number, must not be quoted";
  char* end = nullptr;
  const double v = std::strtod(it->second.text.c_str(), &end);
  EXPECT_EQ(*end, '\0') << col << " = '" << it->second.text << "' is not a number";
  return v;
}

std::string Str(const std::map<std::string, Cell>& row, const std::string& col) {
  const auto it = row.find(col);
  if (it == row.end()) {
    ADD_FAILURE() << "no column '" << col << "'";
    return "";
  }
  EXPECT_TRUE(it->second.quoted) << col << " is a string, must be quoted";
  return it->second.text;
}

void ExpectClose(double actual, double expected, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), 1e-15 * std::abs(expected))
      << what << ": " << actual << " vs " << expected;
}

template <typename T>
void Write(lcm::LogFile* log, const std::string& channel, const T& msg, int64_t eventnum) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  lcm::LogEvent ev;
  ev.eventnum = eventnum;
  ev.timestamp = 1700000000000000 + eventnum;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(log->writeEvent(&ev), 0);
}

void WriteRaw(lcm::LogFile* log, const std::string& channel, std::vector<uint8_t> bytes,
              int64_t eventnum) {
  lcm::LogEvent ev;
  ev.eventnum = eventnum;
  ev.timestamp = 1700000000000000 + eventnum;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(bytes.size());
  ev.data = bytes.data();
  ASSERT_EQ(log->writeEvent(&ev), 0);
}

uvms::tick_t Tick(int64_t k) {
  uvms::tick_t t{};
  t.utime = k * 100000;
  t.tick = k;
  t.dt = 0.1;
  t.end = k == 2 ? 1 : 0;
  t.attempt = static_cast<int32_t>(k % 2);
  t.lockstep = 1;
  return t;
}

// Values that need all 17 digits (1/3, pi * 1e5, ...) so that a short format would fail.
double V(int k, int i, int j) {
  return (1.0 / 3.0 + k) * std::pow(10.0, i - 2) * M_PI + 0.1 * j - 7e-13;
}

uvms::truth_t Truth(int k, int n) {
  uvms::truth_t m{};
  m.utime = 33333 * k;
  m.tick = k;
  m.has_object = 1;
  for (int i = 0; i < 3; ++i) {
    m.object_position[i] = V(k, i, 0);
    m.object_rpy[i] = V(k, i, 1) * 1e-3;
    m.object_velocity[i] = -V(k, i, 2);
    m.object_angular_velocity[i] = 1e-300 * (i + 1);
    m.current_velocity[i] = 0.3 * std::sin(0.1 * k + i);
  }
  m.num_vehicles = n;
  m.num_joints = 4;
  m.num_thrusters = 8;
  for (int v = 0; v < n; ++v) {
    m.vehicle_name.push_back("UVMS" + std::to_string(v));
    m.vehicle_position.push_back({V(k, v, 3), V(k, v, 4), 10.0 + V(k, v, 5)});
    m.vehicle_rpy.push_back({0.01 * v, -0.02 * v, 1.5 + v});
    m.vehicle_velocity.push_back({0.1, 0.2, 0.3});
    m.joint_position.push_back({0.0, 2.5, 1.5, -0.1 * v});
    std::vector<double> thrust;
    for (int j = 0; j < 8; ++j) thrust.push_back(-40.0 + 11.1 * j + v);
    m.thrust.push_back(thrust);
    m.vehicle_clearance.push_back(1.25 + v);
  }
  m.min_clearance = 0.5;
  m.object_clearance = 2.0 / 3.0;
  m.collision_count = k;
  m.max_grasp_error = 1.2345678901234567e-4;
  m.rejected_cmd_count = 0;
  return m;
}

uvms::event_t Event(int64_t utime, const std::string& text) {
  uvms::event_t e{};
  e.utime = utime;
  e.severity = uvms::event_t::SEVERITY_WARNING;
  e.source = "uvms_plant";
  e.code = "CMD_REJECTED";
  e.vehicle = "UVMS1";
  e.text = text;
  return e;
}

TEST(Log2Csv, ConvertsEveryUvmsChannelAndSkipsUnknownOnes) {
  const std::string dir = ScratchDir("convert");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv";
  const std::string tricky = "thrust 3 of \"UVMS1\" is NaN, command rejected";
  const std::string multiline = "line one\nline two, with \"quotes\"";
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    int64_t n = 0;
    Write(&log, "SIM_TICK", Tick(0), n++);
    Write(&log, "SIM_TRUTH", Truth(0, 2), n++);
    WriteRaw(&log, "SOMEONE_ELSES", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, n++);  // unknown fingerprint
    Write(&log, "SIM_EVENT", Event(50000, tricky), n++);
    Write(&log, "SIM_TICK", Tick(1), n++);
    Write(&log, "SIM_TRUTH", Truth(1, 2), n++);
    Write(&log, "SIM_EVENT", Event(150000, multiline), n++);
    WriteRaw(&log, "SOMEONE_ELSES", {9, 9, 9, 9, 9, 9, 9, 9}, n++);
    WriteRaw(&log, "TINY", {1, 2}, n++);  // shorter than a fingerprint
    Write(&log, "SIM_TICK", Tick(2), n++);
  }
  const RunResult r = RunTool(log_path, out, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("SOMEONE_ELSES"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("TINY"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out + "/SOMEONE_ELSES.csv"));
  EXPECT_FALSE(fs::exists(out + "/TINY.csv"));

  // SIM_TICK: header from the fields, booleans as 0/1.
  const Csv tick = LoadCsv(out + "/SIM_TICK.csv");
  EXPECT_EQ(tick.header,
            (std::vector<std::string>{"utime", "tick", "dt", "end", "attempt", "lockstep",
                                      "nav_utime", "ft_utime", "joints_utime", "imu_utime",
                                      "dvl_utime", "depth_utime", "ahrs_utime", "usbl_utime",
                                      "modem_utime"}));
  ASSERT_EQ(tick.rows.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& row = tick.rows[static_cast<size_t>(k)];
    EXPECT_EQ(Num(row, "utime"), k * 100000.0);
    EXPECT_EQ(Num(row, "tick"), k);
    EXPECT_EQ(Num(row, "dt"), 0.1);
    EXPECT_EQ(Num(row, "end"), k == 2 ? 1 : 0);
    EXPECT_EQ(Num(row, "attempt"), k % 2);
    EXPECT_EQ(row.at("lockstep").text, "1");
  }

  // SIM_TRUTH: arrays flattened, 2-D arrays name_i_j, values to 1e-15 relative.
  const Csv truth = LoadCsv(out + "/SIM_TRUTH.csv");
  ASSERT_EQ(truth.rows.size(), 2u);
  const std::vector<std::string> expected_first = {
      "utime", "tick", "has_object", "object_position_0", "object_position_1", "object_position_2",
      "object_rpy_0"};
  ASSERT_GE(truth.header.size(), expected_first.size());
  EXPECT_EQ(std::vector<std::string>(truth.header.begin(), truth.header.begin() + 7),
            expected_first);
  const int n = 2;
  // scalars and fixed arrays, names, 3 x [n][3], [n][4], num_thrusters, [n][8], current (3),
  // min_clearance, [n] clearances, the last 4 scalars
  const size_t columns = 3 + 12 + 2 + n + 9 * n + 4 * n + 1 + 8 * n + 3 + 1 + n + 4;
  EXPECT_EQ(truth.header.size(), columns);
  for (const char* col : {"vehicle_name_0", "vehicle_name_1", "vehicle_position_1_2",
                          "vehicle_rpy_0_0", "joint_position_1_3", "thrust_1_7",
                          "vehicle_clearance_1", "current_velocity_2", "rejected_cmd_count"}) {
    EXPECT_NE(std::find(truth.header.begin(), truth.header.end(), col), truth.header.end()) << col;
  }
  EXPECT_EQ(std::find(truth.header.begin(), truth.header.end(), "vehicle_position_2_0"),
            truth.header.end());
  for (int k = 0; k < 2; ++k) {
    const auto& row = truth.rows[static_cast<size_t>(k)];
    const uvms::truth_t m = Truth(k, n);
    EXPECT_EQ(Num(row, "utime"), static_cast<double>(m.utime));
    for (int i = 0; i < 3; ++i) {
      const std::string s = std::to_string(i);
      ExpectClose(Num(row, "object_position_" + s), m.object_position[i], "object_position_" + s);
      ExpectClose(Num(row, "object_rpy_" + s), m.object_rpy[i], "object_rpy_" + s);
      ExpectClose(Num(row, "object_velocity_" + s), m.object_velocity[i], "object_velocity_" + s);
      ExpectClose(Num(row, "object_angular_velocity_" + s), m.object_angular_velocity[i],
                  "object_angular_velocity_" + s);
    }
    for (int v = 0; v < n; ++v) {
      const std::string sv = std::to_string(v);
      const auto vu = static_cast<size_t>(v);
      EXPECT_EQ(Str(row, "vehicle_name_" + sv), "UVMS" + sv);
      for (int j = 0; j < 3; ++j) {
        const std::string c = "vehicle_position_" + sv + "_" + std::to_string(j);
        ExpectClose(Num(row, c), m.vehicle_position[vu][static_cast<size_t>(j)], c);
      }
      for (int j = 0; j < 8; ++j) {
        const std::string c = "thrust_" + sv + "_" + std::to_string(j);
        ExpectClose(Num(row, c), m.thrust[static_cast<size_t>(v)][static_cast<size_t>(j)], c);
      }
      ExpectClose(Num(row, "joint_position_" + sv + "_3"), m.joint_position[vu][3],
                  "joint_position_" + sv + "_3");
      ExpectClose(Num(row, "vehicle_clearance_" + sv), m.vehicle_clearance[static_cast<size_t>(v)],
                  "vehicle_clearance_" + sv);
    }
    ExpectClose(Num(row, "object_clearance"), m.object_clearance, "object_clearance");
    ExpectClose(Num(row, "max_grasp_error"), m.max_grasp_error, "max_grasp_error");
    EXPECT_EQ(Num(row, "collision_count"), k);
  }

  // SIM_EVENT: strings quoted; a comma, quotes and a newline survive.
  const Csv ev = LoadCsv(out + "/SIM_EVENT.csv");
  EXPECT_EQ(ev.header, (std::vector<std::string>{"utime", "severity", "source", "code", "vehicle",
                                                 "text"}));
  ASSERT_EQ(ev.rows.size(), 2u);
  EXPECT_EQ(Str(ev.rows[0], "text"), tricky);
  EXPECT_EQ(Str(ev.rows[1], "text"), multiline);
  EXPECT_EQ(Str(ev.rows[0], "code"), "CMD_REJECTED");
  EXPECT_EQ(Num(ev.rows[0], "severity"), 1);  // int8_t as a number, not a character
  EXPECT_EQ(Num(ev.rows[1], "utime"), 150000);
  // The raw text doubles the quotes.
  EXPECT_NE(ReadFile(out + "/SIM_EVENT.csv")
                .find("\"thrust 3 of \"\"UVMS1\"\" is NaN, command rejected\""),
            std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, MissingLogExits2NamingThePath) {
  const std::string dir = ScratchDir("missing");
  const std::string log_path = dir + "/no_such_run.lcm";
  const RunResult r = RunTool(log_path, dir + "/csv", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(log_path), std::string::npos) << r.err;
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, WrongArgumentCountExits2WithUsage) {
  const std::string dir = ScratchDir("usage");
  const std::string cmd =
      Quote(BinaryPath()) + " only_one_argument >/dev/null 2>" + Quote(dir + "/err");
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(ReadFile(dir + "/err").find("usage"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, TruncatedLastEventExits2AndTheRestIsWritten) {
  const std::string dir = ScratchDir("truncated");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv";
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    for (int k = 0; k < 5; ++k) Write(&log, "SIM_TICK", Tick(k), k);
  }
  fs::resize_file(log_path, fs::file_size(log_path) - 7);  // cut into the last event
  const RunResult r = RunTool(log_path, out, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("after 4 whole event(s)"), std::string::npos) << r.err;
  const Csv tick = LoadCsv(out + "/SIM_TICK.csv");
  ASSERT_EQ(tick.rows.size(), 4u);
  EXPECT_EQ(Num(tick.rows[3], "tick"), 3);
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

// A cell the message does not have: empty and unquoted (an empty string would be "").
void ExpectEmpty(const std::map<std::string, Cell>& row, const std::string& col) {
  const auto it = row.find(col);
  if (it == row.end()) {
    ADD_FAILURE() << "no column '" << col << "'";
    return;
  }
  EXPECT_EQ(it->second.text, "") << col;
  EXPECT_FALSE(it->second.quoted) << col << " must be an empty cell, not a quoted empty string";
}

std::vector<std::string> Names(const std::string& base, int n) {
  std::vector<std::string> v;
  for (int i = 0; i < n; ++i) v.push_back(base + "_" + std::to_string(i));
  return v;
}

// What LockstepClient::SendHello publishes: tick = -1, every array empty.
uvms::actuator_cmd_t Hello() {
  uvms::actuator_cmd_t c{};
  c.tick = -1;
  return c;
}

// A command of tick k: 8 thrusters, 4 joint torques, and 4 joint references (servo mode) or
// none (torque mode).
uvms::actuator_cmd_t Command(int64_t k, bool servo) {
  uvms::actuator_cmd_t c{};
  c.utime = 100000 * k;
  c.tick = k;
  c.num_thrusters = 8;
  for (int j = 0; j < 8; ++j) c.thrust.push_back(V(static_cast<int>(k), j, 0) - 10.0);
  c.num_joints = 4;
  for (int j = 0; j < 4; ++j) c.joint_torque.push_back(-V(static_cast<int>(k), j, 1) * 1e-2);
  c.num_joint_refs = servo ? 4 : 0;
  for (int j = 0; servo && j < 4; ++j) c.joint_position.push_back(0.25 * j - 1.0 / 3.0 + k);
  return c;
}

TEST(Log2Csv, HelloWithEmptyArraysThenFullCommandsGivesTheFullHeaderAndEmptyCells) {
  const std::string dir = ScratchDir("hello");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv";
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    int64_t n = 0;
    Write(&log, "UVMS1_CMD", Hello(), n++);  // the first message of the channel
    Write(&log, "SIM_TICK", Tick(0), n++);
    Write(&log, "UVMS1_CMD", Hello(), n++);  // hellos repeat until the first tick arrives
    Write(&log, "UVMS1_CMD", Command(0, true), n++);
    Write(&log, "SIM_TICK", Tick(1), n++);
    Write(&log, "UVMS1_CMD", Command(1, true), n++);
    Write(&log, "UVMS1_CMD", Command(2, false), n++);  // torque mode: no joint references
    Write(&log, "UVMS2_CMD", Command(0, false), n++);  // torque mode only: joint_position absent
  }
  const RunResult r = RunTool(log_path, out, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;

  std::vector<std::string> header = {"utime", "tick", "num_thrusters"};
  for (const auto& c : Names("thrust", 8)) header.push_back(c);
  header.push_back("num_joints");
  for (const auto& c : Names("joint_torque", 4)) header.push_back(c);
  header.push_back("num_joint_refs");
  const std::vector<std::string> header_torque_only = header;
  for (const auto& c : Names("joint_position", 4)) header.push_back(c);

  const Csv cmd = LoadCsv(out + "/UVMS1_CMD.csv");
  EXPECT_EQ(cmd.header, header);
  ASSERT_EQ(cmd.rows.size(), 5u);  // every message: the 2 hellos and the 3 commands
  for (size_t h = 0; h < 2; ++h) {
    const auto& row = cmd.rows[h];
    EXPECT_EQ(Num(row, "tick"), -1);
    EXPECT_EQ(Num(row, "num_thrusters"), 0);
    EXPECT_EQ(Num(row, "num_joints"), 0);
    EXPECT_EQ(Num(row, "num_joint_refs"), 0);
    for (const auto& c : Names("thrust", 8)) ExpectEmpty(row, c);
    for (const auto& c : Names("joint_torque", 4)) ExpectEmpty(row, c);
    for (const auto& c : Names("joint_position", 4)) ExpectEmpty(row, c);
  }
  // The raw hello line: the size fields 0, nothing between the commas of the array cells.
  const std::string text = ReadFile(out + "/UVMS1_CMD.csv");
  EXPECT_NE(text.find("\n0,-1,0,,,,,,,,,0,,,,,0,,,,\n"), std::string::npos) << text;
  for (int k = 0; k < 3; ++k) {
    const auto& row = cmd.rows[static_cast<size_t>(2 + k)];
    const bool servo = k < 2;
    const uvms::actuator_cmd_t m = Command(k, servo);
    EXPECT_EQ(Num(row, "tick"), k);
    EXPECT_EQ(Num(row, "utime"), static_cast<double>(m.utime));
    for (int j = 0; j < 8; ++j) {
      const std::string c = "thrust_" + std::to_string(j);
      ExpectClose(Num(row, c), m.thrust[static_cast<size_t>(j)], c);
    }
    for (int j = 0; j < 4; ++j) {
      const std::string c = "joint_torque_" + std::to_string(j);
      ExpectClose(Num(row, c), m.joint_torque[static_cast<size_t>(j)], c);
    }
    EXPECT_EQ(Num(row, "num_joint_refs"), servo ? 4 : 0);
    for (int j = 0; j < 4; ++j) {
      const std::string c = "joint_position_" + std::to_string(j);
      if (servo) {
        ExpectClose(Num(row, c), m.joint_position[static_cast<size_t>(j)], c);
      } else {
        ExpectEmpty(row, c);
      }
    }
  }
  // A channel whose sizes never exceed 0 has no columns for that array.
  const Csv cmd2 = LoadCsv(out + "/UVMS2_CMD.csv");
  EXPECT_EQ(cmd2.header, header_torque_only);
  ASSERT_EQ(cmd2.rows.size(), 1u);
  ExpectClose(Num(cmd2.rows[0], "thrust_7"), Command(0, false).thrust[7], "UVMS2 thrust_7");
  // The summary on stdout says which rows have empty cells.
  EXPECT_NE(r.out.find("UVMS1_CMD: uvms.actuator_cmd_t, 5 row(s) (3 with empty cells"),
            std::string::npos)
      << r.out;
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, ArraySizeChangeWidensTheHeaderAndLeavesCellsEmpty) {
  const std::string dir = ScratchDir("resize");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv";
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    Write(&log, "SIM_TRUTH", Truth(0, 2), 0);
    Write(&log, "SIM_TICK", Tick(0), 1);
    Write(&log, "SIM_TRUTH", Truth(1, 3), 2);  // a third vehicle appears
    Write(&log, "SIM_TRUTH", Truth(2, 2), 3);
  }
  const RunResult r = RunTool(log_path, out, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  const Csv truth = LoadCsv(out + "/SIM_TRUTH.csv");
  const int n = 3;  // the largest num_vehicles
  EXPECT_EQ(truth.header.size(), 3 + 12 + 2 + n + 9 * n + 4 * n + 1 + 8 * n + 3 + 1 + n + 4);
  ASSERT_EQ(truth.rows.size(), 3u);  // every message
  for (int k = 0; k < 3; ++k) {
    const auto& row = truth.rows[static_cast<size_t>(k)];
    const int vehicles = k == 1 ? 3 : 2;
    const uvms::truth_t m = Truth(k, vehicles);
    EXPECT_EQ(Num(row, "tick"), k);
    EXPECT_EQ(Num(row, "num_vehicles"), vehicles);
    for (int v = 0; v < n; ++v) {
      const std::string sv = std::to_string(v);
      if (v < vehicles) {
        EXPECT_EQ(Str(row, "vehicle_name_" + sv), "UVMS" + sv);
        ExpectClose(Num(row, "thrust_" + sv + "_7"), m.thrust[static_cast<size_t>(v)][7],
                    "thrust_" + sv + "_7");
        ExpectClose(Num(row, "vehicle_clearance_" + sv),
                    m.vehicle_clearance[static_cast<size_t>(v)], "vehicle_clearance_" + sv);
      } else {
        ExpectEmpty(row, "vehicle_name_" + sv);  // a string cell too: empty, not ""
        ExpectEmpty(row, "vehicle_position_" + sv + "_2");
        ExpectEmpty(row, "joint_position_" + sv + "_3");
        ExpectEmpty(row, "thrust_" + sv + "_7");
        ExpectEmpty(row, "vehicle_clearance_" + sv);
      }
    }
    ExpectClose(Num(row, "max_grasp_error"), m.max_grasp_error, "max_grasp_error");  // after
  }
  EXPECT_EQ(LoadCsv(out + "/SIM_TICK.csv").rows.size(), 1u);
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

std::vector<uint8_t> Encode(const uvms::actuator_cmd_t& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

TEST(Log2Csv, MessagesThatDoNotDecodeAreReportedAndTheRestWritten) {
  const std::string dir = ScratchDir("undecodable");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv";
  std::vector<uint8_t> cut = Encode(Command(0, true));
  cut.resize(cut.size() - 5);  // the right fingerprint, but the arrays end early
  std::vector<uint8_t> negative = Encode(Hello());
  for (size_t i = 24; i < 28; ++i) negative[i] = 0xff;  // num_thrusters = -1 (after hash, 2 x int64)
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    WriteRaw(&log, "UVMS1_CMD", cut, 0);       // the channel's first message
    Write(&log, "UVMS1_CMD", Hello(), 1);
    WriteRaw(&log, "UVMS1_CMD", negative, 2);  // must not crash the tool
    Write(&log, "UVMS1_CMD", Command(1, true), 3);
    Write(&log, "UVMS1_CMD", Tick(4), 4);      // another type on the channel
    WriteRaw(&log, "UVMS1_CMD", cut, 5);
  }
  const RunResult r = RunTool(log_path, out, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  for (const char* event : {"event #0", "event #2", "event #4", "event #5"}) {
    EXPECT_NE(r.err.find("channel 'UVMS1_CMD', " + std::string(event)), std::string::npos)
        << event << "\n" << r.err;
  }
  EXPECT_NE(r.err.find("does not decode"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("event #1"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("event #3"), std::string::npos) << r.err;
  const Csv cmd = LoadCsv(out + "/UVMS1_CMD.csv");
  EXPECT_EQ(cmd.header.size(), 3u + 8 + 1 + 4 + 1 + 4);
  ASSERT_EQ(cmd.rows.size(), 2u);  // events 1 and 3
  EXPECT_EQ(Num(cmd.rows[0], "tick"), -1);
  ExpectEmpty(cmd.rows[0], "thrust_0");
  EXPECT_EQ(Num(cmd.rows[1], "tick"), 1);
  ExpectClose(Num(cmd.rows[1], "joint_position_3"), Command(1, true).joint_position[3],
              "joint_position_3");
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, EveryWrenchFieldIsAColumn) {
  const std::string dir = ScratchDir("wrench");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv";
  uvms::wrench_t w{};
  w.utime = 7;
  for (int i = 0; i < 3; ++i) {
    w.force[i] = -1.0 / (i + 3);
    w.torque[i] = 1e-17 * (i + 1);
  }
  {
    lcm::LogFile log(log_path, "w");
    Write(&log, "UVMS2_FT", w, 0);
  }
  const RunResult r = RunTool(log_path, out, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv ft = LoadCsv(out + "/UVMS2_FT.csv");
  EXPECT_EQ(ft.header, (std::vector<std::string>{"utime", "force_0", "force_1", "force_2",
                                                 "torque_0", "torque_1", "torque_2"}));
  ASSERT_EQ(ft.rows.size(), 1u);
  for (int i = 0; i < 3; ++i) {
    ExpectClose(Num(ft.rows[0], "force_" + std::to_string(i)), w.force[i], "force");
    ExpectClose(Num(ft.rows[0], "torque_" + std::to_string(i)), w.torque[i], "torque");
  }
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

// --npy DIR: every plain CSV's cells once more as a column-major float64 .npy (the very numbers
// of the CSV's text) and a .json with the columns, the string cells and the CSV's size; a CSV
// that is not plain (here: a string with a newline) gets none.
// A log of 3 ticks with their SIM_TRUTH (2 vehicles), and with `event` one SIM_EVENT whose text
// spans two lines (a CSV that is not the plain case).
void WriteTicksAndTruth(const std::string& log_path, bool event) {
  lcm::LogFile log(log_path, "w");
  ASSERT_TRUE(log.good());
  int64_t n = 0;
  for (int k = 0; k < 3; ++k) {
    Write(&log, "SIM_TICK", Tick(k), n++);
    Write(&log, "SIM_TRUTH", Truth(k, 2), n++);
  }
  if (event) Write(&log, "SIM_EVENT", Event(50000, "two\nlines"), n++);
}

TEST(Log2Csv, NpyHoldsTheNumbersOfEveryPlainCsv) {
  const std::string dir = ScratchDir("npy");
  const std::string log_path = dir + "/run.lcm", out = dir + "/csv", npy = out + "/.npy";
  WriteTicksAndTruth(log_path, true);
  const RunResult r = RunTool(log_path, out, dir, " --npy " + Quote(npy));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const std::string ch : {"SIM_TRUTH", "SIM_TICK"}) {
    const Table t = ParseCsv(ReadFile(out + "/" + ch + ".csv"));
    ASSERT_EQ(t.size(), 4u) << ch;
    const size_t rows = 3, cols = t[0].size();
    const std::string bin = ReadFile(npy + "/" + ch + ".csv.npy");
    ASSERT_GT(bin.size(), 10u) << ch;
    EXPECT_EQ(bin.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
    const size_t header = 10 + (static_cast<unsigned char>(bin[8]) |
                                (static_cast<unsigned char>(bin[9]) << 8));
    EXPECT_EQ(header % 64, 0u);
    EXPECT_NE(bin.find("'fortran_order': True, 'shape': (3, " + std::to_string(cols) + ")"),
              std::string::npos) << bin.substr(0, header);
    ASSERT_EQ(bin.size(), header + rows * cols * sizeof(double)) << ch;
    const std::string json = ReadFile(npy + "/" + ch + ".csv.json");
    EXPECT_NE(json.find("\"csv_size\": " + std::to_string(fs::file_size(out + "/" + ch + ".csv"))),
              std::string::npos) << json;
    for (size_t c = 0; c < cols; ++c) {
      EXPECT_NE(json.find("\"" + t[0][c].text + "\""), std::string::npos) << t[0][c].text;
      for (size_t row = 0; row < rows; ++row) {
        double v = 0.0;
        std::memcpy(&v, bin.data() + header + (c * rows + row) * sizeof(double), sizeof v);
        const Cell& cell = t[row + 1][c];
        if (cell.quoted) {
          EXPECT_TRUE(std::isnan(v)) << ch << " " << t[0][c].text;
          EXPECT_NE(json.find("\"" + cell.text + "\""), std::string::npos) << cell.text;
        } else {
          const double want = std::strtod(cell.text.c_str(), nullptr);
          EXPECT_TRUE(std::memcmp(&v, &want, sizeof v) == 0 || (std::isnan(v) && std::isnan(want)))
              << ch << " " << t[0][c].text << " row " << row << ": " << v << " vs " << cell.text;
        }
      }
    }
  }
  EXPECT_TRUE(fs::exists(out + "/SIM_EVENT.csv"));
  EXPECT_FALSE(fs::exists(npy + "/SIM_EVENT.csv.npy"));
  EXPECT_FALSE(fs::exists(npy + "/SIM_EVENT.csv.json"));
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

// --npy holds the numbers until the end: past --npy-budget a channel gets no copy (the CSVs are
// the same; the Python tools read the CSV of such a channel).
TEST(Log2Csv, NpyBudgetLeavesOutTheCopiesThatWouldPassIt) {
  const std::string dir = ScratchDir("npy_budget");
  const std::string log_path = dir + "/run.lcm", npy = dir + "/b/.npy";
  WriteTicksAndTruth(log_path, false);
  const RunResult a = RunTool(log_path, dir + "/a", dir);
  const size_t truth_row = ParseCsv(ReadFile(dir + "/a/SIM_TRUTH.csv"))[0].size();
  // A budget below one SIM_TRUTH row: no copy of it; a generous one: both copies.
  const RunResult b = RunTool(log_path, dir + "/b", dir, " --npy " + Quote(npy) + " --npy-budget " +
                                                          std::to_string(truth_row - 1));
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  for (const std::string ch : {"SIM_TRUTH", "SIM_TICK"}) {
    EXPECT_EQ(ReadFile(dir + "/a/" + ch + ".csv"), ReadFile(dir + "/b/" + ch + ".csv")) << ch;
  }
  EXPECT_FALSE(fs::exists(npy + "/SIM_TRUTH.csv.npy"));
  const RunResult c = RunTool(log_path, dir + "/c", dir, " --npy " + Quote(dir + "/c/.npy") + " --npy-budget 1000000");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_TRUE(fs::exists(dir + "/c/.npy/SIM_TRUTH.csv.npy"));
  EXPECT_TRUE(fs::exists(dir + "/c/.npy/SIM_TICK.csv.npy"));
  const RunResult bad = RunTool(log_path, dir + "/d", dir, " --npy " + Quote(dir + "/d/.npy") + " --npy-budget -3");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--npy-budget expects"), std::string::npos) << bad.err;
  if (!HasFailure()) fs::remove_all(dir);
}


// --follow: a log fed to the file in pieces while the tool converts it.
// A log with what makes one pass differ from two: UVMS1_CMD's hello (empty arrays) before its
// commands, a third vehicle in SIM_TRUTH late in the log, an event with a newline.
void WriteGrowingTeamLog(const std::string& log_path) {
  lcm::LogFile log(log_path, "w");
  ASSERT_TRUE(log.good());
  int64_t n = 0;
  Write(&log, "UVMS1_CMD", Hello(), n++);
  for (int k = 0; k < 40; ++k) {
    Write(&log, "SIM_TICK", Tick(k), n++);
    Write(&log, "SIM_TRUTH", Truth(k, k == 31 ? 3 : 2), n++);
    Write(&log, "UVMS1_CMD", Command(k, k % 2 == 0), n++);
  }
  Write(&log, "SIM_EVENT", Event(50000, "two\nlines"), n++);
}

struct Follower {
  pid_t pid = -1;
  int fifo = -1;
};

// Starts `uvms_log2csv LOG OUT --npy OUT/.npy --follow FIFO` (stdout, stderr in scratch).
Follower StartFollowing(const std::string& log, const std::string& out, const std::string& scratch) {
  Follower f;
  const std::string fifo = scratch + "/go";
  EXPECT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  f.fifo = ::open(fifo.c_str(), O_RDWR | O_CLOEXEC);  // read-write: neither side blocks
  EXPECT_GE(f.fifo, 0) << std::strerror(errno);
  const std::string bin = BinaryPath(), npy = out + "/.npy";
  std::vector<std::string> args = {bin, log, out, "--npy", npy, "--follow", fifo, "--progress", "none"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, (scratch + "/tool.stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (scratch + "/tool.stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  EXPECT_EQ(posix_spawn(&f.pid, bin.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return f;
}

// Appends bytes [from, to) of `src` to `dst` in pieces of 1 to ~3000 bytes (cutting headers,
// channel names and data), pausing now and then so that the tool finds the file ending inside
// an event.
void Feed(const std::string& src, const std::string& dst, size_t from, size_t to) {
  std::ofstream out(dst, std::ios::binary | std::ios::app);
  size_t at = from, piece = 0;
  while (at < to) {
    const size_t n = std::min(to - at, size_t{1} + (piece * 7919) % 3001);
    out.write(src.data() + at, static_cast<std::streamsize>(n));
    out.flush();
    at += n;
    if (++piece % 5 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
}

int Finish(Follower* f, const std::string& word) {
  const std::string line = word + "\n";
  EXPECT_EQ(::write(f->fifo, line.data(), line.size()), static_cast<ssize_t>(line.size()));
  int status = 0;
  EXPECT_EQ(::waitpid(f->pid, &status, 0), f->pid);
  ::close(f->fifo);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Every file of `ref` (a directory tree) in `got` with the same bytes; the .npy's .json files
// without their "csv_mtime_ns" (the CSVs were written at other times).
void ExpectSameTree(const std::string& ref, const std::string& got, size_t expected_files) {
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(ref)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), ref).string();
    ++files;
    ASSERT_TRUE(fs::exists(fs::path(got) / rel)) << rel;
    std::string a = ReadFile(e.path().string()), b = ReadFile((fs::path(got) / rel).string());
    if (e.path().extension() == ".json") {
      for (std::string* s : {&a, &b}) {
        const size_t k = s->find("\"csv_mtime_ns\": ");
        ASSERT_NE(k, std::string::npos) << rel;
        s->erase(k, s->find(',', k) - k);
      }
    }
    EXPECT_TRUE(a == b) << rel << " differs";
  }
  size_t others = 0;
  for (const auto& e : fs::recursive_directory_iterator(got)) others += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(others, files) << "files that only --follow wrote";
  EXPECT_EQ(files, expected_files);
}

TEST(Log2Csv, FollowWritesTheFilesOfTheTwoPassesFromAGrowingLog) {
  const std::string dir = ScratchDir("follow");
  const std::string whole = dir + "/whole.lcm", ref = dir + "/ref", log = dir + "/run.lcm",
                    out = dir + "/csv";
  WriteGrowingTeamLog(whole);
  ASSERT_EQ(RunTool(whole, ref, dir, " --npy " + Quote(ref + "/.npy")).code, 0);
  const std::string bytes = ReadFile(whole);
  { std::ofstream touch(log, std::ios::binary); }  // the logger makes it empty at first
  Follower f = StartFollowing(log, out, dir);
  Feed(bytes, log, 0, bytes.size());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the tool at the file's end
  EXPECT_EQ(Finish(&f, "go"), 0) << ReadFile(dir + "/tool.stderr");
  const std::string said = ReadFile(dir + "/tool.stdout");
  EXPECT_NE(said.find("while it is written (--follow)"), std::string::npos) << said;
  EXPECT_EQ(said.find("two passes"), std::string::npos) << said;  // no second conversion
  EXPECT_NE(said.find("UVMS1_CMD: uvms.actuator_cmd_t, 41 row(s) (21 with empty cells"),
            std::string::npos) << said;
  // 4 CSVs, and SIM_TICK's .npy and .json (the other CSVs have empty cells or a newline in
  // a string: no copy).
  ExpectSameTree(ref, out, 6);
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, FollowStoppedRemovesWhatItWrote) {
  const std::string dir = ScratchDir("follow_stop");
  const std::string whole = dir + "/whole.lcm", log = dir + "/run.lcm", out = dir + "/csv";
  WriteGrowingTeamLog(whole);
  const std::string bytes = ReadFile(whole);
  { std::ofstream touch(log, std::ios::binary); }
  Follower f = StartFollowing(log, out, dir);
  Feed(bytes, log, 0, bytes.size() / 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(Finish(&f, "stop"), 0) << ReadFile(dir + "/tool.stderr");
  size_t csvs = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) csvs += e.path().extension() == ".csv";
  EXPECT_EQ(csvs, 0u) << "a stopped --follow leaves no CSV";
  EXPECT_NE(ReadFile(dir + "/tool.stdout").find("nothing written"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

TEST(Log2Csv, FollowReportsACutLastEventAsTheTwoPassesDo) {
  const std::string dir = ScratchDir("follow_cut");
  const std::string whole = dir + "/whole.lcm", cut = dir + "/cut.lcm", ref = dir + "/ref",
                    log = dir + "/run.lcm", out = dir + "/csv";
  WriteGrowingTeamLog(whole);
  std::string bytes = ReadFile(whole);
  bytes.resize(bytes.size() - 7);  // a logger killed while writing its last event
  { std::ofstream(cut, std::ios::binary) << bytes; }
  const RunResult two = RunTool(cut, ref, dir, " --npy " + Quote(ref + "/.npy"));
  ASSERT_EQ(two.code, 2);
  { std::ofstream touch(log, std::ios::binary); }
  Follower f = StartFollowing(log, out, dir);
  Feed(bytes, log, 0, bytes.size());
  EXPECT_EQ(Finish(&f, "go"), 2);
  const std::string err = ReadFile(dir + "/tool.stderr");
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  EXPECT_NE(ReadFile(dir + "/tool.stdout").find("needs the two passes"), std::string::npos);
  ExpectSameTree(ref, out, 5);  // the cut SIM_EVENT is not written
  if (!HasFailure()) fs::remove_all(dir);  // kept on failure, to look at
}

}  // namespace
}  // namespace uvms::tools
