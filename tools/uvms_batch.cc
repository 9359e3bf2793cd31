// uvms_batch: runs a command as a batch process of a lockstep run: scheduling policy
// SCHED_BATCH with a long time slice (the fair class's custom slice, sched_attr.sched_runtime,
// Linux 6.12 and later), then execs it.
//
// Why: in lockstep on one core (run_scenario.sh's `--affinity shared`) the plant publishes a
// tick's sensors and then the tick, and each controller (and uvms_nav) needs all of them before
// it can answer. Under the default policy each datagram woke its receiver and, the plant having
// used its slice on the physics step, the receiver took the core at once: about 10 preemptions
// of the plant and 3-4 wake-ups of each controller per tick, two context switches each, for
// messages that could only be used together. A SCHED_BATCH task does not preempt on wake-up,
// and the long slice keeps the plant from being preempted in the middle of its burst, so each
// process runs until it waits: measured on paper_4uvms (240 s, 2400 ticks), the plant's
// involuntary switches 25 000 -> 560 and each controller's wake-ups 3.2-3.8 -> 1.0 per tick
// (docs/PERFORMANCE.md). The order of the messages and so the run are unchanged (a lockstep
// run does not depend on the scheduling); only real-time runs must not use it (their ticks are
// paced to the wall clock and want the prompt wake-ups).
//
// Usage: uvms_batch [--slice-ms MS] COMMAND [ARGS...]   (MS default 20, 0.1..100)
// Where the kernel has no custom slice it falls back to SCHED_BATCH alone, and where that is
// refused too it runs COMMAND unchanged (each said once on stderr); it never fails the run.
// Exit codes: those of COMMAND; 2 bad arguments; 127 COMMAND cannot be run.
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

// struct sched_attr of sched_setattr(2) (glibc 2.36 has no wrapper).
struct SchedAttr {
  uint32_t size;
  uint32_t sched_policy;
  uint64_t sched_flags;
  int32_t sched_nice;
  uint32_t sched_priority;
  uint64_t sched_runtime;  // SCHED_OTHER/BATCH since Linux 6.12: the slice [ns]
  uint64_t sched_deadline;
  uint64_t sched_period;
  uint32_t sched_util_min;
  uint32_t sched_util_max;
};

int Usage(const char* why) {
  std::fprintf(stderr,
               "uvms_batch: error: %s\nusage: uvms_batch [--slice-ms MS] COMMAND [ARGS...]  "
               "(MS in [0.1, 100], default 20)\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  double slice_ms = 20.0;
  int first = 1;
  if (first < argc && std::string(argv[first]) == "--slice-ms") {
    if (first + 1 >= argc) return Usage("--slice-ms needs a value");
    char* end = nullptr;
    slice_ms = std::strtod(argv[first + 1], &end);
    if (end == argv[first + 1] || *end != '\0' || !(slice_ms >= 0.1 && slice_ms <= 100.0)) {
      return Usage((std::string("--slice-ms '") + argv[first + 1] + "': expected milliseconds in [0.1, 100]").c_str());
    }
    first += 2;
  }
  if (first < argc && std::string(argv[first]) == "--") ++first;
  if (first >= argc) return Usage("no COMMAND");

  SchedAttr attr{};
  attr.size = sizeof(attr);
  attr.sched_policy = SCHED_BATCH;
  attr.sched_runtime = static_cast<uint64_t>(slice_ms * 1e6);
  if (syscall(SYS_sched_setattr, 0, &attr, 0) != 0) {
    const int err = errno;
    sched_param p{};
    if (sched_setscheduler(0, SCHED_BATCH, &p) == 0) {
      std::fprintf(stderr, "uvms_batch: note: no custom time slice (sched_setattr: %s); SCHED_BATCH only\n",
                   std::strerror(err));
    } else {
      std::fprintf(stderr, "uvms_batch: note: SCHED_BATCH refused (%s); running with the default policy\n",
                   std::strerror(errno));
    }
  }
  execvp(argv[first], argv + first);
  std::fprintf(stderr, "uvms_batch: error: cannot run %s: %s\n", argv[first], std::strerror(errno));
  return 127;
}
