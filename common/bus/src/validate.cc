#include "uvms/bus/validate.h"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <sstream>
#include <vector>

namespace uvms::bus {
namespace {

std::string NotFinite(const std::string& channel, const std::string& field, int i, double v) {
  std::ostringstream os;
  os << channel << ": field '" << field;
  if (i >= 0) os << "[" << i << "]";
  os << "' is not finite (" << v << ")";
  return os.str();
}

// The first non-finite element of `v[0..n)`, as a message; "" if all are finite.
std::string Finite(const double* v, int n, const std::string& channel, const std::string& field) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return NotFinite(channel, field, i, v[i]);
  }
  return "";
}
std::string Finite(const std::vector<double>& v, const std::string& channel,
                   const std::string& field) {
  return Finite(v.data(), static_cast<int>(v.size()), channel, field);
}

std::string Count(const std::string& channel, const std::string& field, int64_t got,
                  const std::string& expected) {
  return channel + ": field '" + field + "' is " + std::to_string(got) + ", expected " + expected;
}

std::string Utime(int64_t utime, const std::string& channel) {
  return utime < 0 ? Count(channel, "utime", utime, "a simulation time >= 0 [us]") : "";
}

// The first non-empty message of a list.
std::string First(std::initializer_list<std::string> problems) {
  for (const auto& p : problems) {
    if (!p.empty()) return p;
  }
  return "";
}

// The big-endian int32 at byte `at`, or -1 when it lies outside the datagram.
int64_t Int32At(const void* data, int size, int64_t at) {
  if (at < 0 || at + 4 > size) return -1;
  const auto* p = static_cast<const unsigned char*>(data) + at;
  return static_cast<int32_t>((uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) |
                              (uint32_t{p[2]} << 8) | uint32_t{p[3]});
}

// Walks a layout of [fixed bytes, then (count int32, `arrays` arrays of count doubles)...]:
// false when a count is negative or its arrays would not fit in the datagram.
bool CountsFit(const void* data, int size, int64_t at,
               std::initializer_list<int> arrays_per_count) {
  for (const int arrays : arrays_per_count) {
    const int64_t n = Int32At(data, size, at);
    if (n < 0) return false;
    at += 4 + 8 * n * arrays;
    if (at > size) return false;
  }
  return true;
}

// One count at byte `at` followed by arrays of `bytes_per_element` bytes per counted element in
// all: false when the count is negative or they would not fit in the datagram.
bool CountFits(const void* data, int size, int64_t at, int64_t bytes_per_element) {
  const int64_t n = Int32At(data, size, at);
  return n >= 0 && at + 4 + bytes_per_element * n <= size;
}

template <typename T>
std::string DecodeAs(const void* data, int size, const std::string& channel, bool counts_fit,
                     T* out) {
  if (!counts_fit || out->decode(data, 0, size) < 0) {
    return channel + ": " + std::to_string(size) + " bytes do not decode as " + T::getTypeName() +
           " (another type, a damaged datagram, or array counts beyond its size)";
  }
  return "";
}

}  // namespace

// Layouts after the 8-byte fingerprint (lcmtypes/*.lcm): actuator_cmd_t utime, tick, then
// three counted arrays; joint_state_t utime, then one count for three arrays.
std::string Decode(const void* data, int size, const std::string& channel, actuator_cmd_t* out) {
  return DecodeAs(data, size, channel, CountsFit(data, size, 8 + 8 + 8, {1, 1, 1}), out);
}
std::string Decode(const void* data, int size, const std::string& channel, joint_state_t* out) {
  return DecodeAs(data, size, channel, CountsFit(data, size, 8 + 8, {3}), out);
}
std::string Decode(const void* data, int size, const std::string& channel, tick_t* out) {
  return DecodeAs(data, size, channel, true, out);  // fixed size
}
std::string Decode(const void* data, int size, const std::string& channel, nav_t* out) {
  return DecodeAs(data, size, channel, true, out);
}
std::string Decode(const void* data, int size, const std::string& channel, wrench_t* out) {
  return DecodeAs(data, size, channel, true, out);
}

// Raw sensor types: fixed fields, then one count (sizes from lcmtypes/*.lcm; booleans 1 byte).
std::string Decode(const void* data, int size, const std::string& channel, imu_t* out) {
  // utime, seq, status(1) | num_samples | sample_utime, specific_force[3], angular_rate[3]
  return DecodeAs(data, size, channel, CountFits(data, size, 8 + 8 + 8 + 1, 8 + 24 + 24), out);
}
std::string Decode(const void* data, int size, const std::string& channel, dvl_t* out) {
  // utime, seq, velocity_valid(1), velocity[3], altitude | num_beams | range, velocity, valid(1)
  return DecodeAs(data, size, channel, CountFits(data, size, 8 + 8 + 8 + 1 + 24 + 8, 8 + 8 + 1),
                  out);
}
std::string Decode(const void* data, int size, const std::string& channel, depth_t* out) {
  return DecodeAs(data, size, channel, true, out);
}
std::string Decode(const void* data, int size, const std::string& channel, ahrs_t* out) {
  return DecodeAs(data, size, channel, true, out);
}
std::string Decode(const void* data, int size, const std::string& channel, usbl_t* out) {
  // utime, seq | num_fixes | utime, delivery_utime, valid(1), position[3], slant_range, sigma
  return DecodeAs(data, size, channel, CountFits(data, size, 8 + 8 + 8, 8 + 8 + 1 + 24 + 8 + 8),
                  out);
}
std::string Decode(const void* data, int size, const std::string& channel, nav_status_t* out) {
  // utime, health(1), 5 x double[3] | num_sensors | accepted, rejected (int32), last_nis,
  // last_innovation[3]
  return DecodeAs(data, size, channel, CountFits(data, size, 8 + 8 + 1 + 120, 4 + 4 + 8 + 24),
                  out);
}

std::string Decode(const void* data, int size, const std::string& channel, modem_packet_t* out) {
  // utime, seq, tick | num_frames | src, dst (int32), send, arrival (int64), frame_bytes (int32)
  // | num_bytes | data (1 byte each)
  const int64_t at = 8 + 8 + 8 + 8;
  bool fits = CountFits(data, size, at, 4 + 4 + 8 + 8 + 4);
  if (fits) fits = CountFits(data, size, at + 4 + 28 * Int32At(data, size, at), 1);
  return DecodeAs(data, size, channel, fits, out);
}
std::string Decode(const void* data, int size, const std::string& channel, modem_geometry_t* out) {
  // utime, tick | num_modems | position[3]
  return DecodeAs(data, size, channel, CountFits(data, size, 8 + 8 + 8, 24), out);
}

std::string CheckCommand(const actuator_cmd_t& c, const std::string& channel) {
  if (c.num_thrusters != kNumThrusters || static_cast<int>(c.thrust.size()) != c.num_thrusters) {
    return Count(channel, "num_thrusters", c.num_thrusters, "8 thruster setpoints");
  }
  if (c.num_joints != kNumJoints || static_cast<int>(c.joint_torque.size()) != c.num_joints) {
    return Count(channel, "num_joints", c.num_joints, "4 joint torques");
  }
  if (!(c.num_joint_refs == 0 || c.num_joint_refs == kNumJoints) ||
      static_cast<int>(c.joint_position.size()) != c.num_joint_refs) {
    return Count(channel, "num_joint_refs", c.num_joint_refs,
                 "0 (torque mode) or 4 (joint-servo mode)");
  }
  return First({Utime(c.utime, channel), Finite(c.thrust, channel, "thrust"),
                Finite(c.joint_torque, channel, "joint_torque"),
                Finite(c.joint_position, channel, "joint_position")});
}

std::string CheckTick(const tick_t& t, const std::string& channel) {
  if (t.tick < 0) return Count(channel, "tick", t.tick, "a tick number >= 0");
  if (!std::isfinite(t.dt)) return NotFinite(channel, "dt", -1, t.dt);
  if (!(t.dt > 0.0)) {
    return channel + ": field 'dt' is " + std::to_string(t.dt) + ", expected > 0 [s]";
  }
  if (t.attempt < 0) return Count(channel, "attempt", t.attempt, "0 or a re-publication count > 0");
  return Utime(t.utime, channel);
}

std::string CheckNav(const nav_t& n, const std::string& channel) {
  return First({Utime(n.utime, channel), Finite(n.position, 3, channel, "position"),
                Finite(n.rpy, 3, channel, "rpy"),
                Finite(n.linear_velocity, 3, channel, "linear_velocity"),
                Finite(n.angular_velocity, 3, channel, "angular_velocity"),
                std::isfinite(n.altitude) ? "" : NotFinite(channel, "altitude", -1, n.altitude)});
}

std::string CheckWrench(const wrench_t& w, const std::string& channel) {
  return First({Utime(w.utime, channel), Finite(w.force, 3, channel, "force"),
                Finite(w.torque, 3, channel, "torque")});
}

std::string CheckJoints(const joint_state_t& j, const std::string& channel) {
  if (j.num_joints != kNumJoints || static_cast<int>(j.position.size()) != j.num_joints ||
      static_cast<int>(j.velocity.size()) != j.num_joints ||
      static_cast<int>(j.effort.size()) != j.num_joints) {
    return Count(channel, "num_joints", j.num_joints, "4 joints (position, velocity, effort)");
  }
  return First({Utime(j.utime, channel), Finite(j.position, channel, "position"),
                Finite(j.velocity, channel, "velocity"), Finite(j.effort, channel, "effort")});
}

}  // namespace uvms::bus

namespace uvms::bus {
namespace {
std::string Seq(int64_t seq, const std::string& channel) {
  return seq < 0 ? Count(channel, "seq", seq, "a sample counter >= 0") : "";
}
// Every row of a [n][3] array has 3 elements (a decoded message's do; one built by hand may
// not, and the checks and FromMessage read 3 of each).
bool Rows3(const std::vector<std::vector<double>>& v) {
  for (const auto& row : v) {
    if (row.size() != 3) return false;
  }
  return true;
}
}  // namespace

std::string CheckImu(const imu_t& m, const std::string& channel) {
  const int n = m.num_samples;
  if (n < 0 || n > kMaxImuSamplesPerPacket || static_cast<int>(m.sample_utime.size()) != n ||
      static_cast<int>(m.specific_force.size()) != n ||
      static_cast<int>(m.angular_rate.size()) != n || !Rows3(m.specific_force) ||
      !Rows3(m.angular_rate)) {
    return Count(channel, "num_samples", n,
                 "0.." + std::to_string(kMaxImuSamplesPerPacket) +
                     " with arrays of that length (rows of 3)");
  }
  std::string p = First({Utime(m.utime, channel), Seq(m.seq, channel)});
  for (int i = 0; i < n && p.empty(); ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    p = First({m.sample_utime[i] < 0 || m.sample_utime[i] > m.utime ||
                       (i > 0 && m.sample_utime[i] <= m.sample_utime[i - 1])
                   ? Count(channel, "sample_utime" + at, m.sample_utime[i],
                           "increasing sample times <= utime [us]")
                   : "",
               Finite(m.specific_force[i].data(), 3, channel, "specific_force" + at),
               Finite(m.angular_rate[i].data(), 3, channel, "angular_rate" + at)});
  }
  return p;
}

std::string CheckDvl(const dvl_t& m, const std::string& channel) {
  if (m.num_beams != 4 || static_cast<int>(m.beam_range.size()) != 4 ||
      static_cast<int>(m.beam_velocity.size()) != 4 || static_cast<int>(m.beam_valid.size()) != 4) {
    return Count(channel, "num_beams", m.num_beams, "4 beams (range, velocity, valid)");
  }
  return First({Utime(m.utime, channel), Seq(m.seq, channel),
                Finite(m.velocity, 3, channel, "velocity"),
                std::isfinite(m.altitude) ? "" : NotFinite(channel, "altitude", -1, m.altitude),
                Finite(m.beam_range, channel, "beam_range"),
                Finite(m.beam_velocity, channel, "beam_velocity")});
}

std::string CheckDepth(const depth_t& m, const std::string& channel) {
  return First({Utime(m.utime, channel), Seq(m.seq, channel),
                std::isfinite(m.depth) ? "" : NotFinite(channel, "depth", -1, m.depth)});
}

std::string CheckAhrs(const ahrs_t& m, const std::string& channel) {
  return First({Utime(m.utime, channel), Seq(m.seq, channel), Finite(m.rpy, 3, channel, "rpy")});
}

std::string CheckUsbl(const usbl_t& m, const std::string& channel) {
  const int n = m.num_fixes;
  if (n < 0 || n > kMaxUsblFixesPerPacket || static_cast<int>(m.fix_utime.size()) != n ||
      static_cast<int>(m.fix_delivery_utime.size()) != n ||
      static_cast<int>(m.fix_valid.size()) != n || static_cast<int>(m.position.size()) != n ||
      static_cast<int>(m.slant_range.size()) != n || static_cast<int>(m.sigma.size()) != n ||
      !Rows3(m.position)) {
    return Count(channel, "num_fixes", n,
                 "0.." + std::to_string(kMaxUsblFixesPerPacket) +
                     " with arrays of that length (positions of 3)");
  }
  std::string p = First({Utime(m.utime, channel), Seq(m.seq, channel)});
  for (int i = 0; i < n && p.empty(); ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    p = First({m.fix_utime[i] < 0 || m.fix_utime[i] > m.fix_delivery_utime[i] ||
                       m.fix_delivery_utime[i] > m.utime
                   ? Count(channel, "fix_utime" + at, m.fix_utime[i],
                           "0 <= fix_utime <= fix_delivery_utime <= utime [us]")
                   : "",
               Finite(m.position[i].data(), 3, channel, "position" + at),
               std::isfinite(m.slant_range[i]) ? ""
                                               : NotFinite(channel, "slant_range", i, m.slant_range[i]),
               std::isfinite(m.sigma[i]) && m.sigma[i] > 0.0
                   ? ""
                   : channel + ": field 'sigma" + at + "' is " + std::to_string(m.sigma[i]) +
                         ", expected a finite accuracy > 0 [m]"});
  }
  return p;
}

std::string CheckModemPacket(const modem_packet_t& m, const std::string& channel, bool rx,
                             int num_modems) {
  const int n = m.num_frames;
  if (n < 0 || n > kMaxModemFramesPerPacket || static_cast<int>(m.src.size()) != n ||
      static_cast<int>(m.dst.size()) != n || static_cast<int>(m.send_utime.size()) != n ||
      static_cast<int>(m.arrival_utime.size()) != n || static_cast<int>(m.frame_bytes.size()) != n) {
    return Count(channel, "num_frames", n,
                 "0.." + std::to_string(kMaxModemFramesPerPacket) + " with arrays of that length");
  }
  if (m.num_bytes < 0 || m.num_bytes > kMaxModemBytesPerPacket ||
      static_cast<int>(m.data.size()) != m.num_bytes) {
    return Count(channel, "num_bytes", m.num_bytes,
                 "0.." + std::to_string(kMaxModemBytesPerPacket) + " with data of that length");
  }
  std::string p = First({Utime(m.utime, channel),
                         m.seq < 0 ? Count(channel, "seq", m.seq, "a counter >= 0") : "",
                         m.tick < 0 ? Count(channel, "tick", m.tick, "a tick >= 0") : ""});
  int64_t total = 0;
  const std::string modems =
      num_modems > 0 ? "in 0.." + std::to_string(num_modems - 1) : std::string(">= 0");
  for (int i = 0; i < n && p.empty(); ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    const bool src_ok = m.src[i] >= 0 && (num_modems <= 0 || m.src[i] < num_modems);
    const bool dst_ok = m.dst[i] == modem_packet_t::DST_BROADCAST ||
                        (m.dst[i] >= 0 && (num_modems <= 0 || m.dst[i] < num_modems));
    p = First({src_ok ? "" : Count(channel, "src" + at, m.src[i], "a vehicle index " + modems),
               dst_ok ? "" : Count(channel, "dst" + at, m.dst[i],
                                   "-1 (broadcast) or a vehicle index " + modems),
               m.frame_bytes[i] < 1 ? Count(channel, "frame_bytes" + at, m.frame_bytes[i], ">= 1 [bytes]") : "",
               m.send_utime[i] < 0 ? Count(channel, "send_utime" + at, m.send_utime[i], ">= 0 [us]") : "",
               rx && (m.arrival_utime[i] < m.send_utime[i] || m.arrival_utime[i] > m.utime)
                   ? Count(channel, "arrival_utime" + at, m.arrival_utime[i],
                           "send_utime <= arrival_utime <= utime [us]")
                   : ""});
    total += m.frame_bytes[i];
  }
  if (p.empty() && total != m.num_bytes) {
    p = Count(channel, "num_bytes", m.num_bytes, "the sum of frame_bytes (" + std::to_string(total) + ")");
  }
  return p;
}

std::string CheckModemGeometry(const modem_geometry_t& m, const std::string& channel) {
  if (m.num_modems < 1 || m.num_modems > kMaxModems ||
      static_cast<int>(m.position.size()) != m.num_modems || !Rows3(m.position)) {
    return Count(channel, "num_modems", m.num_modems,
                 "1.." + std::to_string(kMaxModems) + " with positions of 3");
  }
  std::string p = First({Utime(m.utime, channel),
                         m.tick < 0 ? Count(channel, "tick", m.tick, "a tick >= 0") : ""});
  for (int i = 0; i < m.num_modems && p.empty(); ++i) {
    p = Finite(m.position[i].data(), 3, channel, "position[" + std::to_string(i) + "]");
  }
  return p;
}

}  // namespace uvms::bus
