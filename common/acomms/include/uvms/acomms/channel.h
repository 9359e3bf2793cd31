#pragma once
/// The water between the acoustic modems of a team (docs/COMMS.md): a pure, seeded model of a
/// shared underwater acoustic channel. No LCM, no clock, no files: time is simulation time in
/// microseconds, handed in by the caller.
///
/// A frame handed to modem s at t_hand starts to go out when the modem is free (frames queue
/// in order; a modem sends one frame at a time): t_send = max(t_hand, busy_until_s). It lasts
/// its airtime  T_air = overhead_s + 8 (header_bytes + payload bytes) / bit_rate_bps.
/// At every other modem r it is received over [t_send + d_sr / c, t_send + d_sr / c + T_air],
/// d_sr the range between the two modems at t_send (the caller's positions) and c the speed of
/// sound; it is delivered at the end of that interval (its last bit) unless
///  - another reception at r overlaps it in time (a collision: both are lost),
///  - r itself transmits during it (half duplex: a modem that sends cannot hear),
///  - it ends inside a configured outage (ChannelConfig::outages),
///  - the draw of its link says it is lost: p_loss = 1 - (1 - loss_rate) (1 - p_range(d_sr)),
///    p_range(d) = 1 / (1 + exp(-(d - max_range_m) / range_loss_width_m)), a logistic that is
///    1/2 at the modem's stated maximum range and negligible well inside it.
/// One uniform draw per (frame, receiver) from the link's own stream (seed, src, receiver)
/// (uvms::random::Gaussian seeded with MixSeed), in the order frames are transmitted and
/// receivers are numbered, whether or not the reception collides: the same inputs give the same
/// deliveries, byte for byte.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uvms/common/utime.h"
#include "uvms/common/random.h"

namespace uvms::acomms {

/// One modem model (config/params/modem_*.yaml).
struct ModemSpec {
  std::string name = "modem";
  double bit_rate_bps = 640.0;     ///< payload bit rate [bit/s]
  int max_payload_bytes = 64;      ///< largest payload of one frame [bytes]
  int header_bytes = 0;            ///< bytes sent with every frame besides the payload [bytes]
  double overhead_s = 0.0;         ///< preamble, synchronisation and guard time per frame [s]
  double max_range_m = 1000.0;     ///< stated maximum range [m]
  double range_loss_width_m = 100.0;  ///< width of the logistic loss-over-range [m]
};

struct ChannelConfig {
  ModemSpec modem;
  int num_modems = 0;              ///< one per vehicle, indices 0..num_modems-1
  double sound_speed_m_s = 1500.0; ///< c [m/s]
  double loss_rate = 0.0;          ///< fixed loss probability of every reception, in [0, 1) [-]
  uint64_t seed = 1;               ///< the scenario seed (link streams: MixSeed(seed, ...))
  /// Outages [from, to) in simulation time (e.g. a noise burst, a shadow): every reception
  /// that ends inside one is lost [us].
  std::vector<std::pair<int64_t, int64_t>> outages;
};

/// Destination of a frame that every modem may receive.
inline constexpr int kBroadcast = -1;

struct Frame {
  int src = 0;                     ///< sending modem
  int dst = kBroadcast;            ///< addressed modem, or kBroadcast
  int64_t hand_utime = 0;          ///< when the controller handed it to its modem [us]
  std::vector<uint8_t> payload;
};

/// A frame as one modem received it.
struct Delivery {
  int receiver = 0;
  int src = 0, dst = kBroadcast;
  int64_t send_utime = 0;          ///< when the sender started to transmit it [us]
  int64_t arrival_utime = 0;       ///< when its last bit reached the receiver [us]
  std::vector<uint8_t> payload;
};

/// Why a reception did not become a delivery.
enum class LossCause { kNone, kCollision, kHalfDuplex, kRandom, kOutage };

struct ChannelStats {
  int64_t frames_sent = 0, bytes_sent = 0;     ///< frames (payload bytes) transmitted
  int64_t delivered = 0;                       ///< receptions delivered
  int64_t lost_collision = 0, lost_half_duplex = 0, lost_random = 0;  ///< receptions lost
  int64_t lost_outage = 0;                     ///< receptions lost in an outage
  int64_t refused = 0;                         ///< frames refused (too large, bad modem)
};

class AcousticChannel {
 public:
  /// @throws std::invalid_argument on a config out of range (message names the field).
  explicit AcousticChannel(ChannelConfig config);

  /// Airtime of a frame with `payload_bytes` [s].
  double Airtime(int payload_bytes) const;
  /// Loss probability of one reception over range `range_m` (fixed rate and range term) [-].
  double LossProbability(double range_m) const;

  /// Hands a frame to modem frame.src; `positions` are every modem's positions at the frame's
  /// send time (W, [m]; the caller's positions at hand_utime, see Transmit's note). Returns ""
  /// or why the frame is refused (payload larger than the modem's, unknown modem); a refused
  /// frame is not sent. The frame's receptions are decided at once (draws included); they are
  /// handed out by DeliverUpTo.
  /// Note: a queued frame starts after hand_utime; its ranges are those of `positions`.
  std::string Transmit(const Frame& frame, const std::vector<Eigen::Vector3d>& positions);

  /// Every reception that ends at or before `utime`, in arrival order (ties: by receiver, then
  /// by transmit order), each resolved against every other reception and transmission. Call it
  /// only once every frame that starts before `utime` has been transmitted: those are all that
  /// can overlap one ending by then. Lost receptions are counted, not returned.
  std::vector<Delivery> DeliverUpTo(int64_t utime);

  /// The fate of the receptions handed out by the last DeliverUpTo, lost ones included, in the
  /// same order as there (for tests): (delivery, cause).
  const std::vector<std::pair<Delivery, LossCause>>& last_resolved() const { return resolved_; }

  const ChannelStats& stats() const { return stats_; }
  const ChannelConfig& config() const { return config_; }
  /// When modem `m` is free to start its next frame [us].
  int64_t busy_until(int m) const { return busy_until_.at(static_cast<size_t>(m)); }

 private:
  struct Reception {
    Delivery d;
    int64_t start_utime = 0;  // first bit at the receiver
    bool random_loss = false;
    uint64_t order = 0;       // transmit order, for ties
  };
  struct Transmission {
    int modem = 0;
    int64_t start_utime = 0, end_utime = 0;
  };

  ChannelConfig config_;
  std::vector<random::Gaussian> link_rng_;  // [src * n + receiver]
  std::vector<int64_t> busy_until_;
  std::vector<Reception> pending_;
  std::vector<Reception> done_;             // resolved, kept while they can still overlap
  std::vector<Transmission> transmissions_;
  std::vector<std::pair<Delivery, LossCause>> resolved_;
  ChannelStats stats_;
  uint64_t order_ = 0;
};

using uvms::ToUtime;  // uvms/common/utime.h

}  // namespace uvms::acomms
