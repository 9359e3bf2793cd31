#include "uvms/bus/channels.h"

#include <cctype>

namespace uvms::bus {

std::string NavChannel(const std::string& vehicle) { return vehicle + "_NAV"; }
std::string FtChannel(const std::string& vehicle) { return vehicle + "_FT"; }
std::string JointsChannel(const std::string& vehicle) { return vehicle + "_JOINTS"; }
std::string CmdChannel(const std::string& vehicle) { return vehicle + "_CMD"; }
std::string CtrlChannel(const std::string& vehicle) { return vehicle + "_CTRL"; }
std::string ImuChannel(const std::string& vehicle) { return vehicle + "_IMU"; }
std::string DvlChannel(const std::string& vehicle) { return vehicle + "_DVL"; }
std::string DepthChannel(const std::string& vehicle) { return vehicle + "_DEPTH"; }
std::string AhrsChannel(const std::string& vehicle) { return vehicle + "_AHRS"; }
std::string UsblChannel(const std::string& vehicle) { return vehicle + "_USBL"; }
std::string NavStatusChannel(const std::string& vehicle) { return vehicle + "_NAV_STATUS"; }
std::string ModemTxChannel(const std::string& vehicle) { return vehicle + "_MODEM_TX"; }
std::string ModemRxChannel(const std::string& vehicle) { return vehicle + "_MODEM_RX"; }

bool IsValidVehicleName(const std::string& name) {
  if (name.empty() || name.size() > 48) return false;
  if (!std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

}  // namespace uvms::bus
