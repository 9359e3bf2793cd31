#pragma once
/// Channel names of the bus (docs/ICD.md). `<V>` is a vehicle name from the scenario config.
#include <string>

namespace uvms::bus {

inline constexpr const char* kTickChannel = "SIM_TICK";
inline constexpr const char* kTruthChannel = "SIM_TRUTH";
inline constexpr const char* kEventChannel = "SIM_EVENT";

/// `<V>_NAV`, `<V>_FT`, `<V>_JOINTS`, `<V>_CMD`, `<V>_CTRL`.
std::string NavChannel(const std::string& vehicle);
std::string FtChannel(const std::string& vehicle);
std::string JointsChannel(const std::string& vehicle);
std::string CmdChannel(const std::string& vehicle);
std::string CtrlChannel(const std::string& vehicle);

/// True when `name` can prefix a channel: [A-Za-z][A-Za-z0-9_]*, at most 48 characters.
bool IsValidVehicleName(const std::string& name);

}  // namespace uvms::bus
