#pragma once
/// The loop of a lockstep client process that is not a controller (uvms_nav, uvms_acomms): it
/// serves its link until the end tick, and gives up when the plant has gone quiet (docs/ICD.md,
/// "Lockstep protocol", item 7). Wall-clock time is used for this timeout only.
#include <chrono>
#include <functional>
#include <string>

#include "uvms/bus/link_faults.h"

namespace uvms::bus {

class TickWatchdog {
 public:
  TickWatchdog() : start_(Clock::now()) {}
  /// A SIM_TICK arrived (call on every one, re-publications included).
  void Heard() {
    heard_ = true;
    last_ = Clock::now();
  }
  /// Handles `link` until `finished()`; returns 0 then. Returns 4 when no SIM_TICK came for
  /// `first_tick_timeout_s` from the start or, after the first, for `tick_timeout_s` (wall
  /// seconds): it prints "WHO: error: no SIM_TICK for S s: ..." and hands that text to
  /// `plant_lost` (which publishes the PLANT_LOST event). Returns 5 when the bus fails.
  int Serve(FaultyLink& link, const std::function<bool()>& finished, double first_tick_timeout_s,
            double tick_timeout_s, const std::string& who,
            const std::function<void(const std::string& text)>& plant_lost);

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_, last_;
  bool heard_ = false;
};

}  // namespace uvms::bus
