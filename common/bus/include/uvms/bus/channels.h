#pragma once
/// Channel names of the bus (docs/ICD.md). `<V>` is a vehicle name from the scenario config.
#include <string>

namespace uvms::bus {

inline constexpr const char* kTickChannel = "SIM_TICK";
inline constexpr const char* kTruthChannel = "SIM_TRUTH";
inline constexpr const char* kEventChannel = "SIM_EVENT";
/// Where every modem is at each tick (uvms_plant -> uvms_acomms; a `comms:` section only).
inline constexpr const char* kModemGeometryChannel = "SIM_MODEM_GEOMETRY";

/// `<V>_NAV`, `<V>_FT`, `<V>_JOINTS`, `<V>_CMD`, `<V>_CTRL`.
std::string NavChannel(const std::string& vehicle);
std::string FtChannel(const std::string& vehicle);
std::string JointsChannel(const std::string& vehicle);
std::string CmdChannel(const std::string& vehicle);
std::string CtrlChannel(const std::string& vehicle);
/// Raw sensor buses (onboard navigation): `<V>_IMU`, `<V>_DVL`, `<V>_DEPTH`, `<V>_AHRS`,
/// `<V>_USBL`, and the navigation filter's `<V>_NAV_STATUS`.
std::string ImuChannel(const std::string& vehicle);
std::string DvlChannel(const std::string& vehicle);
std::string DepthChannel(const std::string& vehicle);
std::string AhrsChannel(const std::string& vehicle);
std::string UsblChannel(const std::string& vehicle);
std::string NavStatusChannel(const std::string& vehicle);
/// Acoustic communication: `<V>_MODEM_TX` (controller -> its modem), `<V>_MODEM_RX` (the
/// channel, uvms_acomms -> the controller).
std::string ModemTxChannel(const std::string& vehicle);
std::string ModemRxChannel(const std::string& vehicle);

/// True when `name` can prefix a channel: [A-Za-z][A-Za-z0-9_]*, at most 48 characters.
bool IsValidVehicleName(const std::string& name);

}  // namespace uvms::bus
