#pragma once
/// @file
/// CPU time of this process or thread [s], for the figures the programs print (POSIX; header
/// only). Never used for control or physics.
#include <sys/resource.h>
#include <time.h>

namespace uvms::cpu {

/// Seconds of CPU on the POSIX clock `id` (CLOCK_THREAD_CPUTIME_ID, CLOCK_PROCESS_CPUTIME_ID).
inline double ClockSeconds(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// User + system CPU seconds of this thread.
inline double ThreadSeconds() { return ClockSeconds(CLOCK_THREAD_CPUTIME_ID); }

/// User + system CPU seconds of this process, all threads (getrusage, as `time` reports).
inline double ProcessSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace uvms::cpu
