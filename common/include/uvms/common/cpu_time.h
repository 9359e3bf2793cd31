#pragma once
/// CPU time of this process (user + system) [s], for the processes' end-of-run figures only
/// (benchmarks; never for control).
#include <sys/resource.h>

namespace uvms::common {

inline double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace uvms::common
