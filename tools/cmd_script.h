#pragma once
/// @file
/// Scripted actuator commands for `uvms_cmd_player`: a CSV script (zero-order hold in
/// simulation time) or the `<V>_CMD` messages of a recorded LCM log (replayed by tick number;
/// LoggedCommands, in common/replay since uvms_plant --commands-from uses it too).
/// Pure data and parsing: no network, no clock. The player answers each SIM_TICK with
/// CommandFor(vehicle, tick, utime) of one of these sources.
///
/// CSV script format (also in `uvms_cmd_player --help`):
///   - The first line that is neither blank nor a comment is the header,
///     `t,vehicle,thrust_0,...,thrust_<n-1>,tau_0,...,tau_<m-1>`: it sets the script's counts,
///     n >= 1 thrusters and m >= 1 joints, which must be the played vehicles' own (their
///     thrusters.layout and arm_model.dh rows; the plant refuses other counts, naming them),
///     e.g. `t,vehicle,thrust_0,...,thrust_7,tau_0,...,tau_3` for the BlueROV2 Heavy with the
///     4-joint arm (14 columns).
///   - Every further line is one row with 2 + n + m fields: t = simulation time [s] (finite,
///     >= 0), the vehicle name, n thruster setpoints [N], m joint torque setpoints [N m].
///     Numbers are decimal (`1`, `-2.5`, `3e-1`; no inf/nan). Spaces and tabs around a field
///     are ignored.
///   - Lines starting with `#` and blank lines are ignored anywhere; CRLF line ends and a
///     leading UTF-8 byte-order mark are fine.
///   - Every vehicle of the player's list needs at least one row; rows of other vehicles are
///     refused. The rows of one vehicle must have strictly increasing t (vehicles may
///     interleave).
///   - Lookup: a row applies from its t on (zero-order hold): a tick at time t_k gets the last
///     row of its vehicle with t <= t_k. Before a vehicle's first row its command is zero.
///     Times are compared in whole microseconds: t is rounded to the nearest microsecond, the
///     resolution of `utime`.

#include <cstdint>
#include <istream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/bus/command_messages.h"  // uvms::actuator_cmd_t
#include "uvms/replay/logged_commands.h"

namespace uvms::tools {

/// The CSV header line of a script for vehicles with `counts`.
std::string CsvHeader(const bus::ActuatorCounts& counts);

/// Any problem with a script or log file. what() names the file (and line, column or log
/// event), says what is wrong and what is expected.
using CmdScriptError = replay::ReplayError;
// The command-source interface and the log replay are shared with uvms_plant --commands-from
// (common/replay).
using replay::CommandSource;
using replay::LoggedCommands;
using replay::LogOptionNames;
using replay::ScriptedCommand;
using replay::ZeroCommand;

/// A CSV script (format in the file comment), looked up by simulation time.
class CsvCommandScript final : public CommandSource {
 public:
  /// One row: the command applies from `utime_us` on.
  struct Row {
    int64_t utime_us = 0;  ///< t of the row rounded to microseconds [us]
    int line = 0;          ///< line number in the file (1-based) [-]
    actuator_cmd_t cmd{};  ///< n thrusts [N], m joint torques [N m]; tick/utime unset
  };

  /// Reads and checks the file `path`.
  /// @param vehicles the vehicles to play; each needs rows, rows of others are refused.
  /// @throws CmdScriptError "<path>:<line>: ..." for a bad header, a wrong column count, a
  ///         field that is not a number (naming the column), an unknown vehicle, unsorted t;
  ///         "<path>: ..." for a missing/unreadable file, no header or a vehicle without rows.
  static CsvCommandScript Load(const std::string& path, const std::vector<std::string>& vehicles);

  /// As Load, reading from `in`; `source_name` stands for the path in messages.
  static CsvCommandScript Parse(std::istream& in, const std::string& source_name,
                                const std::vector<std::string>& vehicles);

  ScriptedCommand CommandFor(const std::string& vehicle, int64_t tick,
                             int64_t utime_us) const override;
  const std::vector<std::string>& vehicles() const override { return vehicles_; }
  /// The header's counts (the same for every vehicle of the script).
  bus::ActuatorCounts counts(const std::string& vehicle) const override;

  /// The rows of `vehicle`, sorted by time. @throws std::out_of_range for an unknown vehicle.
  const std::vector<Row>& rows(const std::string& vehicle) const;

 private:
  std::vector<std::string> vehicles_;
  std::map<std::string, std::vector<Row>> rows_;
  bus::ActuatorCounts counts_;
};

}  // namespace uvms::tools
