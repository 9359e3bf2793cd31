// The HMAC-SHA256 is Nettle's (libnettle, GnuTLS's cryptographic back end; Debian nettle-dev):
// plain C structures keyed once and copied per message, no allocation, no dispatch layer. In a
// lockstep run every MAC is on the critical path with cold caches (the controllers wake up
// after the plant's physics step on the same core), and there Nettle's small code costs less
// than OpenSSL 3's HMAC_CTX: 2.0-3.0 against 4.9-6.2 us per 300-byte message with the caches
// flushed, 0.33-0.51 against 0.51-0.64 us warm (this machine; docs/SECURITY.md, "Cost").
#include "uvms/bus/auth.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nettle/hmac.h>
#include <nettle/memops.h>
#include <nettle/sha2.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

namespace uvms::bus {
namespace {

constexpr char kDomain[] = "uvms-bus-auth-1";

int64_t WallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void PutU64(uint64_t v, uint8_t* p) {
  for (int i = 7; i >= 0; --i) {
    p[i] = static_cast<uint8_t>(v & 0xff);
    v >>= 8;
  }
}
uint64_t GetU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

bool EndsWith(const std::string& s, const std::string& suffix, std::string* prefix) {
  if (s.size() <= suffix.size() || s.compare(s.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return false;
  }
  *prefix = s.substr(0, s.size() - suffix.size());
  return true;
}

bool ValidSender(const std::string& s) {
  if (s.empty() || s.size() > kAuthMaxSenderBytes) return false;
  for (const char c : s) {
    if (c < 0x21 || c > 0x7e) return false;
  }
  return true;
}

std::unique_ptr<BusAuth>& ProcessAuthSlot() {
  static std::unique_ptr<BusAuth> auth;
  return auth;
}
SourceAllowlist& ProcessAllowSlot() {
  static SourceAllowlist allow;
  return allow;
}

}  // namespace

std::vector<uint8_t> ReadBusKeyFile(const std::string& path) {
  const std::string hint =
      " (a bus key file holds 32 to 4096 random bytes, readable by its owner only; make one with "
      "'umask 077; head -c 32 /dev/urandom > FILE', or let scripts/run_scenario.sh --bus-key new "
      "make it)";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw BusKeyError("bus key file '" + path + "' cannot be opened: " + std::strerror(errno) +
                      hint);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw BusKeyError("bus key file '" + path + "' is not a regular file" + hint);
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw BusKeyError("bus key file '" + path + "' has mode " + mode +
                      ": group or others may read or write it, so the key is not secret; run "
                      "'chmod 600 " + path + "' (and make a new key if others may have read it)");
  }
  if (st.st_size < static_cast<off_t>(kBusKeyMinBytes) ||
      st.st_size > static_cast<off_t>(kBusKeyMaxBytes)) {
    ::close(fd);
    throw BusKeyError("bus key file '" + path + "' holds " + std::to_string(st.st_size) +
                      " bytes, expected 32 to 4096" + hint);
  }
  std::vector<uint8_t> key(static_cast<size_t>(st.st_size));
  size_t got = 0;
  while (got < key.size()) {
    const ssize_t n = ::read(fd, key.data() + got, key.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      throw BusKeyError("bus key file '" + path + "': read failed after " + std::to_string(got) +
                        " bytes" + (n < 0 ? std::string(": ") + std::strerror(errno) : ""));
    }
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  return key;
}

const char* AuthDropName(AuthDrop reason) {
  switch (reason) {
    case AuthDrop::kNoTrailer: return "no_trailer";
    case AuthDrop::kBadMac: return "bad_mac";
    case AuthDrop::kWrongSender: return "wrong_sender";
    case AuthDrop::kReplay: return "replay";
    case AuthDrop::kSourceAddress: return "source_address";
  }
  return "unknown";
}

const char* AuthDropMeaning(AuthDrop reason) {
  switch (reason) {
    case AuthDrop::kNoTrailer:
      return "no authentication trailer (a publisher without --bus-key, or a truncated datagram)";
    case AuthDrop::kBadMac:
      return "the authentication code does not match this run's key (a publisher with another "
             "key, or changed bytes)";
    case AuthDrop::kWrongSender:
      return "a valid code, but the sender is not the one this channel belongs to (docs/ICD.md)";
    case AuthDrop::kReplay:
      return "sequence number not above the last one accepted from this sender on this channel "
             "(a replayed message)";
    case AuthDrop::kSourceAddress:
      return "the source address is not in this channel's allowlist (--bus-allow-sources)";
  }
  return "";
}

bool ParseTrailer(const uint8_t* data, size_t size, Trailer* out) {
  if (data == nullptr || size < kAuthFixedBytes) return false;
  if (std::memcmp(data + size - kAuthMagicBytes, kAuthMagic, kAuthMagicBytes) != 0) return false;
  const uint8_t* mac = data + size - kAuthMagicBytes - kAuthMacBytes;
  const uint8_t* seq = mac - 8;
  const size_t n = *(seq - 1);
  if (n == 0 || n > kAuthMaxSenderBytes || size < kAuthFixedBytes + n) return false;
  const size_t payload = size - kAuthFixedBytes - n;
  out->sender.assign(reinterpret_cast<const char*>(data + payload), n);
  out->seq = GetU64(seq);
  out->payload_size = payload;
  out->mac = mac;
  return true;
}

std::string PlantSender() { return "plant"; }
std::string CtrlSender(const std::string& vehicle) { return "ctrl:" + vehicle; }
std::string NavSender(const std::string& vehicle) { return "nav:" + vehicle; }
std::string AcommsSender() { return "acomms"; }

std::vector<std::string> ChannelOwners(const std::string& channel) {
  if (channel == "SIM_TICK" || channel == "SIM_TRUTH" || channel == "SIM_MODEM_GEOMETRY") {
    return {PlantSender()};
  }
  std::string v;
  // Longest suffixes first: _NAV_STATUS before _NAV.
  if (EndsWith(channel, "_NAV_STATUS", &v)) return {NavSender(v)};
  if (EndsWith(channel, "_MODEM_TX", &v)) return {CtrlSender(v)};
  if (EndsWith(channel, "_MODEM_RX", &v)) return {AcommsSender()};
  if (EndsWith(channel, "_CMD", &v) || EndsWith(channel, "_CTRL", &v)) return {CtrlSender(v)};
  if (EndsWith(channel, "_NAV", &v)) return {PlantSender(), NavSender(v)};
  for (const char* s : {"_FT", "_JOINTS", "_IMU", "_DVL", "_DEPTH", "_AHRS", "_USBL"}) {
    if (EndsWith(channel, s, &v)) return {PlantSender()};
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

struct BusAuth::MacState {
  // Keyed once: the inner and outer states after the key. hmac_sha256_digest leaves it ready
  // for the next message with the same key (Nettle's manual, "HMAC"), so nothing is copied
  // per message.
  hmac_sha256_ctx ctx{};
  ~MacState() { explicit_bzero(&ctx, sizeof(ctx)); }
};

void HmacSha256(const uint8_t* key, size_t key_size, const uint8_t* data, size_t size,
                uint8_t* mac) {
  hmac_sha256_ctx ctx;
  hmac_sha256_set_key(&ctx, key_size, key);
  hmac_sha256_update(&ctx, size, data);
  hmac_sha256_digest(&ctx, kAuthMacBytes, mac);
  explicit_bzero(&ctx, sizeof(ctx));
}

BusAuth::BusAuth(std::vector<uint8_t> key, std::string sender, uint64_t first_seq)
    : mac_(std::make_unique<MacState>()), sender_(std::move(sender)) {
  if (key.size() < kBusKeyMinBytes) {
    throw std::invalid_argument("bus key: " + std::to_string(key.size()) +
                                " bytes, expected at least 32");
  }
  if (!ValidSender(sender_)) {
    throw std::invalid_argument("bus sender id '" + sender_ +
                                "': expected 1 to 64 printable ASCII characters, no spaces");
  }
  next_seq_ = first_seq != 0 ? first_seq : static_cast<uint64_t>(WallMicros());
  hmac_sha256_set_key(&mac_->ctx, key.size(), key.data());
  explicit_bzero(key.data(), key.size());
}

BusAuth::~BusAuth() = default;

bool BusAuth::Mac(const std::string& channel, const std::string& sender, uint64_t seq,
                  const uint8_t* payload, size_t size, uint8_t* mac) {
  // Domain tag, channel, sender and seq in one buffer: one update call for all of them.
  uint8_t head[sizeof(kDomain) - 1 + 1 + 255 + 1 + kAuthMaxSenderBytes + 8];
  size_t n = sizeof(kDomain) - 1;
  std::memcpy(head, kDomain, n);
  const size_t ch = channel.size() < 255 ? channel.size() : 255;
  head[n++] = static_cast<uint8_t>(ch);
  std::memcpy(head + n, channel.data(), ch);
  n += ch;
  const size_t sn = sender.size() < kAuthMaxSenderBytes ? sender.size() : kAuthMaxSenderBytes;
  head[n++] = static_cast<uint8_t>(sn);
  std::memcpy(head + n, sender.data(), sn);
  n += sn;
  PutU64(seq, head + n);
  n += 8;
  static_assert(kAuthMacBytes == SHA256_DIGEST_SIZE, "the trailer holds a whole HMAC-SHA256");
  hmac_sha256_update(&mac_->ctx, n, head);
  if (size > 0) hmac_sha256_update(&mac_->ctx, size, payload);
  hmac_sha256_digest(&mac_->ctx, kAuthMacBytes, mac);
  return true;
}

void BusAuth::Sign(const std::string& channel, const void* payload, size_t size,
                   std::vector<uint8_t>* out, const std::string& sender) {
  std::string owner;
  if (sender.empty() && sign_as_owner_) {
    const std::vector<std::string> owners = ChannelOwners(channel);
    if (!owners.empty()) owner = owners.front();
  }
  const std::string& id = !sender.empty() ? sender : !owner.empty() ? owner : sender_;
  if (!ValidSender(id)) throw std::invalid_argument("bus sender id '" + id + "' is not valid");
  const auto* p = static_cast<const uint8_t*>(payload);
  out->resize(size + id.size() + kAuthFixedBytes);
  uint8_t* d = out->data();
  if (size > 0) std::memcpy(d, p, size);
  size_t n = size;
  std::memcpy(d + n, id.data(), id.size());
  n += id.size();
  d[n++] = static_cast<uint8_t>(id.size());
  std::lock_guard<std::mutex> lock(mutex_);
  const uint64_t seq = next_seq_++;
  PutU64(seq, d + n);
  n += 8;
  if (!Mac(channel, id, seq, p, size, d + n)) {
    throw std::runtime_error("bus authentication: HMAC-SHA256 failed");
  }
  n += kAuthMacBytes;
  std::memcpy(d + n, kAuthMagic, kAuthMagicBytes);
}

BusAuth::Verdict BusAuth::Verify(const std::string& channel, const void* data, size_t size,
                                 ReceiveState* state) {
  Verdict v;
  Trailer t;
  const auto* d = static_cast<const uint8_t*>(data);
  if (!ParseTrailer(d, size, &t)) {
    v.reason = AuthDrop::kNoTrailer;
    return v;
  }
  v.sender = t.sender;
  uint8_t mac[kAuthMacBytes];
  bool computed = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    computed = Mac(channel, t.sender, t.seq, d, t.payload_size, mac);
  }
  if (!computed || memeql_sec(mac, t.mac, kAuthMacBytes) == 0) {
    v.reason = AuthDrop::kBadMac;
    return v;
  }
  // The channel's owners, worked out once; no allocation once a sender has been seen.
  if (!state->known) {
    state->owners = ChannelOwners(channel);
    state->known = true;
  }
  if (!state->owners.empty()) {
    bool owner = false;
    for (const std::string& o : state->owners) owner = owner || o == t.sender;
    if (!owner) {
      v.reason = AuthDrop::kWrongSender;
      return v;
    }
  }
  std::pair<std::string, uint64_t>* newest = nullptr;
  for (auto& s : state->newest) {
    if (s.first == t.sender) newest = &s;
  }
  if (newest != nullptr && t.seq <= newest->second) {
    v.reason = AuthDrop::kReplay;
    return v;
  }
  if (newest != nullptr) {
    newest->second = t.seq;
  } else {
    state->newest.emplace_back(t.sender, t.seq);
  }
  v.ok = true;
  v.payload_size = t.payload_size;
  return v;
}

// ---------------------------------------------------------------------------------------------

void BusDrops::CountAccepted(const void* payload, size_t size) {
  ++accepted_;
  // Every uvms message starts with the 8-byte type hash, then int64 utime (big-endian).
  if (size >= 16) {
    const int64_t utime = static_cast<int64_t>(GetU64(static_cast<const uint8_t*>(payload) + 8));
    if (utime > newest_utime_) newest_utime_ = utime;
  }
}

void BusDrops::CountDrop(const std::string& channel, AuthDrop reason) {
  ++drops_[{channel, reason}];
}

int64_t BusDrops::dropped_total() const {
  int64_t n = 0;
  for (const auto& d : drops_) n += d.second;
  return n;
}

std::string BusDrops::Summary() const {
  std::ostringstream s;
  s << "accepted " << accepted_ << ", dropped " << dropped_total();
  if (!drops_.empty()) {
    s << " (";
    bool first = true;
    for (const auto& d : drops_) {
      s << (first ? "" : ", ") << d.first.first << ' ' << AuthDropName(d.first.second) << '='
        << d.second;
      first = false;
    }
    s << ')';
  }
  return s.str();
}

bool BusDrops::ShouldReport(const std::string& channel, AuthDrop reason) {
  const int64_t now = WallMicros();
  const auto key = std::make_pair(channel, reason);
  const auto it = last_report_us_.find(key);
  if (it != last_report_us_.end() && now - it->second < 1000000) return false;
  last_report_us_[key] = now;
  return true;
}

// ---------------------------------------------------------------------------------------------

BusAuth* ProcessBusAuth() { return ProcessAuthSlot().get(); }

void EnableBusAuth(std::unique_ptr<BusAuth> auth) { ProcessAuthSlot() = std::move(auth); }

void EnableBusAuthOrExit(const std::string& key_file, const std::string& sender,
                         const std::string& process) {
  try {
    EnableBusAuth(std::make_unique<BusAuth>(ReadBusKeyFile(key_file), sender));
  } catch (const std::exception& e) {
    std::cerr << process << ": error: --bus-key: " << e.what() << std::endl;
    std::exit(2);
  }
}

namespace {
std::string& ExitProcessName() {
  static std::string name;
  return name;
}
void PrintBusChecksAtExit() {
  std::cerr << ExitProcessName() << ": bus checks: " << ProcessBusDrops().Summary() << std::endl;
}
}  // namespace

const std::string& ProcessBusName() { return ExitProcessName(); }

void ApplyBusSecurityOrExit(const std::string& key_file, const std::string& allow_spec,
                            const std::string& sender, const std::string& process) {
  if (key_file.empty() && allow_spec.empty()) return;
  if (!key_file.empty()) EnableBusAuthOrExit(key_file, sender, process);
  if (!allow_spec.empty()) {
    try {
      SetProcessSourceAllowlist(ParseSourceAllowlist(allow_spec));
    } catch (const std::exception& e) {
      std::cerr << process << ": error: " << e.what() << std::endl;
      std::exit(2);
    }
  }
  ProcessBusDrops();  // constructed before the handler is registered: destroyed after it runs
  ExitProcessName() = process;
  std::atexit(PrintBusChecksAtExit);
}

void CheckBusSecurityOrExit(const std::string& key_file, const std::string& allow_spec,
                            const std::string& process) {
  try {
    if (!key_file.empty()) ReadBusKeyFile(key_file);
    if (!allow_spec.empty()) ParseSourceAllowlist(allow_spec);
  } catch (const BusKeyError& e) {
    std::cerr << process << ": error: --bus-key: " << e.what() << std::endl;
    std::exit(2);
  } catch (const std::exception& e) {
    std::cerr << process << ": error: " << e.what() << std::endl;
    std::exit(2);
  }
}

BusDrops& ProcessBusDrops() {
  static BusDrops drops;
  return drops;
}

bool ProcessChecksBus() { return ProcessBusAuth() != nullptr || !ProcessAllowSlot().empty(); }

SourceAllowlist ParseSourceAllowlist(const std::string& spec) {
  SourceAllowlist out;
  std::stringstream entries(spec);
  std::string entry;
  while (std::getline(entries, entry, ';')) {
    if (entry.empty()) continue;
    const size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == entry.size()) {
      throw std::invalid_argument("--bus-allow-sources: entry '" + entry +
                                  "': expected CHANNEL=ADDR[,ADDR...] (IPv4 addresses), entries "
                                  "separated by ';'");
    }
    const std::string channel = entry.substr(0, eq);
    std::stringstream addrs(entry.substr(eq + 1));
    std::string a;
    while (std::getline(addrs, a, ',')) {
      in_addr addr{};
      if (inet_pton(AF_INET, a.c_str(), &addr) != 1) {
        throw std::invalid_argument("--bus-allow-sources: channel " + channel + ": '" + a +
                                    "' is not an IPv4 address (e.g. 10.213.0.2)");
      }
      out[channel].push_back(ntohl(addr.s_addr));
    }
  }
  return out;
}

const SourceAllowlist& ProcessSourceAllowlist() { return ProcessAllowSlot(); }
void SetProcessSourceAllowlist(SourceAllowlist allow) { ProcessAllowSlot() = std::move(allow); }

int PublishBytes(lcm::LCM* lcm, const std::string& channel, const void* data, size_t size) {
  BusAuth* auth = ProcessBusAuth();
  if (auth == nullptr) return lcm->publish(channel, data, static_cast<unsigned int>(size));
  thread_local std::vector<uint8_t> buf;
  auth->Sign(channel, data, size, &buf);
  return lcm->publish(channel, buf.data(), static_cast<unsigned int>(buf.size()));
}

}  // namespace uvms::bus
