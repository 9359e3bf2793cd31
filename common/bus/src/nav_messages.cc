#include "uvms/bus/nav_messages.h"

namespace uvms::bus {

nav_status_t ToNavStatusMessage(int64_t utime, const NavStatusValues& v) {
  nav_status_t m{};
  m.utime = utime;
  m.health = v.health;
  for (int i = 0; i < 3; ++i) {
    m.position_std[i] = v.position_std(i);
    m.velocity_std[i] = v.velocity_std(i);
    m.attitude_std[i] = v.attitude_std(i);
    m.accel_bias[i] = v.accel_bias(i);
    m.gyro_bias[i] = v.gyro_bias(i);
  }
  m.num_sensors = static_cast<int32_t>(v.sensors.size());
  for (const auto& s : v.sensors) {
    m.accepted.push_back(s.accepted);
    m.rejected.push_back(s.rejected);
    m.last_nis.push_back(s.last_nis);
    m.last_innovation.push_back({s.last_innovation(0), s.last_innovation(1), s.last_innovation(2)});
  }
  m.time_since_usbl = v.time_since_usbl;
  m.late_fixes = v.late_fixes;
  return m;
}

}  // namespace uvms::bus
