#include "uvms/bus/channels.h"

#include <cctype>

namespace uvms::bus {

std::string NavChannel(const std::string& vehicle) { return vehicle + "_NAV"; }
std::string FtChannel(const std::string& vehicle) { return vehicle + "_FT"; }
std::string JointsChannel(const std::string& vehicle) { return vehicle + "_JOINTS"; }
std::string CmdChannel(const std::string& vehicle) { return vehicle + "_CMD"; }
std::string CtrlChannel(const std::string& vehicle) { return vehicle + "_CTRL"; }

bool IsValidVehicleName(const std::string& name) {
  if (name.empty() || name.size() > 48) return false;
  if (!std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

}  // namespace uvms::bus
