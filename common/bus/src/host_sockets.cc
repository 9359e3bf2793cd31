#include "uvms/bus/host_sockets.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "uvms/bus/kernel_filter.h"

namespace uvms::bus {

std::vector<HostUdpSocket> HostUdpSocketsOnPort(int port) {
  std::vector<HostUdpSocket> out;
  std::FILE* f = std::fopen("/proc/net/udp", "r");
  if (f == nullptr) return out;
  char line[512];
  bool header = true;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (header) {  // "sl local_address rem_address st tx_queue rx_queue ... inode ref pointer drops"
      header = false;
      continue;
    }
    unsigned int local_addr = 0, local_port = 0, rem_addr = 0, rem_port = 0, state = 0;
    unsigned long tx = 0, rx = 0, inode = 0;
    unsigned long long drops = 0;
    int sl = 0;
    // sl: local:port rem:port st tx:rx tr:when retr uid timeout inode ref pointer drops
    unsigned int tr = 0, uid = 0;
    unsigned long when = 0, retr = 0, timeout = 0;
    int ref = 0;
    unsigned long long pointer = 0;
    const int n = std::sscanf(line, " %d: %X:%X %X:%X %X %lX:%lX %X:%lX %lX %u %lu %lu %d %llX %llu", &sl,
                              &local_addr, &local_port, &rem_addr, &rem_port, &state, &tx, &rx, &tr, &when,
                              &retr, &uid, &timeout, &inode, &ref, &pointer, &drops);
    if (n < 17 || static_cast<int>(local_port) != port) continue;
    HostUdpSocket s;
    s.inode = inode;
    s.queued_bytes = static_cast<long>(rx);
    s.drops = drops;
    out.push_back(s);
  }
  std::fclose(f);
  return out;
}

bool HostUdpSocketByInode(int port, unsigned long inode, HostUdpSocket* out) {
  for (const HostUdpSocket& s : HostUdpSocketsOnPort(port)) {
    if (s.inode == inode) {
      *out = s;
      return true;
    }
  }
  return false;
}

ReceiverBacklog::ReceiverBacklog(int port, std::vector<unsigned long> own, long threshold_bytes, int check_every,
                                 double give_up_s)
    : port_(port), own_(std::move(own)), threshold_(threshold_bytes), check_every_(std::max(1, check_every)),
      give_up_s_(give_up_s) {}

std::unique_ptr<ReceiverBacklog> ReceiverBacklog::For(const lcm::LCM* lcm) {
  std::string group;
  int port = 0;
  if (!internal::UdpmEndpoint(lcm, &group, &port)) return nullptr;
  return std::make_unique<ReceiverBacklog>(port, internal::UdpSocketInodes(port), DefaultThreshold());
}

long ReceiverBacklog::DefaultThreshold() {
  long rmem_max = 212992;
  if (std::FILE* f = std::fopen("/proc/sys/net/core/rmem_max", "r")) {
    long v = 0;
    if (std::fscanf(f, "%ld", &v) == 1 && v > 0) rmem_max = v;
    std::fclose(f);
  }
  return std::min(rmem_max, 4L << 20) / 4;
}

void ReceiverBacklog::Wait(int64_t tick) {
  if (!close_ && tick % check_every_ != 0) return;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  bool waited = false;
  for (;;) {
    long worst = 0;
    unsigned long worst_inode = 0;
    for (const HostUdpSocket& s : HostUdpSocketsOnPort(port_)) {
      if (std::find(own_.begin(), own_.end(), s.inode) != own_.end() || given_up_.count(s.inode)) continue;
      if (s.queued_bytes > worst) {
        worst = s.queued_bytes;
        worst_inode = s.inode;
      }
    }
    // Above the threshold: wait; once waiting, until below half of it.
    const bool behind = waited ? worst >= threshold_ / 2 : worst >= threshold_;
    if (!behind) {
      close_ = worst >= threshold_ / 4;
      break;
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (s > give_up_s_) {
      given_up_.insert(worst_inode);
      if (warn) {
        warn("a receiver on this host has held " + std::to_string(worst) + " unread bytes for " +
             std::to_string(give_up_s_) + " s (socket inode " + std::to_string(worst_inode) +
             ", /proc/net/udp): not waiting for it any more; it will miss messages");
      }
      continue;
    }
    if (!waited) ++waits_;
    waited = true;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  if (waited) waited_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace uvms::bus
