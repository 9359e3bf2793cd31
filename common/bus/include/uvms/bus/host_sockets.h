#pragma once
/// The UDP sockets of this host (this network namespace) bound to a port, as the kernel lists
/// them in /proc/net/udp: how many bytes each holds that its process has not read yet, and how
/// many datagrams the kernel dropped for it because its receive buffer was full. Every process
/// on an LCM udpm:// bus has such a socket on the bus's port (LCM's own, or a UdpmReceiver).
///
/// The plant uses it in lockstep to wait for a receiver that falls behind (the logger, when it
/// waits for a core or a disk), instead of letting its socket overflow (plant_main.cc,
/// "receiver backlog"; docs/RELIABILITY.md), and the logger to say at its end whether the
/// kernel dropped anything meant for it.
#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace uvms::bus {

struct HostUdpSocket {
  unsigned long inode = 0;
  long queued_bytes = 0;   ///< rx_queue: bytes received and not yet read (kernel accounting)
  uint64_t drops = 0;      ///< datagrams dropped for this socket (receive buffer full, filters)
};

/// Every IPv4 UDP socket bound to `port` (any address) in this network namespace; empty if
/// /proc/net/udp cannot be read.
std::vector<HostUdpSocket> HostUdpSocketsOnPort(int port);

/// The same for one socket, by inode; false if it is not there.
bool HostUdpSocketByInode(int port, unsigned long inode, HostUdpSocket* out);

/// Lockstep flow control towards the receivers of this host. The plant does not wait for
/// the logger (it is no lockstep client), so a logger that gets no core for a while (a loaded
/// machine, a stalled disk) let its socket overflow and silently lost seconds of the run: at a
/// 5 ms step on a loaded machine, 50 s of SIM_TRUTH. Before each tick, Wait() looks at every
/// other socket on the bus's port (every `check_every` ticks while all are short, every tick
/// once one holds a quarter of the threshold) and, while one holds `threshold_bytes` or more,
/// sleeps until it is below half of that. A socket that does not get below within `give_up_s`
/// (a process that stopped reading) is no longer waited for, and `warn` says so. Only wall time
/// depends on it: the run is the same.
class ReceiverBacklog {
 public:
  /// `own`: inodes of the caller's own sockets on the port (never waited for).
  ReceiverBacklog(int port, std::vector<unsigned long> own, long threshold_bytes, int check_every = 4,
                  double give_up_s = 2.0);

  /// A quarter of the receive buffer the logger gets (4 MiB, capped by net.core.rmem_max).
  static long DefaultThreshold();
  /// For `lcm`'s bus (an instance OpenLcm made, udpm://): its port, this process's own sockets
  /// on it, DefaultThreshold(); nullptr when the bus's port is not known.
  static std::unique_ptr<ReceiverBacklog> For(const lcm::LCM* lcm);

  void Wait(int64_t tick);

  double waited_s() const { return waited_s_; }
  int64_t waits() const { return waits_; }
  std::function<void(const std::string&)> warn;

 private:
  int port_;
  std::vector<unsigned long> own_;
  long threshold_;
  int check_every_;
  double give_up_s_;
  bool close_ = false;  // the last check saw a socket above a quarter of the threshold
  double waited_s_ = 0.0;
  int64_t waits_ = 0;
  std::set<unsigned long> given_up_;
};

}  // namespace uvms::bus
