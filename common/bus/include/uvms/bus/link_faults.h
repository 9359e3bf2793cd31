#pragma once
/// A test option of the bus layer: a lossy, slow link on the receive side of one process.
///
/// Set in the environment of a process (every uvms_plant and uvms_ctrl reads it):
///   UVMS_BUS_DROP=F      drop each received datagram with probability F (0 <= F < 1)
///   UVMS_BUS_DELAY_MS=D  deliver each received datagram D ms of wall time late (D >= 0)
///   UVMS_BUS_SEED=N      seed of the drop generator (default 1); each process mixes in its
///                        own name, so processes drop independently
/// Unset or 0: the link is perfect and adds nothing to the normal LCM path.
/// docs/RELIABILITY.md, section "Lossy bus", says what the lockstep protocol recovers.
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "uvms/bus/auth.h"
#include "uvms/bus/udpm_receiver.h"

namespace uvms::bus {

struct LinkFaultConfig {
  double drop = 0.0;      ///< probability of dropping a received datagram [-]
  double delay_s = 0.0;   ///< wall-clock delay of every delivered datagram [s]
  uint64_t seed = 1;      ///< seed of the drop generator
  bool active() const { return drop > 0.0 || delay_s > 0.0; }
};

/// Reads UVMS_BUS_DROP, UVMS_BUS_DELAY_MS, UVMS_BUS_SEED.
/// @throws std::invalid_argument naming the variable, its value and what is expected.
LinkFaultConfig LinkFaultConfigFromEnv();

/// The receive side of one process's LCM instance, with the faults of LinkFaultConfig.
/// Subscribe through it and handle through it (HandleTimeout in place of lcm->handleTimeout).
/// By default the datagrams come through LCM's own receive path (its receive thread and
/// lcm_handle); after ReceiveInline() they come through a UdpmReceiver of the link's own, read
/// in the thread that calls HandleTimeout (udpm_receiver.h says why).
class FaultyLink {
 public:
  using Deliver = std::function<void(const lcm::ReceiveBuffer*, const std::string&)>;

  /// `salt` (e.g. the process's name) is mixed into the seed.
  FaultyLink(lcm::LCM* lcm, LinkFaultConfig config, const std::string& salt);
  /// Unsubscribes what it subscribed on the LCM instance (which must still exist).
  ~FaultyLink();
  FaultyLink(const FaultyLink&) = delete;
  FaultyLink& operator=(const FaultyLink&) = delete;

  /// As lcm::LCM::subscribe with a raw handler method: the datagram undecoded, for the caller
  /// to decode and check with validate.h (LCM's typed decode allocates whatever array counts a
  /// datagram declares, so there is no typed variant). `channel` is an exact name.
  template <class Handler>
  void Subscribe(const std::string& channel,
                 void (Handler::*method)(const lcm::ReceiveBuffer*, const std::string&),
                 Handler* handler) {
    Subscribe(channel, Deliver([method, handler](const lcm::ReceiveBuffer* rbuf,
                                                  const std::string& ch) {
                (handler->*method)(rbuf, ch);
              }));
  }
  void Subscribe(const std::string& channel, Deliver deliver);

  /// As lcm::LCM::handleTimeout(ms): waits at most `ms` for a datagram and delivers what is
  /// due (delayed datagrams included). Returns > 0 if something was delivered or dropped,
  /// 0 on timeout, < 0 on an error of the bus.
  int HandleTimeout(int ms);

  /// For a process in which this link is the only receiver on its LCM instance (uvms_ctrl,
  /// uvms_plant; every subscription is made, and handled, through it): from now on the link
  /// reads the bus itself (a UdpmReceiver on the instance's group and port, read in the thread
  /// that calls HandleTimeout), its socket keeps only the subscribed channels (a kernel filter,
  /// kernel_filter.h), and the instance's own receive socket leaves the group, so that the
  /// kernel no longer copies datagrams for it and LCM's receive thread never wakes. Subscriptions made later go to the new path too. Returns ""
  /// when all that is done or when the instance is not a udpm:// one that OpenLcm made (there is
  /// nothing to do then); otherwise a note of what could not be done (the link then keeps
  /// receiving, through whichever path works). UVMS_BUS_INLINE_RECEIVE=0 in the environment
  /// keeps LCM's receive path (with the kernel filter on its socket);
  /// UVMS_BUS_KERNEL_FILTER=0 leaves out the filters (for comparisons: the same binaries).
  std::string ReceiveInline();
  /// True once ReceiveInline() has switched to the link's own socket.
  bool inline_receive() const { return receiver_ != nullptr; }

  /// The channels subscribed to, in the order of subscription.
  std::vector<std::string> channels() const;

  /// Bus checks (auth.h): with authentication on (ProcessBusAuth) every message is verified
  /// before the faults, and its handlers get the payload without the trailer; one that fails is
  /// dropped, counted (ProcessBusDrops) and reported (SIM_EVENT BUS_AUTH_DROP, at most one per
  /// channel and reason per second, and on stderr). With a source allowlist
  /// (ProcessSourceAllowlist) a message on a listed channel from another address is dropped
  /// the same way; on LCM's receive path, which does not give the address, every message on a
  /// listed channel is dropped (ReceiveInline says so).
  int64_t auth_dropped() const { return auth_dropped_; }

  const LinkFaultConfig& config() const { return config_; }
  int64_t received() const { return received_; }
  int64_t dropped() const { return dropped_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Tap {
    FaultyLink* link;
    std::string channel;
    Deliver deliver;
    lcm::Subscription* sub = nullptr;  // on the LCM instance (nullptr once inline)
    BusAuth::ReceiveState auth;        // what this subscription has accepted (auth.h)
    void OnRaw(const lcm::ReceiveBuffer* rbuf, const std::string& ch) {
      link->OnRaw(*this, rbuf, ch);
    }
  };
  struct Delayed {
    Clock::time_point due;
    const Tap* tap;
    std::string channel;
    std::vector<uint8_t> data;
    int64_t recv_utime;
  };
  void OnRaw(Tap& tap, const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void Refuse(const std::string& channel, AuthDrop reason, const std::string& sender,
              uint32_t source);
  void SubscribeInline(Tap* tap);  // the tap's channel on receiver_
  int DeliverDue();
  int Wait(int ms);  // one wait on the current path

  lcm::LCM* lcm_;
  LinkFaultConfig config_;
  std::mt19937_64 rng_;
  std::vector<std::unique_ptr<Tap>> taps_;
  std::unique_ptr<UdpmReceiver> receiver_;
  std::deque<Delayed> queue_;  // in arrival order; one delay for all, so also in due order
  int64_t received_ = 0;
  int64_t dropped_ = 0;
  int64_t auth_dropped_ = 0;
  std::string source_;  // the salt: `source` of its SIM_EVENTs when authentication is off
  bool touched_ = false;  // a datagram was dropped or queued during the last wait
};

}  // namespace uvms::bus
