#pragma once
/// The authenticated bus (docs/SECURITY.md; the trailer byte by byte: docs/ICD.md,
/// "Authenticated bus").
///
/// With a per-run key (a file of 32..4096 bytes, mode 0600, `--bus-key FILE` of every process)
/// every message a process publishes carries a trailer after its LCM payload:
///
///   payload || sender id (n bytes, ASCII) || n (u8) || seq (u64, big-endian)
///           || HMAC-SHA256(key, "uvms-bus-auth-1" || u8 len(channel) || channel
///                              || n || sender id || seq || payload) (32 bytes) || "UVA1"
///
/// The LCM payload is unchanged and first, so every LCM decoder (lcm-logplayer, lcm-spy, the
/// generated C++ decode, the project's tools) reads it as before: they ignore trailing bytes.
/// A receiver (FaultyLink, link_faults.h: every uvms_plant, uvms_ctrl, uvms_nav, uvms_acomms)
/// drops and counts a message whose trailer is missing or malformed, whose code does not match,
/// whose sender is not the one the channel belongs to (ChannelOwners) or whose seq is not
/// above the last one accepted from that sender on that channel (a replay), reports it with a
/// SIM_EVENT BUS_AUTH_DROP (rate limited) and hands its handlers the payload without trailer.
///
/// The HMAC is Nettle's HMAC-SHA256 (hmac_sha256_*), compared in constant time (memeql_sec). Off (no --bus-key) nothing changes: the bytes on the wire are those of
/// lcm::LCM::publish.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace uvms::bus {

inline constexpr size_t kAuthMacBytes = 32;
inline constexpr size_t kAuthMagicBytes = 4;
inline constexpr char kAuthMagic[kAuthMagicBytes + 1] = "UVA1";
/// The fixed part of the trailer: sender length (1), seq (8), MAC (32), magic (4).
inline constexpr size_t kAuthFixedBytes = 1 + 8 + kAuthMacBytes + kAuthMagicBytes;
inline constexpr size_t kAuthMaxSenderBytes = 64;
inline constexpr size_t kBusKeyMinBytes = 32;
inline constexpr size_t kBusKeyMaxBytes = 4096;

/// Thrown by ReadBusKeyFile; what() names the file, the problem and what to do.
class BusKeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The key in `path`: a regular file of kBusKeyMinBytes..kBusKeyMaxBytes bytes (its whole
/// content is the key) that neither group nor others may read or write (mode 0600 or 0400).
/// @throws BusKeyError naming the file and the fix (chmod 600, a longer key, ...).
std::vector<uint8_t> ReadBusKeyFile(const std::string& path);

/// Why a message was dropped.
enum class AuthDrop {
  kNoTrailer,      ///< no trailer, or a truncated or malformed one (a sender without the key)
  kBadMac,         ///< the code does not match (another key, or the bytes were changed)
  kWrongSender,    ///< a valid code, but the sender is not the channel's owner
  kReplay,         ///< seq not above the last accepted from this sender on this channel
  kSourceAddress,  ///< the source address is not in the channel's allowlist
};
/// "no_trailer", "bad_mac", "wrong_sender", "replay", "source_address".
const char* AuthDropName(AuthDrop reason);
/// What the reason means and what to look for, for SIM_EVENT texts.
const char* AuthDropMeaning(AuthDrop reason);

/// The trailer of a datagram, parsed (its code not checked).
struct Trailer {
  std::string sender;
  uint64_t seq = 0;
  size_t payload_size = 0;         ///< bytes before the trailer
  const uint8_t* mac = nullptr;    ///< kAuthMacBytes inside the datagram
};
/// False when `data` does not end in a well-formed trailer (too short, no magic, sender length
/// 0 or above kAuthMaxSenderBytes or beyond the data).
bool ParseTrailer(const uint8_t* data, size_t size, Trailer* out);

/// HMAC-SHA256(key, data) into mac[kAuthMacBytes] (Nettle), the primitive BusAuth::Mac applies
/// to the framed message (tests check it against RFC 4231's test vectors).
void HmacSha256(const uint8_t* key, size_t key_size, const uint8_t* data, size_t size,
                uint8_t* mac);

/// Sender ids: "plant", "ctrl:V", "nav:V", "acomms", "tool:NAME".
std::string PlantSender();
std::string CtrlSender(const std::string& vehicle);
std::string NavSender(const std::string& vehicle);
std::string AcommsSender();

/// The senders that may publish on `channel` (docs/ICD.md channel table): SIM_TICK, SIM_TRUTH,
/// SIM_MODEM_GEOMETRY and every <V>_FT, _JOINTS, _IMU, _DVL, _DEPTH, _AHRS, _USBL the plant;
/// <V>_NAV the plant or V's uvms_nav; <V>_NAV_STATUS V's uvms_nav; <V>_CMD, _CTRL, _MODEM_TX
/// V's controller; <V>_MODEM_RX uvms_acomms. Empty: any key holder (SIM_EVENT, other channels).
std::vector<std::string> ChannelOwners(const std::string& channel);

/// The key, the sender id of this process, its sequence numbers, the receive-side state
/// (newest seq per sender and channel) and the drop counts.
class BusAuth {
 public:
  /// @throws std::invalid_argument for a key shorter than kBusKeyMinBytes or a sender id that
  /// is empty, longer than kAuthMaxSenderBytes or not printable ASCII.
  /// `first_seq` 0: the wall clock in microseconds since 1970 (so that a restarted process
  /// continues above its predecessor's numbers: one message per microsecond is never reached).
  BusAuth(std::vector<uint8_t> key, std::string sender, uint64_t first_seq = 0);
  ~BusAuth();
  BusAuth(const BusAuth&) = delete;
  BusAuth& operator=(const BusAuth&) = delete;

  const std::string& sender() const { return sender_; }
  /// For a tool that stands in for a channel's owner (uvms_cmd_player for the controllers):
  /// Sign with no sender given signs each channel as its first owner (ChannelOwners), the
  /// process's own id only on channels that have none.
  void set_sign_as_owner(bool on) { sign_as_owner_ = on; }

  /// `out` = payload || trailer, signed as `sender` (default: this process's id).
  void Sign(const std::string& channel, const void* payload, size_t size, std::vector<uint8_t>* out,
            const std::string& sender = "");

  struct Verdict {
    bool ok = false;
    AuthDrop reason = AuthDrop::kNoTrailer;
    size_t payload_size = 0;  ///< ok: the LCM payload's bytes (the datagram without trailer)
    std::string sender;       ///< the trailer's sender id, if it had one
  };
  /// What one subscription has seen of its channel: the channel's owners (worked out at the
  /// first message) and the newest seq accepted from each sender. One per subscription, since
  /// every subscription gets every datagram of its channel (a process with two subscriptions
  /// to one channel, e.g. uvms_cmd_player's one lockstep client per vehicle, would otherwise
  /// take the second copy for a replay).
  struct ReceiveState {
    bool known = false;
    std::vector<std::string> owners;
    std::vector<std::pair<std::string, uint64_t>> newest;  // (sender, newest seq accepted)
  };
  /// Checks a received message on `channel` against `state` (that of the subscription it came
  /// through); an accepted message advances the newest seq of its sender there. Counting is the
  /// caller's (BusDrops).
  Verdict Verify(const std::string& channel, const void* data, size_t size, ReceiveState* state);
  /// The same with a state per channel kept here (one subscription per channel).
  Verdict Verify(const std::string& channel, const void* data, size_t size) {
    return Verify(channel, data, size, &channels_[channel]);
  }

  /// Computes the code of (channel, sender, seq, payload) into mac[kAuthMacBytes]; false (and
  /// zeros) if the library failed (Nettle's HMAC cannot: always true).
  bool Mac(const std::string& channel, const std::string& sender, uint64_t seq,
           const uint8_t* payload, size_t size, uint8_t* mac);

 private:
  struct MacState;
  std::unique_ptr<MacState> mac_;
  std::mutex mutex_;  // Sign may be called from more than one thread
  std::string sender_;
  bool sign_as_owner_ = false;
  std::atomic<uint64_t> next_seq_;
  std::unordered_map<std::string, ReceiveState> channels_;  // for Verify without a state
};

/// Counts of one process's receive side: messages accepted, drops per (channel, reason).
class BusDrops {
 public:
  void CountAccepted(const void* payload, size_t size);  ///< also notes its utime
  void CountDrop(const std::string& channel, AuthDrop reason);
  int64_t accepted() const { return accepted_; }
  const std::map<std::pair<std::string, AuthDrop>, int64_t>& drops() const { return drops_; }
  int64_t dropped_total() const;
  /// "accepted N, dropped M" and, if any, " (CHANNEL reason=n, ...)": the end-of-run line.
  std::string Summary() const;
  /// True when a drop on (channel, reason) should be reported now: the first one, then at most
  /// one report per second of wall time, so that a flood does not flood SIM_EVENT.
  bool ShouldReport(const std::string& channel, AuthDrop reason);
  /// utime (the first field of every uvms message) of the newest accepted message, -1 before
  /// the first: the simulation time of a drop's SIM_EVENT.
  int64_t newest_utime() const { return newest_utime_; }

 private:
  std::map<std::pair<std::string, AuthDrop>, int64_t> drops_;
  std::map<std::pair<std::string, AuthDrop>, int64_t> last_report_us_;
  int64_t accepted_ = 0;
  int64_t newest_utime_ = -1;
};

/// The process's receive-side counts (what FaultyLink checked).
BusDrops& ProcessBusDrops();
/// True when this process checks anything on receive (authentication or an allowlist).
bool ProcessChecksBus();

/// The process's bus authentication: nullptr (off, the default) until EnableBusAuth.
BusAuth* ProcessBusAuth();
/// Turns authentication on for this process (every Publish signs, every FaultyLink verifies).
void EnableBusAuth(std::unique_ptr<BusAuth> auth);
/// For main(): reads `key_file` and enables authentication as `sender`. On error prints
/// "<process>: error: ..." (the file, the problem, the fix) and exits with code 2.
void EnableBusAuthOrExit(const std::string& key_file, const std::string& sender,
                         const std::string& process);

/// Per-channel allowlist of source addresses (IPv4, host byte order), for LANs where keys
/// cannot be handed out: a message on a listed channel from any other address is dropped
/// (kSourceAddress). Only a receiver that sees the source address can apply it (the inline
/// receiver of FaultyLink, udpm_receiver.h).
using SourceAllowlist = std::map<std::string, std::vector<uint32_t>>;
/// Parses "CHANNEL=ADDR[,ADDR...][;CHANNEL=...]".
/// @throws std::invalid_argument naming the entry and what is expected.
SourceAllowlist ParseSourceAllowlist(const std::string& spec);
/// The process's allowlist (empty: none).
const SourceAllowlist& ProcessSourceAllowlist();
void SetProcessSourceAllowlist(SourceAllowlist allow);

/// The options every process that is on the bus takes (its usage text lists them):
///   --bus-key FILE               authenticate (sign what it publishes, verify what it receives)
///   --bus-allow-sources SPEC     per-channel allowlist of source addresses
/// For main(): with a non-empty `key_file` enables authentication as `sender`, with a non-empty
/// `allow_spec` sets the allowlist; on error prints "<process>: error: ..." (the file or entry,
/// the problem, the fix) and exits with code 2. When either is on, the process prints
/// "<process>: bus checks: accepted N, dropped M (CHANNEL reason=n, ...)" on stderr when it
/// exits (its end-of-run line).
void ApplyBusSecurityOrExit(const std::string& key_file, const std::string& allow_spec,
                            const std::string& sender, const std::string& process);
/// The `process` given to ApplyBusSecurityOrExit ("" before): the `source` of the SIM_EVENTs of
/// drops when authentication is off (with it on, the sender id).
const std::string& ProcessBusName();
/// Only checks the two options (the key file readable, private and long enough; the allowlist
/// well formed), as ApplyBusSecurityOrExit would, without turning anything on: for --check.
void CheckBusSecurityOrExit(const std::string& key_file, const std::string& allow_spec,
                            const std::string& process);
/// The usage lines of the two options.
inline constexpr const char* kBusSecurityUsage =
    "  --bus-key FILE  authenticated bus: sign every message with the run's key (FILE: 32..4096\n"
    "                  bytes, mode 0600) and drop received ones that fail (docs/SECURITY.md)\n"
    "  --bus-allow-sources CH=ADDR[,ADDR][;CH=...]  accept CH only from these IPv4 addresses\n";

/// Publishes `size` bytes on `channel`: with authentication on, payload || trailer; off, the
/// bytes as given (lcm::LCM::publish).
int PublishBytes(lcm::LCM* lcm, const std::string& channel, const void* data, size_t size);
/// As lcm::LCM::publish(channel, msg), through PublishBytes.
template <class T>
int Publish(lcm::LCM* lcm, const std::string& channel, const T* msg) {
  if (ProcessBusAuth() == nullptr) return lcm->publish(channel, msg);
  const int n = msg->getEncodedSize();
  thread_local std::vector<uint8_t> buf;  // reused: no allocation per message
  buf.resize(static_cast<size_t>(n));
  if (msg->encode(buf.data(), 0, n) != n) return -1;
  return PublishBytes(lcm, channel, buf.data(), buf.size());
}

}  // namespace uvms::bus
