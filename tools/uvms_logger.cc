// uvms_logger: records every message of an LCM bus into an LCM log file (the format of
// lcm-logger and lcm-logplayer), without dropping messages when it waits for a core.
//
// Why not lcm-logger: it leaves LCM's dispatch queue at its default of 30 messages per
// subscription, so in a lockstep run at full speed (~16 messages every 3 ms for two vehicles)
// a logger that is not scheduled for a few milliseconds loses every message of a tick or two,
// from the middle of the run, however large the socket buffer (docs/RELIABILITY.md, "The
// log"). This recorder raises that queue to kQueueCapacity messages and writes in the
// dispatching thread; it flushes every 100 ms of wall time and on exit.
//
// Write errors (a full disk): every write is checked. The file only ever holds whole events:
// events are encoded into a buffer and written with write(2); when a write fails (ENOSPC, EIO,
// a short write), the file is truncated back to the end of the last whole event that reached
// it, a SIM_EVENT LOG_WRITE_FAILED (FATAL) names the file, the error and what the log holds, and
// then, by --on-write-error: `stop` (default) the logger exits 6 (run_scenario.sh then ends the
// run); `continue` it records nothing more but keeps running until it is stopped, then exits 6.
//
// Usage: uvms_logger [--lcm-url URL] [--channel REGEX] [--on-write-error stop|continue]
//                    [--stop-with-parent] FILE
// --stop-with-parent (scripts/run_scenario.sh): the end of the process that started it stops
// it as SIGINT does (PR_SET_PDEATHSIG), so that a launcher killed with SIGKILL does not leave
// a logger recording for ever.
// The start-up self-test channels of the processes (LCM_SELF_TEST, UVMS_SELFTEST_*:
// uvms::bus::IsSelfTestChannel) are never recorded, whatever REGEX says: they are no data.
// Stops on SIGINT or SIGTERM, and then first drains the bus: it records until LCM's receive
// socket holds nothing more (FIONREAD on it, kernel_filter.h) and nothing has come for 50 ms,
// at most 20 s (a logger far behind on a busy machine).
// When the run's other processes have already ended (run_scenario.sh stops it last), what they
// sent is all in that socket, so the log ends with the run without a wait for a still file.
// Where the socket cannot be found (not udpm://) it records until 0.3 s pass without a message.
// Then it writes what it holds. Exit codes: 0 after a stop, 2 bad
// arguments or FILE not writable, 3 LCM could not be opened, 6 a write failed (disk full; the
// file holds every whole event written before), 7 the file is whole but the kernel dropped
// datagrams meant for the logger (its receive buffer overflowed: /proc/net/udp's drop count of
// its socket), so the log misses messages; it says how many.
#include <fcntl.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/channels.h"
#include "uvms/bus/events.h"
#include "uvms/bus/host_sockets.h"
#include "uvms/bus/kernel_filter.h"
#include "uvms/bus/lcm_open.h"

namespace {

constexpr const char* kProcess = "uvms_logger";
// Messages LCM may hold for the handler: at ~5000 messages per second of wall time (a
// 16-vehicle lockstep run), 10 s of a stalled logger.
constexpr int kQueueCapacity = 50000;
constexpr uint32_t kSync = 0xEDA1DA01;  // LCM log format: the sync word of every event
constexpr size_t kFlushBytes = 1 << 20;  // write when this much is buffered (or every 100 ms)
constexpr int kWriteFailedExit = 6;
constexpr int kMissedExit = 7;  // the log is whole but misses datagrams the kernel dropped

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

void PutBe(std::string* b, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) b->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

struct Recorder {
  std::string file;
  int fd = -1;
  bool keep_running = false;  // --on-write-error continue
  lcm::LCM* lcm = nullptr;
  long long events = 0;       // events handed to the buffer
  long long written = 0;      // whole events in the file
  long long self_tests = 0;   // self-test messages seen and not recorded
  long long dropped = 0;      // messages not recorded after a write failure
  off_t file_bytes = 0;       // the file's length: the end of its last whole event
  std::string buf;            // encoded events not written yet
  std::vector<size_t> ends;   // the end of each event in buf
  bool failed = false;
  std::string error;
  std::chrono::steady_clock::time_point last_flush = std::chrono::steady_clock::now();

  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (uvms::bus::IsSelfTestChannel(channel)) {
      ++self_tests;
      return;
    }
    if (failed) {
      ++dropped;
      return;
    }
    PutBe(&buf, kSync, 4);
    PutBe(&buf, static_cast<uint64_t>(events), 8);
    PutBe(&buf, static_cast<uint64_t>(rbuf->recv_utime), 8);
    PutBe(&buf, channel.size(), 4);
    PutBe(&buf, rbuf->data_size, 4);
    buf.append(channel);
    buf.append(static_cast<const char*>(rbuf->data), rbuf->data_size);
    ends.push_back(buf.size());
    ++events;
    const auto now = std::chrono::steady_clock::now();
    if (buf.size() >= kFlushBytes || now - last_flush > std::chrono::milliseconds(100)) {
      Flush();
      last_flush = now;
    }
  }

  // Writes the buffer; on a failure keeps the whole events that reached the file and cuts the
  // rest off (false).
  bool Flush() {
    if (failed) return false;
    size_t done = 0;
    while (done < buf.size()) {
      const ssize_t n = ::write(fd, buf.data() + done, buf.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        Fail(done, n < 0 ? errno : ENOSPC);
        return false;
      }
      done += static_cast<size_t>(n);
    }
    file_bytes += static_cast<off_t>(done);
    written += static_cast<long long>(ends.size());
    buf.clear();
    ends.clear();
    return true;
  }

  void Fail(size_t done, int err) {
    failed = true;
    // The whole events among the `done` bytes that reached the file stay; a partial one goes.
    size_t keep = 0, whole = 0;
    for (size_t e : ends) {
      if (e > done) break;
      keep = e;
      ++whole;
    }
    const off_t end = file_bytes + static_cast<off_t>(keep);
    std::string cut;
    if (::ftruncate(fd, end) != 0) {
      cut = std::string("; could not cut off the partial event (ftruncate: ") + std::strerror(errno) + ")";
    }
    file_bytes = end;
    written += static_cast<long long>(whole);
    dropped += static_cast<long long>(ends.size() - whole);
    buf.clear();
    ends.clear();
    error = file + ": write failed after " + std::to_string(file_bytes) + " bytes: " +
            std::strerror(err) + "; the log holds " + std::to_string(written) +
            " whole events (0.." + std::to_string(written - 1) + ")" + cut + "; " +
            (keep_running ? "the run goes on without a log (--on-write-error continue)"
                          : "stopping the run (--on-write-error stop)");
    std::fprintf(stderr, "%s: error: %s\n", kProcess, error.c_str());
    uvms::bus::PublishEvent(lcm, 0, uvms::bus::kSeverityFatal, kProcess, "LOG_WRITE_FAILED", "", error);
  }
};

void Usage(std::FILE* out) {
  std::fprintf(out,
               "usage: %s [--lcm-url URL] [--channel REGEX] [--on-write-error stop|continue]\n"
               "       [--stop-with-parent] FILE\n"
               "Records every message of the bus (or those whose channel matches REGEX) into the\n"
               "LCM log FILE (lcm-logplayer plays it). Stops on SIGINT or SIGTERM.\n"
               "Not recorded: the start-up self-test channels LCM_SELF_TEST and UVMS_SELFTEST_*\n"
               "(every process sends one when it opens the bus; they are no data).\n"
               "A failed write (disk full): FILE keeps every whole event written before, a SIM_EVENT\n"
               "LOG_WRITE_FAILED says so; `stop` (default) exits 6 at once, `continue` records\n"
               "nothing more and exits 6 when stopped.\n"
               "--stop-with-parent: stop (as on SIGINT) when the process that started it ends.\n",
               kProcess);
}

}  // namespace

int main(int argc, char** argv) {
  const pid_t parent = ::getppid();  // before anything else: --stop-with-parent
  std::string url = uvms::bus::DefaultLcmUrl(), channel = ".*", file, on_error = "stop";
  bool stop_with_parent = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--stop-with-parent") {
      stop_with_parent = true;
      continue;
    }
    if ((a == "--lcm-url" || a == "--channel" || a == "--on-write-error") && i + 1 < argc) {
      (a == "--lcm-url" ? url : a == "--channel" ? channel : on_error) = argv[++i];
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
  if (on_error != "stop" && on_error != "continue") {
    std::fprintf(stderr, "%s: error: --on-write-error expects stop or continue, got '%s'\n", kProcess,
                 on_error.c_str());
    return 2;
  }
  if (file.empty()) {
    std::fprintf(stderr, "%s: error: no output FILE given\n", kProcess);
    Usage(stderr);
    return 2;
  }
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    std::fprintf(stderr, "%s: error: cannot open %s for writing: %s; give a writable path\n", kProcess,
                 file.c_str(), std::strerror(errno));
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  if (stop_with_parent) {
    // The parent may have ended before the request: then stop at once (the same as its signal).
    if (::prctl(PR_SET_PDEATHSIG, SIGINT) != 0) {
      std::fprintf(stderr, "%s: warning: --stop-with-parent: prctl: %s; not stopped with its parent\n",
                   kProcess, std::strerror(errno));
    } else if (::getppid() != parent) {
      std::raise(SIGINT);
    }
  }
  std::unique_ptr<lcm::LCM> lcm = uvms::bus::OpenLcmOrExit(url, kProcess);
  Recorder rec;
  rec.file = file;
  rec.fd = fd;
  rec.keep_running = on_error == "continue";
  rec.lcm = lcm.get();
  lcm::Subscription* sub = lcm->subscribe(channel, &Recorder::Handle, &rec);
  sub->setQueueCapacity(kQueueCapacity);
  std::fprintf(stderr, "%s: recording %s into %s\n", kProcess, url.c_str(), file.c_str());
  while (!g_stop && (!rec.failed || rec.keep_running)) {
    lcm->handleTimeout(100);
    if (std::chrono::steady_clock::now() - rec.last_flush > std::chrono::milliseconds(100)) {
      rec.Flush();
      rec.last_flush = std::chrono::steady_clock::now();
    }
  }
  // Drain: take what LCM holds and what its socket still holds, then write it.
  const auto drain_start = std::chrono::steady_clock::now();
  auto quiet_since = drain_start;
  while (!rec.failed && std::chrono::steady_clock::now() - drain_start < std::chrono::seconds(20)) {
    if (lcm->handleTimeout(0) > 0) {
      quiet_since = std::chrono::steady_clock::now();
      continue;
    }
    const long queued = uvms::bus::internal::QueuedOnLcmSocket(lcm.get());
    if (queued == 0) {
      // The socket is empty. LCM's receive thread may still hold a datagram it has read but
      // not queued (on a busy machine it can wait for a core): done once nothing has come for
      // 50 ms with the socket empty.
      if (lcm->handleTimeout(10) > 0) {
        quiet_since = std::chrono::steady_clock::now();
        continue;
      }
      if (std::chrono::steady_clock::now() - quiet_since >= std::chrono::milliseconds(50)) break;
      continue;
    }
    if (queued < 0 && std::chrono::steady_clock::now() - quiet_since > std::chrono::milliseconds(300)) {
      break;
    }
    if (lcm->handleTimeout(10) > 0) quiet_since = std::chrono::steady_clock::now();
  }
  rec.Flush();
  if (::fsync(fd) != 0 && !rec.failed && errno != EINVAL && errno != EROFS) {
    std::fprintf(stderr, "%s: error: %s: fsync: %s\n", kProcess, file.c_str(), std::strerror(errno));
  }
  if (::close(fd) != 0 && !rec.failed) {
    std::fprintf(stderr, "%s: error: %s: close: %s\n", kProcess, file.c_str(), std::strerror(errno));
    return kWriteFailedExit;
  }
  std::fprintf(stderr, "%s: %lld events written to %s (%lld self-test messages not recorded)", kProcess,
               rec.written, file.c_str(), rec.self_tests);
  if (rec.failed) std::fprintf(stderr, "; %lld messages not recorded after the write failure", rec.dropped);
  std::fprintf(stderr, "\n");
  if (rec.failed) return kWriteFailedExit;
  // Datagrams the kernel dropped for this logger (its receive buffer was full: it did not get
  // a core for long enough, and nothing made the publishers wait): the log misses them.
  unsigned long inode = 0;
  int port = 0;
  uvms::bus::HostUdpSocket sock;
  if (uvms::bus::internal::LcmSocketInode(lcm.get(), &inode, &port) &&
      uvms::bus::HostUdpSocketByInode(port, inode, &sock) && sock.drops > 0) {
    std::fprintf(stderr,
                 "%s: error: the kernel dropped %llu datagram(s) meant for this logger (its receive buffer "
                 "was full): %s misses messages. The logger did not get a core for long enough; in "
                 "lockstep uvms_plant waits for it (its receiver backlog wait) unless started with "
                 "--receiver-wait off; otherwise run on a less loaded machine\n",
                 kProcess, static_cast<unsigned long long>(sock.drops), file.c_str());
    return kMissedExit;
  }
  return 0;
}
