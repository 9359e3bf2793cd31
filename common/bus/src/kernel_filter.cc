#include "uvms/bus/kernel_filter.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>

namespace uvms::bus {
namespace {

// LCM's datagram headers (lcm_udpm.c): a short message is "LC02", a 32-bit sequence number,
// the channel name with its NUL, then the payload; a fragment of a long one starts "LC03".
constexpr uint32_t kMagicShort = 0x4c433032;  // "LC02"
// A UDP socket's filter sees the datagram from its UDP header on (8 bytes).
constexpr uint32_t kUdpHeader = 8;
constexpr uint32_t kChannelOffset = kUdpHeader + 8;
constexpr size_t kMaxChannel = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr uint32_t kKeep = 0xffffffffu;

struct Registered {
  int fd = -1;
  unsigned long inode = 0;
  std::string group;
  int port = 0;
};

std::mutex g_mutex;
std::map<const lcm::LCM*, Registered> g_sockets;

sock_filter Stmt(uint16_t code, uint32_t k) { return sock_filter{code, 0, 0, k}; }
sock_filter Jump(uint16_t code, uint32_t k, uint8_t jt, uint8_t jf) {
  return sock_filter{code, jt, jf, k};
}

// Inode and bound port of fd if it is an AF_INET datagram socket, else false.
bool UdpSocket(int fd, unsigned long* inode, int* port) {
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISSOCK(st.st_mode)) return false;
  int type = 0;
  socklen_t len = sizeof(type);
  if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) return false;
  sockaddr_in sa{};
  len = sizeof(sa);
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len) != 0 || sa.sin_family != AF_INET) {
    return false;
  }
  *inode = static_cast<unsigned long>(st.st_ino);
  *port = ntohs(sa.sin_port);
  return true;
}

// fd -> inode of this process's UDP sockets bound to port.
std::map<int, unsigned long> UdpSocketsOnPort(int port) {
  std::map<int, unsigned long> out;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return out;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    unsigned long inode = 0;
    int p = 0;
    if (UdpSocket(static_cast<int>(fd), &inode, &p) && p == port) out[static_cast<int>(fd)] = inode;
  }
  closedir(dir);
  return out;
}

}  // namespace

namespace internal {

std::vector<unsigned long> UdpSocketInodes(int port) {
  std::vector<unsigned long> out;
  for (const auto& [fd, inode] : UdpSocketsOnPort(port)) out.push_back(inode);
  return out;
}

void RegisterUdpmSocket(const lcm::LCM* lcm, const std::string& group, int port,
                        const std::vector<unsigned long>& before) {
  Registered found;
  found.group = group;
  found.port = port;
  int count = 0;
  for (const auto& [fd, inode] : UdpSocketsOnPort(port)) {
    if (std::find(before.begin(), before.end(), inode) != before.end()) continue;
    found.fd = fd;
    found.inode = inode;
    ++count;
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  if (count == 1) {
    g_sockets[lcm] = found;
  } else {
    g_sockets.erase(lcm);  // none or ambiguous: RestrictToChannels will say so
  }
}

}  // namespace internal

std::vector<unsigned char> ChannelFilterProgram(const std::vector<std::string>& channels) {
  if (channels.empty()) return {};
  std::vector<sock_filter> p;
  // Not a short LCM message (a fragment, or not LCM at all): keep it, LCM decides.
  p.push_back(Stmt(BPF_LD | BPF_W | BPF_ABS, kUdpHeader));
  p.push_back(Jump(BPF_JMP | BPF_JEQ | BPF_K, kMagicShort, 1, 0));
  p.push_back(Stmt(BPF_RET | BPF_K, kKeep));
  // One block per channel: compare the name and its NUL in big-endian words, then a half
  // word and a byte for the rest (never a byte past the NUL, so that a datagram with an empty
  // payload is judged too). A mismatch jumps to the next block; a complete match keeps the
  // datagram.
  for (const auto& c : channels) {
    if (c.empty() || c.size() > kMaxChannel || c.find('\0') != std::string::npos) return {};
    std::string name = c;
    name.push_back('\0');
    struct Chunk {
      uint16_t size;  // BPF_W, BPF_H or BPF_B
      uint32_t offset, value;
    };
    std::vector<Chunk> chunks;
    size_t i = 0;
    auto take = [&](size_t n, uint16_t size) {
      uint32_t value = 0;
      for (size_t b = 0; b < n; ++b) value = (value << 8) | static_cast<unsigned char>(name[i + b]);
      chunks.push_back({size, kChannelOffset + static_cast<uint32_t>(i), value});
      i += n;
    };
    while (name.size() - i >= 4) take(4, BPF_W);
    if (name.size() - i >= 2) take(2, BPF_H);
    if (name.size() - i >= 1) take(1, BPF_B);
    const size_t block = 2 + 2 * chunks.size() + 1;
    if (block > 255) return {};
    size_t left = block;  // instructions of this block not yet emitted
    // Too short a datagram for this name: next block (a load past its end would end the
    // program with a drop, whatever the blocks that follow would say).
    p.push_back(Stmt(BPF_LD | BPF_W | BPF_LEN, 0));
    p.push_back(Jump(BPF_JMP | BPF_JGE | BPF_K, kChannelOffset + static_cast<uint32_t>(name.size()), 0,
                     static_cast<uint8_t>(left - 2)));
    left -= 2;
    for (const Chunk& k : chunks) {
      p.push_back(Stmt(BPF_LD | k.size | BPF_ABS, k.offset));
      // On mismatch skip the rest of the block: left - 2 instructions after this jump.
      p.push_back(Jump(BPF_JMP | BPF_JEQ | BPF_K, k.value, 0, static_cast<uint8_t>(left - 2)));
      left -= 2;
    }
    p.push_back(Stmt(BPF_RET | BPF_K, kKeep));
  }
  p.push_back(Stmt(BPF_RET | BPF_K, 0));
  if (p.size() > BPF_MAXINSNS) return {};
  std::vector<unsigned char> bytes(p.size() * sizeof(sock_filter));
  std::memcpy(bytes.data(), p.data(), bytes.size());
  return bytes;
}

namespace {

bool FiltersOff() {
  const char* off = std::getenv("UVMS_BUS_KERNEL_FILTER");
  return off != nullptr && std::string(off) == "0";
}

// The receive socket registered for `lcm`, if it still exists; else why not.
std::string LcmSocket(const lcm::LCM* lcm, Registered* out) {
  Registered r;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    const auto it = g_sockets.find(lcm);
    if (it == g_sockets.end()) {
      return "no receive socket known for this LCM instance (not udpm://, not opened by "
             "OpenLcm, or its socket was not told apart)";
    }
    r = it->second;
  }
  unsigned long inode = 0;
  int port = 0;
  if (!UdpSocket(r.fd, &inode, &port) || inode != r.inode) {
    return "the LCM instance's receive socket is gone";
  }
  *out = r;
  return "";
}

std::string Attach(int fd, std::vector<unsigned char> bytes) {
  sock_fprog prog{};
  prog.len = static_cast<unsigned short>(bytes.size() / sizeof(sock_filter));
  prog.filter = reinterpret_cast<sock_filter*>(bytes.data());
  if (setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof(prog)) != 0) {
    return std::string("setsockopt(SO_ATTACH_FILTER): ") + std::strerror(errno);
  }
  return "";
}

}  // namespace

namespace internal {

bool UdpmEndpoint(const lcm::LCM* lcm, std::string* group, int* port) {
  Registered r;
  if (!LcmSocket(lcm, &r).empty()) return false;
  *group = r.group;
  *port = r.port;
  return true;
}

long QueuedOnLcmSocket(const lcm::LCM* lcm) {
  Registered r;
  if (!LcmSocket(lcm, &r).empty()) return -1;
  int queued = 0;
  if (ioctl(r.fd, FIONREAD, &queued) != 0) return -1;
  return queued;
}

bool LcmSocketInode(const lcm::LCM* lcm, unsigned long* inode, int* port) {
  Registered r;
  if (!LcmSocket(lcm, &r).empty()) return false;
  *inode = r.inode;
  *port = r.port;
  return true;
}

}  // namespace internal

std::string RestrictSocketToChannels(int fd, const std::vector<std::string>& channels) {
  if (FiltersOff()) return "disabled by UVMS_BUS_KERNEL_FILTER=0";
  std::vector<unsigned char> bytes = ChannelFilterProgram(channels);
  if (bytes.empty()) return "the channel list cannot be expressed as a socket filter";
  return Attach(fd, std::move(bytes));
}

std::string RestrictToChannels(lcm::LCM* lcm, const std::vector<std::string>& channels) {
  if (FiltersOff()) return "disabled by UVMS_BUS_KERNEL_FILTER=0";
  Registered r;
  if (std::string why = LcmSocket(lcm, &r); !why.empty()) return why;
  return RestrictSocketToChannels(r.fd, channels);
}

std::string SilenceLcmReceiveSocket(lcm::LCM* lcm) {
  Registered r;
  if (std::string why = LcmSocket(lcm, &r); !why.empty()) return why;
  // Leave the group, and do not take the host's other groups either (Linux hands a socket bound
  // to the wildcard address every group joined on the host unless IP_MULTICAST_ALL is off):
  // the kernel then skips the socket before it copies a datagram for it, which a filter cannot
  // do (a filter runs on the copy).
  const int off = 0;
  ip_mreq mreq{};
  inet_pton(AF_INET, r.group.c_str(), &mreq.imr_multiaddr);
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(r.fd, IPPROTO_IP, IP_MULTICAST_ALL, &off, sizeof(off)) == 0 &&
      setsockopt(r.fd, IPPROTO_IP, IP_DROP_MEMBERSHIP, &mreq, sizeof(mreq)) == 0) {
    return "";
  }
  // Otherwise a filter that drops everything (LCM's receive thread never wakes either).
  const std::string left = std::strerror(errno);
  const sock_filter drop_all = Stmt(BPF_RET | BPF_K, 0);
  std::vector<unsigned char> bytes(sizeof(drop_all));
  std::memcpy(bytes.data(), &drop_all, sizeof(drop_all));
  const std::string why = Attach(r.fd, std::move(bytes));
  return why.empty() ? "" : "leaving the group: " + left + "; " + why;
}

}  // namespace uvms::bus
