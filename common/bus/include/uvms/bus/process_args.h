#pragma once
/// The command line of the lockstep client processes that are not controllers (uvms_nav,
/// uvms_acomms): --config FILE [--vehicle NAME] [--lcm-url URL] [--idle-timeout S] [--check]
/// [--key-report FILE] [--bus-key FILE] [--bus-allow-sources SPEC] [--print-subscriptions] [-h|--help].
#include <string>

#include "uvms/bus/lcm_open.h"

namespace uvms::bus {

struct ClientArgs {
  std::string config;                   ///< --config: the scenario file
  std::string vehicle;                  ///< --vehicle (only where it is taken)
  std::string lcm_url = DefaultLcmUrl();
  std::string key_report;               ///< --key-report FILE (with --check)
  std::string bus_key;                  ///< --bus-key FILE (auth.h)
  std::string bus_allow_sources;        ///< --bus-allow-sources SPEC (auth.h)
  double idle_timeout_s = 60.0;         ///< --idle-timeout: wall seconds to wait for the first tick
  bool check = false;
  bool print_subscriptions = false;
};

/// Parses argv into `out`. Returns -1 to go on, else the exit code: 0 after --help (the usage on
/// stdout), 2 for an unknown argument, a missing value or an --idle-timeout that is not a number
/// > 0 ("PROGRAM: error: ..." and the usage on stderr). `--vehicle` is an unknown argument unless
/// `takes_vehicle`. Required arguments are the caller's to check.
int ParseClientArgs(int argc, char** argv, const std::string& program, const char* usage,
                    bool takes_vehicle, ClientArgs* out);

}  // namespace uvms::bus
