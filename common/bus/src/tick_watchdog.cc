#include "uvms/bus/tick_watchdog.h"

#include <iostream>

#include "uvms/bus/channels.h"

namespace uvms::bus {

int TickWatchdog::Serve(FaultyLink& link, const std::function<bool()>& finished,
                        double first_tick_timeout_s, double tick_timeout_s, const std::string& who,
                        const std::function<void(const std::string& text)>& plant_lost) {
  while (!finished()) {
    const double since =
        std::chrono::duration<double>(Clock::now() - (heard_ ? last_ : start_)).count();
    const double limit = heard_ ? tick_timeout_s : first_tick_timeout_s;
    if (since > limit) {
      const std::string text = "no " + std::string(kTickChannel) + " for " +
                               std::to_string(limit) +
                               " s: the plant is gone or on another LCM URL; exiting with code 4";
      std::cerr << who << ": error: " << text << std::endl;
      plant_lost(text);
      return 4;
    }
    if (link.HandleTimeout(50) < 0) {
      std::cerr << who << ": error: LCM handle failed; exiting" << std::endl;
      return 5;
    }
  }
  return 0;
}

}  // namespace uvms::bus
