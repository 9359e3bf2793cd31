// uvms_bench_nav: CPU of the navigation filter alone (vehicle_ctrl/nav, no bus), per simulated
// second and per IMU sample, on the nav tests' synthetic vehicle (200 Hz IMU, 10 Hz DVL and
// AHRS, 20 Hz depth, 1 Hz USBL arriving 0.2-0.5 s late), with the late fixes applied at their
// measurement time (the default: the history re-played) and, for comparison, at arrival.
// What uvms_nav costs beyond this is the process and the bus (docs/PERFORMANCE.md). Not a test.
// Usage: uvms_bench_nav [SIMULATED_SECONDS (240)] [REPEATS (5)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "nav/nav_filter_test_generator.h"

namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace uvms::nav;
  using namespace uvms::nav::test;
  const double duration = argc > 1 ? std::atof(argv[1]) : 240.0;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  if (!(duration > 1.0) || repeats < 1) {
    std::fprintf(stderr, "usage: uvms_bench_nav [SIMULATED_SECONDS > 1 (240)] [REPEATS >= 1 (5)]\n");
    return 2;
  }
  ScenarioParams sp;
  sp.duration_s = duration;
  const std::vector<Event> events = GenerateScenario(sp);
  const long imu = std::count_if(events.begin(), events.end(),
                                 [](const Event& e) { return e.kind == Kind::kImu; });
  std::printf("uvms_bench_nav: %.0f s simulated, %zu samples (%ld IMU), best of %d\n", duration,
              events.size(), imu, repeats);
  for (const bool at_arrival : {false, true}) {
    double best = 1e9;
    NavHealth health;
    for (int r = 0; r < repeats; ++r) {
      NavFilterConfig config = TestConfig(sp);
      config.apply_late_fixes_at_arrival = at_arrival;
      NavFilter filter(config);
      const double c0 = CpuSeconds();
      RunEvents(filter, events, [](const Event&) {});
      best = std::min(best, CpuSeconds() - c0);
      health = filter.Health();
    }
    std::printf("  late fixes %-22s CPU %.3f s: %.1f us per simulated second, %.2f us per IMU "
                "sample (%d fixes re-played, %d accepted)\n",
                at_arrival ? "at arrival:" : "at measurement (default):", best,
                1e6 * best / duration, 1e6 * best / static_cast<double>(imu),
                health.late_fixes_replayed, health.usbl.accepted);
  }
  return 0;
}
