// uvms_logger: records every message of an LCM bus into an LCM log file (the format of
// lcm-logger and lcm-logplayer), without dropping messages when it waits for a core.
//
// Why not lcm-logger: it leaves LCM's dispatch queue at its default of 30 messages per
// subscription, so in a lockstep run at full speed (~16 messages every 3 ms for two vehicles)
// a logger that is not scheduled for a few milliseconds loses every message of a tick or two,
// from the middle of the run, however large the socket buffer (docs/RELIABILITY.md, "The
// log"). This recorder raises that queue to kQueueCapacity messages and writes in the
// dispatching thread (buffered stdio); it flushes every 100 ms of wall time and on exit.
//
// Usage: uvms_logger [--lcm-url URL] [--channel REGEX] FILE
// The start-up self-test channels of the processes (LCM_SELF_TEST, UVMS_SELFTEST_*:
// uvms::bus::IsSelfTestChannel) are never recorded, whatever REGEX says: they are no data.
// Stops on SIGINT or SIGTERM and then writes what it holds. Exit codes: 0 after a stop, 2 bad
// arguments or FILE not writable, 3 LCM could not be opened, 1 a write failed (disk full).
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/lcm_open.h"

namespace {

constexpr const char* kProcess = "uvms_logger";
// Messages LCM may hold for the handler: at ~5000 messages per second of wall time (a
// 16-vehicle lockstep run), 10 s of a stalled logger.
constexpr int kQueueCapacity = 50000;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Recorder {
  lcm::LogFile* log = nullptr;
  long long events = 0;
  long long self_tests = 0;  // self-test messages seen and not recorded
  bool failed = false;
  std::chrono::steady_clock::time_point last_flush = std::chrono::steady_clock::now();

  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (uvms::bus::IsSelfTestChannel(channel)) {
      ++self_tests;
      return;
    }
    lcm::LogEvent e;
    e.eventnum = events;
    e.timestamp = rbuf->recv_utime;
    e.channel = channel;
    e.datalen = static_cast<int32_t>(rbuf->data_size);
    e.data = rbuf->data;
    if (log->writeEvent(&e) != 0) {
      if (!failed) std::fprintf(stderr, "%s: error: writing event %lld: %s\n", kProcess, events, std::strerror(errno));
      failed = true;
      return;
    }
    ++events;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_flush > std::chrono::milliseconds(100)) {
      std::fflush(log->getFilePtr());
      last_flush = now;
    }
  }
};

void Usage(std::FILE* out) {
  std::fprintf(out,
               "usage: %s [--lcm-url URL] [--channel REGEX] FILE\n"
               "Records every message of the bus (or those whose channel matches REGEX) into the\n"
               "LCM log FILE (lcm-logplayer plays it). Stops on SIGINT or SIGTERM.\n"
               "Not recorded: the start-up self-test channels LCM_SELF_TEST and UVMS_SELFTEST_*\n"
               "(every process sends one when it opens the bus; they are no data).\n",
               kProcess);
}

}  // namespace

int main(int argc, char** argv) {
  std::string url = uvms::bus::DefaultLcmUrl(), channel = ".*", file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--lcm-url" || a == "--channel") && i + 1 < argc) {
      (a == "--lcm-url" ? url : channel) = argv[++i];
    } else if (a.rfind("--lcm-url=", 0) == 0) {
      url = a.substr(10);
    } else if (a == "-h" || a == "--help") {
      Usage(stdout);
      return 0;
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "%s: error: unexpected argument '%s'\n", kProcess, a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (file.empty()) {
    std::fprintf(stderr, "%s: error: no output FILE given\n", kProcess);
    Usage(stderr);
    return 2;
  }
  lcm::LogFile log(file, "w");
  if (!log.good()) {
    std::fprintf(stderr, "%s: error: cannot open %s for writing: %s; give a writable path\n", kProcess,
                 file.c_str(), std::strerror(errno));
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::unique_ptr<lcm::LCM> lcm = uvms::bus::OpenLcmOrExit(url, kProcess);
  Recorder rec;
  rec.log = &log;
  lcm::Subscription* sub = lcm->subscribe(channel, &Recorder::Handle, &rec);
  sub->setQueueCapacity(kQueueCapacity);
  std::fprintf(stderr, "%s: recording %s into %s\n", kProcess, url.c_str(), file.c_str());
  while (!g_stop && !rec.failed) lcm->handleTimeout(100);
  // Take what LCM still holds, then close.
  while (!rec.failed && lcm->handleTimeout(0) > 0) {
  }
  std::fflush(log.getFilePtr());
  std::fprintf(stderr, "%s: %lld events written to %s (%lld self-test messages not recorded)\n",
               kProcess, rec.events, file.c_str(), rec.self_tests);
  return rec.failed ? 1 : 0;
}
