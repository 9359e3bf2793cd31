#pragma once
/// @file
/// Actuator commands to replay: the `<V>_CMD` messages of a recorded LCM log, looked up by tick
/// (LoggedCommands), behind an interface that other command sources implement too (the CSV
/// scripts of tools/cmd_script.h). Pure data and parsing: no network, no clock. Used by
/// `uvms_plant --commands-from` and by `uvms_cmd_player --log`; each caller names its own
/// options in the error messages (LogOptionNames).

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/bus/command_messages.h"  // uvms::actuator_cmd_t

namespace uvms::replay {


/// Any problem with a command file (log or script). what() names the file (and line, column or
/// log event), says what is wrong and what is expected.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One answer of a command source.
struct ScriptedCommand {
  /// The command to publish; its `tick` and `utime` are the queried ones.
  actuator_cmd_t cmd{};
  /// True when the source has no entry for this tick: CSV, the tick is before the vehicle's
  /// first row (cmd is zero); log, no command of that tick was recorded (cmd is the recorded
  /// command of the closest earlier tick, or zero if there is none).
  bool missing = false;
};

/// Where the commands come from.
class CommandSource {
 public:
  virtual ~CommandSource() = default;

  /// The command of `vehicle` for tick `tick` at simulation time `utime_us` [us].
  /// A pure function of its arguments (the same query gives the same answer in any order).
  /// @throws std::out_of_range if `vehicle` is not one of vehicles().
  virtual ScriptedCommand CommandFor(const std::string& vehicle, int64_t tick,
                                     int64_t utime_us) const = 0;

  /// The vehicles this source has commands for, in the order given at load time.
  virtual const std::vector<std::string>& vehicles() const = 0;
  /// The thruster and joint counts of `vehicle`'s commands (what the source carries: a log's
  /// recorded commands, a CSV script's header). @throws std::out_of_range for an unknown one.
  virtual bus::ActuatorCounts counts(const std::string& vehicle) const = 0;
};

/// How the calling program's user gave the log and the vehicle list, for the error messages:
/// e.g. {"--log", "--vehicles"} (uvms_cmd_player) or {"--commands-from", "the scenario's
/// vehicles"} (uvms_plant).
struct LogOptionNames {
  std::string file;      ///< the option that named the log file
  std::string vehicles;  ///< where the vehicle list came from
};

/// The `<V>_CMD` messages of a recorded LCM log (lcm-logger's format), looked up by tick.
class LoggedCommands final : public CommandSource {
 public:
  /// Reads `<V>_CMD` of every vehicle in `vehicles` from the log file `path` (the strict
  /// LogReader, no network). Hellos (tick < 0) are skipped; when a tick was recorded more than
  /// once (a command re-sent after a re-published tick) the first one is kept. Other channels
  /// and other vehicles are ignored.
  /// @throws ReplayError naming the file for a missing/unreadable or damaged log (and the
  ///         option `names.file`), a `<V>_CMD` event that does not decode as
  ///         uvms.actuator_cmd_t (with its event number), or a vehicle without any recorded
  ///         command (listing the `*_CMD` channels the log has, and `names.vehicles`).
  /// @throws std::invalid_argument for an empty vehicle list, a name that is not a valid
  ///         channel prefix or a name listed twice.
  static LoggedCommands Load(const std::string& path, const std::vector<std::string>& vehicles,
                             const LogOptionNames& names);

  /// Exact match on tick; else the recorded command of the closest earlier tick (held), with
  /// `missing` set; zero with `missing` set before the first recorded tick.
  ScriptedCommand CommandFor(const std::string& vehicle, int64_t tick,
                             int64_t utime_us) const override;
  const std::vector<std::string>& vehicles() const override { return vehicles_; }
  /// The counts of `vehicle`'s first recorded command (a vehicle's commands all carry its
  /// model's counts).
  bus::ActuatorCounts counts(const std::string& vehicle) const override;

  /// The recorded commands of `vehicle` by tick. @throws std::out_of_range if unknown.
  const std::map<int64_t, actuator_cmd_t>& commands(const std::string& vehicle) const;

 private:
  std::vector<std::string> vehicles_;
  std::map<std::string, std::map<int64_t, actuator_cmd_t>> commands_;
};

/// A zero command of a vehicle with `counts`: its thrusts and joint torques all 0, with
/// `tick` and `utime` set.
actuator_cmd_t ZeroCommand(int64_t tick, int64_t utime_us, const bus::ActuatorCounts& counts);

/// Checks a vehicle list of a command source: not empty, every name a valid channel prefix,
/// none twice. @throws std::invalid_argument naming `who` and the name.
void CheckVehicleList(const std::vector<std::string>& vehicles, const char* who);

}  // namespace uvms::replay
