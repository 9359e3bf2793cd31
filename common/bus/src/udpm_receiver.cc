#include "uvms/bus/udpm_receiver.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace uvms::bus {
namespace {

// The LCM UDP multicast protocol (link in the header), all fields big-endian:
//   short message: "LC02", sequence number (u32), channel name with its NUL, payload;
//   fragment:      "LC03", sequence number (u32), payload size (u32, the whole message's,
//                  without the channel name), offset of this fragment's data in the payload
//                  (u32), fragment number (u16), number of fragments (u16); fragment 0 then
//                  carries the channel name with its NUL before its data.
constexpr uint32_t kMagicShort = 0x4c433032;
constexpr uint32_t kMagicFragment = 0x4c433033;
constexpr size_t kShortHeader = 8;
constexpr size_t kFragmentHeader = 20;
constexpr size_t kMaxChannel = 63;  // LCM's longest channel name
constexpr size_t kMaxDatagram = 65536;

uint32_t U32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// Length of the NUL-terminated channel name at p (at most kMaxChannel characters within
// `size` bytes), or -1 if there is none.
long ChannelLength(const uint8_t* p, size_t size) {
  const size_t limit = size < kMaxChannel + 1 ? size : kMaxChannel + 1;
  const void* nul = std::memchr(p, 0, limit);
  if (nul == nullptr) return -1;
  const long n = static_cast<const uint8_t*>(nul) - p;
  return n > 0 ? n : -1;
}

int64_t WallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::unique_ptr<UdpmReceiver> UdpmReceiver::Open(const std::string& group, int port,
                                                 std::string* why) {
  auto fail = [&](const std::string& what, int fd) -> std::unique_ptr<UdpmReceiver> {
    if (why != nullptr) *why = what + ": " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return nullptr;
  };
  in_addr addr{};
  if (inet_pton(AF_INET, group.c_str(), &addr) != 1) {
    errno = EINVAL;
    return fail("'" + group + "' is not an IPv4 address", -1);
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail("socket()", -1);
  const int one = 1;
  if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) {
    return fail("setsockopt(SO_REUSEADDR)", fd);
  }
  // Room for a burst (a whole tick of the team and more); the kernel caps it at rmem_max.
  const int rcvbuf = 4 << 20;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(port));
  sa.sin_addr.s_addr = htonl(INADDR_ANY);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) != 0) {
    return fail("bind() to port " + std::to_string(port), fd);
  }
  ip_mreq mreq{};
  mreq.imr_multiaddr = addr;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0) {
    return fail("joining multicast group " + group, fd);
  }
  // Only this group: without it Linux also hands the socket every other group joined on the
  // host on this port (IP_MULTICAST_ALL is on by default).
  const int off = 0;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &off, sizeof(off));
  std::unique_ptr<UdpmReceiver> r(new UdpmReceiver(fd));
  r->buf_.resize(kMaxDatagram);
  return r;
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpmReceiver::Subscribe(const std::string& channel, Handler handler) {
  auto& list = handlers_[channel];
  if (list.empty()) channels_.push_back(channel);
  list.push_back(std::move(handler));
}

int UdpmReceiver::Handle(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms < 0 ? 0 : timeout_ms);
  if (ready < 0) return errno == EINTR ? 0 : -1;
  if (ready == 0) return 0;
  int n = 0;
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t got = ::recvfrom(fd_, buf_.data(), buf_.size(), MSG_DONTWAIT,
                                   reinterpret_cast<sockaddr*>(&from), &len);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) break;
      return n > 0 ? n : -1;
    }
    ++n;
    Datagram(buf_.data(), static_cast<size_t>(got), from, WallMicros());
  }
  return n;
}

void UdpmReceiver::Dispatch(const std::string& channel, const uint8_t* data, uint32_t size,
                            int64_t utime, uint32_t source) {
  const auto it = handlers_.find(channel);
  if (it == handlers_.end()) return;
  if (source_filter_ && !source_filter_(channel, source)) return;
  lcm::ReceiveBuffer rbuf{};
  rbuf.data = const_cast<uint8_t*>(data);
  rbuf.data_size = size;
  rbuf.recv_utime = utime;
  for (const Handler& h : it->second) h(&rbuf, channel);
}

void UdpmReceiver::Datagram(const uint8_t* data, size_t size, const sockaddr_in& from,
                            int64_t utime) {
  if (size < kShortHeader) {
    ++malformed_;
    return;
  }
  const uint32_t magic = U32(data);
  if (magic == kMagicShort) {
    const long n = ChannelLength(data + kShortHeader, size - kShortHeader);
    if (n < 0) {
      ++malformed_;
      return;
    }
    const std::string channel(reinterpret_cast<const char*>(data + kShortHeader),
                              static_cast<size_t>(n));
    const size_t start = kShortHeader + static_cast<size_t>(n) + 1;
    Dispatch(channel, data + start, static_cast<uint32_t>(size - start), utime,
             ntohl(from.sin_addr.s_addr));
    return;
  }
  if (magic != kMagicFragment || size < kFragmentHeader) {
    ++malformed_;
    return;
  }
  const uint32_t seqno = U32(data + 4);
  const uint32_t total = U32(data + 8);
  const uint32_t offset = U32(data + 12);
  const uint16_t number = U16(data + 16);
  const uint16_t count = U16(data + 18);
  if (count == 0 || number >= count || total > kMaxMessage) {
    ++malformed_;
    return;
  }
  const uint8_t* body = data + kFragmentHeader;
  size_t body_size = size - kFragmentHeader;
  std::string channel;
  if (number == 0) {
    const long n = ChannelLength(body, body_size);
    if (n < 0) {
      ++malformed_;
      return;
    }
    channel.assign(reinterpret_cast<const char*>(body), static_cast<size_t>(n));
    body += n + 1;
    body_size -= static_cast<size_t>(n) + 1;
  }
  if (static_cast<uint64_t>(offset) + body_size > total) {
    ++malformed_;
    return;
  }
  const uint64_t sender = (uint64_t{ntohl(from.sin_addr.s_addr)} << 16) | ntohs(from.sin_port);
  auto it = partial_.find(sender);
  if (it != partial_.end() && (it->second.seqno != seqno || it->second.fragments != count ||
                               it->second.total != total)) {
    ++incomplete_;  // a new message of this sender began before the last one was whole
    partial_.erase(it);
    it = partial_.end();
  }
  if (it == partial_.end()) {
    Partial p;
    p.seqno = seqno;
    p.total = total;
    p.fragments = count;
    p.data.resize(total);
    p.have.assign(count, false);
    it = partial_.emplace(sender, std::move(p)).first;
  }
  Partial& p = it->second;
  if (p.have[number]) return;  // a duplicate
  p.have[number] = true;
  ++p.received;
  if (number == 0) {
    p.channel = channel;
    if (handlers_.count(channel) == 0) {  // nobody wants it: count the rest, copy nothing
      p.wanted = false;
      std::vector<uint8_t>().swap(p.data);
    }
  }
  if (p.wanted && body_size > 0) std::memcpy(p.data.data() + offset, body, body_size);
  if (p.received == p.fragments) {
    if (!p.wanted) {
      partial_.erase(it);
      return;
    }
    const Partial whole = std::move(p);
    partial_.erase(it);
    Dispatch(whole.channel, whole.data.data(), static_cast<uint32_t>(whole.data.size()), utime,
             ntohl(from.sin_addr.s_addr));
  }
}

}  // namespace uvms::bus
