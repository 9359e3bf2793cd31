#pragma once
/// The receive side of an LCM udpm:// bus, read in the calling thread (Linux).
///
/// LCM's udpm provider reads every datagram in a receive thread of its own, queues it and wakes
/// the thread that calls lcm_handle through a pipe: two thread wake-ups per message before a
/// handler runs. On a virtual machine whose idle cores halt each wake-up costs tens to hundreds
/// of microseconds, and in lockstep (every tick waits for every controller's answer) that was
/// most of the round trip: 90-230 us from a datagram's arrival to its handler in a controller,
/// 130 us in the plant (docs/PERFORMANCE.md). A UdpmReceiver has a socket of its own on the
/// same group and port (SO_REUSEADDR, as every LCM peer), decodes LCM's datagram format
/// itself (short messages and fragmented ones, the LCM UDP multicast protocol:
/// https://lcm-proj.github.io/lcm/content/udp-multicast-protocol.html) and calls the handlers
/// from Handle(), in the calling thread, in arrival order. Publishing stays LCM's
/// (lcm::LCM::publish sends from the caller's thread). Nothing on the bus changes; other
/// processes cannot tell it from an LCM subscriber.
#include <netinet/in.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace uvms::bus {

class UdpmReceiver {
 public:
  using Handler = std::function<void(const lcm::ReceiveBuffer*, const std::string&)>;

  /// Joins `group` (an IPv4 multicast address) on `port`. Returns nullptr and says why in
  /// `why` when the socket cannot be made (nothing else changes then).
  static std::unique_ptr<UdpmReceiver> Open(const std::string& group, int port, std::string* why);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  /// Calls `handler` for every message on `channel` (an exact name, not a regular
  /// expression). Several handlers on one channel are called in the order of subscription.
  void Subscribe(const std::string& channel, Handler handler);
  /// The channels subscribed to, in the order of their first subscription.
  const std::vector<std::string>& channels() const { return channels_; }

  /// Waits at most `timeout_ms` (0: not at all) for a datagram, then reads every datagram
  /// already queued on the socket and calls the handlers of the complete messages among them.
  /// Returns the number of datagrams read (> 0), 0 on timeout, < 0 on a socket error.
  int Handle(int timeout_ms);

  /// Called for every complete message before its handlers with its channel and its sender's
  /// IPv4 address (host byte order); false drops it (a per-channel allowlist of source
  /// addresses, auth.h). Unset: every message is handed on.
  using SourceFilter = std::function<bool(const std::string& channel, uint32_t source)>;
  void SetSourceFilter(SourceFilter filter) { source_filter_ = std::move(filter); }

  /// The socket (for a kernel filter, kernel_filter.h).
  int fd() const { return fd_; }
  /// Datagrams read that were not LCM's (bad magic, truncated header, bad fragment fields):
  /// dropped, as LCM drops them.
  int64_t malformed() const { return malformed_; }
  /// Messages whose fragments did not all arrive before the next message of the same sender
  /// began (dropped, as LCM drops them).
  int64_t incomplete() const { return incomplete_; }

  /// The largest message it reassembles from fragments [bytes]: larger ones are dropped as
  /// malformed (LCM's own limit is the same order: its messages are at most a few MB).
  static constexpr uint32_t kMaxMessage = 64u << 20;

 private:
  explicit UdpmReceiver(int fd) : fd_(fd) {}
  // One datagram from `from`: a short message or a fragment.
  void Datagram(const uint8_t* data, size_t size, const sockaddr_in& from, int64_t utime);
  void Dispatch(const std::string& channel, const uint8_t* data, uint32_t size, int64_t utime,
                uint32_t source);

  struct Partial {           // a fragmented message being reassembled, one per sender
    uint32_t seqno = 0;
    uint32_t total = 0;      // payload size
    bool wanted = true;      // false once fragment 0 names a channel nobody subscribed to
    std::string channel;
    std::vector<uint8_t> data;
    uint16_t fragments = 0;  // in the message
    uint16_t received = 0;   // distinct fragments so far
    std::vector<bool> have;
  };

  int fd_ = -1;
  std::map<std::string, std::vector<Handler>> handlers_;
  SourceFilter source_filter_;
  std::vector<std::string> channels_;
  std::map<uint64_t, Partial> partial_;  // key: sender address and port
  std::vector<uint8_t> buf_;
  int64_t malformed_ = 0;
  int64_t incomplete_ = 0;
};

}  // namespace uvms::bus
