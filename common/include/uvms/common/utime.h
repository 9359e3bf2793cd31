#pragma once
/// Simulation time on the bus: every message's `utime` is simulation seconds in microseconds.
#include <cmath>
#include <cstdint>

namespace uvms {

/// Microseconds from seconds, rounded to the nearest.
inline int64_t ToUtime(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }
/// Seconds from microseconds.
inline double FromUtime(int64_t utime) { return static_cast<double>(utime) * 1e-6; }

}  // namespace uvms
