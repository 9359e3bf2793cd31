#include "uvms/bus/process_args.h"

#include <cstdlib>
#include <iostream>

namespace uvms::bus {

int ParseClientArgs(int argc, char** argv, const std::string& program, const char* usage,
                    bool takes_vehicle, ClientArgs* out) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool needs_value = a == "--config" || a == "--lcm-url" || a == "--key-report" ||
                             a == "--idle-timeout" || a == "--bus-key" ||
                             a == "--bus-allow-sources" || (takes_vehicle && a == "--vehicle");
    if (needs_value && i + 1 >= argc) {
      std::cerr << program << ": error: " << a << " needs a value\n" << usage;
      return 2;
    }
    if (a == "--config") out->config = argv[++i];
    else if (takes_vehicle && a == "--vehicle") out->vehicle = argv[++i];
    else if (a == "--lcm-url") out->lcm_url = argv[++i];
    else if (a == "--key-report") out->key_report = argv[++i];
    else if (a == "--bus-key") out->bus_key = argv[++i];
    else if (a == "--bus-allow-sources") out->bus_allow_sources = argv[++i];
    else if (a == "--idle-timeout") {
      const std::string s = argv[++i];
      char* end = nullptr;
      out->idle_timeout_s = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !(out->idle_timeout_s > 0)) {
        std::cerr << program << ": error: --idle-timeout expects seconds > 0, got '" << s << "'\n";
        return 2;
      }
    } else if (a == "--check") out->check = true;
    else if (a == "--print-subscriptions") out->print_subscriptions = true;
    else if (a == "-h" || a == "--help") {
      std::cout << usage;
      return 0;
    } else {
      std::cerr << program << ": error: unknown argument '" << a << "'\n" << usage;
      return 2;
    }
  }
  return -1;
}

}  // namespace uvms::bus
