#include "uvms/bus/events.h"

#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"

namespace uvms::bus {

event_t ToEventMessage(int64_t utime, int8_t severity, const std::string& source,
                       const std::string& code, const std::string& vehicle,
                       const std::string& text) {
  event_t ev{};
  ev.utime = utime;
  ev.severity = severity;
  ev.source = source;
  ev.code = code;
  ev.vehicle = vehicle;
  ev.text = text;
  return ev;
}

void PublishEvent(lcm::LCM* lcm, int64_t utime, int8_t severity, const std::string& source,
                  const std::string& code, const std::string& vehicle, const std::string& text) {
  const event_t ev = ToEventMessage(utime, severity, source, code, vehicle, text);
  uvms::bus::Publish(lcm, kEventChannel, &ev);
}

}  // namespace uvms::bus
