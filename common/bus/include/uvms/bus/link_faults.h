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
class FaultyLink {
 public:
  /// `salt` (e.g. the process's name) is mixed into the seed.
  FaultyLink(lcm::LCM* lcm, LinkFaultConfig config, const std::string& salt);
  FaultyLink(const FaultyLink&) = delete;
  FaultyLink& operator=(const FaultyLink&) = delete;

  /// As lcm::LCM::subscribe with a raw handler method: the datagram undecoded, for the caller
  /// to decode and check with validate.h (LCM's typed decode allocates whatever array counts a
  /// datagram declares, so there is no typed variant).
  template <class Handler>
  lcm::Subscription* Subscribe(const std::string& channel,
                               void (Handler::*method)(const lcm::ReceiveBuffer*,
                                                       const std::string&),
                               Handler* handler) {
    if (!config_.active()) return lcm_->subscribe(channel, method, handler);
    auto deliver = [method, handler](const lcm::ReceiveBuffer* rbuf, const std::string& ch) {
      (handler->*method)(rbuf, ch);
    };
    taps_.push_back(std::make_unique<Tap>(Tap{this, std::move(deliver)}));
    return lcm_->subscribe(channel, &Tap::OnRaw, taps_.back().get());
  }

  /// As lcm::LCM::handleTimeout(ms): waits at most `ms` for a datagram and delivers what is
  /// due (delayed datagrams included). Returns > 0 if something was delivered or dropped,
  /// 0 on timeout, < 0 on an LCM error.
  int HandleTimeout(int ms);

  const LinkFaultConfig& config() const { return config_; }
  int64_t received() const { return received_; }
  int64_t dropped() const { return dropped_; }

 private:
  using Clock = std::chrono::steady_clock;
  using Deliver = std::function<void(const lcm::ReceiveBuffer*, const std::string&)>;
  struct Tap {
    FaultyLink* link;
    Deliver deliver;
    void OnRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      link->OnRaw(*this, rbuf, channel);
    }
  };
  struct Delayed {
    Clock::time_point due;
    const Tap* tap;
    std::string channel;
    std::vector<uint8_t> data;
    int64_t recv_utime;
  };
  void OnRaw(const Tap& tap, const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  int DeliverDue();

  lcm::LCM* lcm_;
  LinkFaultConfig config_;
  std::mt19937_64 rng_;
  std::vector<std::unique_ptr<Tap>> taps_;
  std::deque<Delayed> queue_;  // in arrival order; one delay for all, so also in due order
  int64_t received_ = 0;
  int64_t dropped_ = 0;
  bool touched_ = false;  // a datagram was dropped or queued during the last lcm handle call
};

}  // namespace uvms::bus
