#include "uvms/replay/logged_commands.h"

#include <set>
#include <utility>

#include "uvms/bus/channels.h"
#include "uvms/bus/validate.h"
#include "uvms/replay/log_reader.h"

namespace uvms::replay {
namespace {

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

}  // namespace

void CheckVehicleList(const std::vector<std::string>& vehicles, const char* who) {
  if (vehicles.empty()) {
    throw std::invalid_argument(std::string(who) + ": the vehicle list is empty");
  }
  std::set<std::string> seen;
  for (const auto& v : vehicles) {
    if (!bus::IsValidVehicleName(v)) {
      throw std::invalid_argument(std::string(who) + ": vehicle name '" + v +
                                  "' is not a valid channel prefix ([A-Za-z][A-Za-z0-9_]*)");
    }
    if (!seen.insert(v).second) {
      throw std::invalid_argument(std::string(who) + ": vehicle '" + v + "' is listed twice");
    }
  }
}

actuator_cmd_t ZeroCommand(int64_t tick, int64_t utime_us, const bus::ActuatorCounts& counts) {
  actuator_cmd_t cmd = bus::OffCommand(counts);
  cmd.utime = utime_us;
  cmd.tick = tick;
  return cmd;
}

bus::ActuatorCounts LoggedCommands::counts(const std::string& vehicle) const {
  const auto& c = commands(vehicle);
  const actuator_cmd_t& first = c.begin()->second;
  return bus::ActuatorCounts{first.num_thrusters, first.num_joints};
}

// ---- LCM log --------------------------------------------------------------------------------

LoggedCommands LoggedCommands::Load(const std::string& path,
                                    const std::vector<std::string>& vehicles,
                                    const LogOptionNames& names) {
  CheckVehicleList(vehicles, "LoggedCommands");
  LogReader log(path);
  if (!log.error().empty()) throw ReplayError(log.error() + " (" + names.file + " FILE)");
  LoggedCommands out;
  out.vehicles_ = vehicles;
  std::map<std::string, std::string> vehicle_of_channel;
  for (const auto& v : vehicles) {
    out.commands_[v];
    vehicle_of_channel[bus::CmdChannel(v)] = v;
  }
  std::set<std::string> cmd_channels_seen;
  int64_t events = 0;
  for (const LogEvent* ev = log.Next(); ev != nullptr; ev = log.Next()) {
    ++events;
    const std::string& channel = ev->channel;
    if (channel.size() > 4 && channel.compare(channel.size() - 4, 4, "_CMD") == 0) {
      cmd_channels_seen.insert(channel);
    }
    const auto it = vehicle_of_channel.find(channel);
    if (it == vehicle_of_channel.end()) continue;
    actuator_cmd_t cmd;
    if (!bus::Decode(ev->data, ev->datalen, channel, &cmd).empty()) {
      throw ReplayError(path + ": event " + std::to_string(ev->eventnum) + " on " + channel +
                           " (" + std::to_string(ev->datalen) +
                           " bytes) does not decode as uvms.actuator_cmd_t; was the log "
                           "recorded with another version of lcmtypes/actuator_cmd_t.lcm?");
    }
    if (cmd.tick < 0) continue;  // hello
    out.commands_[it->second].emplace(cmd.tick, std::move(cmd));  // keeps the first per tick
  }
  if (!log.error().empty()) throw ReplayError(log.error() + " (" + names.file + " FILE)");
  for (const auto& v : vehicles) {
    if (out.commands_.at(v).empty()) {
      const std::vector<std::string> seen(cmd_channels_seen.begin(), cmd_channels_seen.end());
      throw ReplayError(path + ": no " + bus::CmdChannel(v) + " command (tick >= 0) among " +
                           std::to_string(events) + " events; the log has " +
                           (seen.empty() ? std::string("no *_CMD channel")
                                         : "the channels " + Join(seen, ", ")) +
                           "; check " + names.vehicles);
    }
  }
  return out;
}

const std::map<int64_t, actuator_cmd_t>& LoggedCommands::commands(
    const std::string& vehicle) const {
  const auto it = commands_.find(vehicle);
  if (it == commands_.end()) {
    throw std::out_of_range("LoggedCommands: unknown vehicle '" + vehicle + "'");
  }
  return it->second;
}

ScriptedCommand LoggedCommands::CommandFor(const std::string& vehicle, int64_t tick,
                                           int64_t utime_us) const {
  const std::map<int64_t, actuator_cmd_t>& c = commands(vehicle);
  ScriptedCommand out;
  const auto after = c.upper_bound(tick);
  if (after == c.begin()) {
    out.cmd = ZeroCommand(tick, utime_us, counts(vehicle));
    out.missing = true;
    return out;
  }
  const auto found = std::prev(after);
  out.cmd = found->second;
  out.missing = found->first != tick;
  out.cmd.tick = tick;
  out.cmd.utime = utime_us;
  return out;
}

}  // namespace uvms::replay
