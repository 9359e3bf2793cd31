#include "cmd_script.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>


namespace uvms::tools {

using replay::CheckVehicleList;

namespace {

// Byte-order mark that some spreadsheets put at the start of a UTF-8 CSV.
constexpr const char* kUtf8Bom = "\xEF\xBB\xBF";
// Largest t accepted [s]: keeps t * 1e6 well inside int64 (about 31 years of simulation).
constexpr double kMaxTime_s = 1e9;

std::vector<std::string> ColumnNames(const bus::ActuatorCounts& counts) {
  std::vector<std::string> names = {"t", "vehicle"};
  for (int j = 0; j < counts.thrusters; ++j) names.push_back("thrust_" + std::to_string(j));
  for (int j = 0; j < counts.joints; ++j) names.push_back("tau_" + std::to_string(j));
  return names;
}

// The counts a header declares: the columns between 'vehicle' and the first tau* column are
// thrusts, the rest joint torques (their names are checked after).
bus::ActuatorCounts HeaderCounts(const std::vector<std::string>& fields) {
  size_t first_tau = fields.size();
  for (size_t c = 2; c < fields.size(); ++c) {
    if (fields[c].rfind("tau", 0) == 0) {
      first_tau = c;
      break;
    }
  }
  bus::ActuatorCounts counts;
  counts.thrusters = fields.size() >= 2 ? static_cast<int>(first_tau) - 2 : 0;
  counts.joints = static_cast<int>(fields.size() - first_tau);
  return counts;
}

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string Trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");  // trailing empty field
  return fields;
}

// Parses a whole field as a finite decimal number (locale independent).
bool ParseNumber(const std::string& text, double* value) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto [ptr, ec] = std::from_chars(begin, end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

std::string ErrnoText() { return std::error_code(errno, std::generic_category()).message(); }

}  // namespace

std::string CsvHeader(const bus::ActuatorCounts& counts) {
  return Join(ColumnNames(counts), ",");
}

bus::ActuatorCounts CsvCommandScript::counts(const std::string& vehicle) const {
  rows(vehicle);  // throws for an unknown vehicle
  return counts_;
}

// ---- CSV ----------------------------------------------------------------------------------

CsvCommandScript CsvCommandScript::Load(const std::string& path,
                                        const std::vector<std::string>& vehicles) {
  errno = 0;
  std::ifstream in(path);
  if (!in) {
    throw CmdScriptError(path + ": cannot open the CSV script (" + ErrnoText() +
                         "); give an existing file with --csv FILE");
  }
  return Parse(in, path, vehicles);
}

CsvCommandScript CsvCommandScript::Parse(std::istream& in, const std::string& source_name,
                                         const std::vector<std::string>& vehicles) {
  CheckVehicleList(vehicles, "CsvCommandScript");
  std::vector<std::string> names;
  const std::string expected_header =
      "expected the header t,vehicle,thrust_0,...,thrust_<n-1>,tau_0,...,tau_<m-1> (n >= 1 "
      "thrusters and m >= 1 joints, the vehicles' own; e.g. " +
      CsvHeader(bus::ActuatorCounts{8, 4}) + ")";
  CsvCommandScript script;
  script.vehicles_ = vehicles;
  for (const auto& v : vehicles) script.rows_[v];

  auto fail = [&](int line, const std::string& what) {
    throw CmdScriptError(source_name + ":" + std::to_string(line) + ": " + what);
  };

  bool have_header = false;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.rfind(kUtf8Bom, 0) == 0) line.erase(0, 3);  // spreadsheet export
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<std::string> fields = SplitFields(trimmed);

    if (!have_header) {
      const char* const first[2] = {"t", "vehicle"};
      for (size_t c = 0; c < 2 && c < fields.size(); ++c) {
        if (fields[c] != first[c]) {
          fail(line_no, "header column " + std::to_string(c + 1) + " is '" + fields[c] +
                            "', expected '" + first[c] + "'; " + expected_header);
        }
      }
      script.counts_ = HeaderCounts(fields);
      if (script.counts_.thrusters < 1 || script.counts_.joints < 1) {
        fail(line_no, "the header has " + std::to_string(fields.size()) + " columns (" +
                          std::to_string(std::max(script.counts_.thrusters, 0)) + " thrust, " +
                          std::to_string(script.counts_.joints) + " tau); " + expected_header);
      }
      names = ColumnNames(script.counts_);
      if (fields.size() != names.size()) {
        fail(line_no, "the header has " + std::to_string(fields.size()) + " columns; " +
                          expected_header + " (" + std::to_string(names.size()) + " columns)");
      }
      for (size_t c = 0; c < names.size(); ++c) {
        if (fields[c] != names[c]) {
          fail(line_no, "header column " + std::to_string(c + 1) + " is '" + fields[c] +
                            "', expected '" + names[c] + "'; " + expected_header);
        }
      }
      have_header = true;
      continue;
    }

    if (fields.size() != names.size()) {
      fail(line_no, std::to_string(fields.size()) + " fields, expected " +
                        std::to_string(names.size()) + " (" + CsvHeader(script.counts_) + ")");
    }
    double t = 0.0;
    if (!ParseNumber(fields[0], &t)) {
      fail(line_no, "column 1 (t): '" + fields[0] +
                        "' is not a number; expected the simulation time in s (finite, >= 0)");
    }
    if (t < 0.0 || t > kMaxTime_s) {
      fail(line_no, "column 1 (t): " + fields[0] + " s is out of range; expected 0 <= t <= 1e9 s");
    }
    const std::string& vehicle = fields[1];
    const auto rows_it = script.rows_.find(vehicle);
    if (rows_it == script.rows_.end()) {
      fail(line_no, "column 2 (vehicle): '" + vehicle + "' is not one of the vehicles played (" +
                        Join(vehicles, ", ") + "); add it to --vehicles or remove its rows");
    }
    Row row;
    row.line = line_no;
    row.utime_us = std::llround(t * 1e6);
    row.cmd = ZeroCommand(0, 0, script.counts_);
    const int nt = script.counts_.thrusters;
    for (int c = 2; c < static_cast<int>(names.size()); ++c) {
      double value = 0.0;
      if (!ParseNumber(fields[static_cast<size_t>(c)], &value)) {
        const bool thrust = c < 2 + nt;
        fail(line_no, "column " + std::to_string(c + 1) + " (" + names[static_cast<size_t>(c)] +
                          "): '" + fields[static_cast<size_t>(c)] +
                          "' is not a number; expected a finite " +
                          (thrust ? "thrust setpoint in N" : "joint torque setpoint in N m"));
      }
      if (c < 2 + nt) {
        row.cmd.thrust[static_cast<size_t>(c - 2)] = value;
      } else {
        row.cmd.joint_torque[static_cast<size_t>(c - 2 - nt)] = value;
      }
    }
    std::vector<Row>& rows = rows_it->second;
    if (!rows.empty() && row.utime_us <= rows.back().utime_us) {
      std::ostringstream what;
      what.precision(12);
      what << "column 1 (t): t = " << fields[0] << " s for " << vehicle
           << " is not after its previous row (" << source_name << ":" << rows.back().line
           << ", t = " << static_cast<double>(rows.back().utime_us) * 1e-6
           << " s); the rows of each vehicle must be sorted by strictly increasing t";
      fail(line_no, what.str());
    }
    rows.push_back(std::move(row));
  }
  if (in.bad()) {
    throw CmdScriptError(source_name + ": read error after line " + std::to_string(line_no));
  }
  if (!have_header) {
    throw CmdScriptError(source_name + ": no header line (the file is empty or only comments); " +
                         expected_header);
  }
  for (const auto& v : vehicles) {
    if (script.rows_.at(v).empty()) {
      throw CmdScriptError(source_name + ": no rows for vehicle " + v + " (read " +
                           std::to_string(line_no) +
                           " lines); every vehicle of --vehicles needs at least one row");
    }
  }
  return script;
}

const std::vector<CsvCommandScript::Row>& CsvCommandScript::rows(
    const std::string& vehicle) const {
  const auto it = rows_.find(vehicle);
  if (it == rows_.end()) {
    throw std::out_of_range("CsvCommandScript: unknown vehicle '" + vehicle + "'");
  }
  return it->second;
}

ScriptedCommand CsvCommandScript::CommandFor(const std::string& vehicle, int64_t tick,
                                             int64_t utime_us) const {
  const std::vector<Row>& r = rows(vehicle);
  // Last row with utime_us <= the tick's time: zero-order hold.
  const auto after = std::upper_bound(
      r.begin(), r.end(), utime_us, [](int64_t t, const Row& row) { return t < row.utime_us; });
  ScriptedCommand out;
  if (after == r.begin()) {
    out.cmd = ZeroCommand(tick, utime_us, counts_);
    out.missing = true;
    return out;
  }
  out.cmd = std::prev(after)->cmd;
  out.cmd.tick = tick;
  out.cmd.utime = utime_us;
  return out;
}

}  // namespace uvms::tools
