#pragma once
/// SIM_EVENT (event_t, docs/ICD.md): the one place where a process's event becomes a message.
#include <cstdint>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "uvms/event_t.hpp"

namespace uvms::bus {

/// event_t.severity.
constexpr int8_t kSeverityInfo = event_t::SEVERITY_INFO;
constexpr int8_t kSeverityWarning = event_t::SEVERITY_WARNING;
constexpr int8_t kSeverityError = event_t::SEVERITY_ERROR;
constexpr int8_t kSeverityFatal = event_t::SEVERITY_FATAL;

/// The event as a message: `source` the reporting process (e.g. "uvms_nav:UVMS1"), `code` the
/// machine-readable kind, `vehicle` the vehicle concerned ("" if none), `text` for people.
event_t ToEventMessage(int64_t utime, int8_t severity, const std::string& source,
                       const std::string& code, const std::string& vehicle,
                       const std::string& text);

/// Publishes the event on SIM_EVENT (kEventChannel); prints nothing.
void PublishEvent(lcm::LCM* lcm, int64_t utime, int8_t severity, const std::string& source,
                  const std::string& code, const std::string& vehicle, const std::string& text);

}  // namespace uvms::bus
