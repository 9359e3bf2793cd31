#include "uvms/bus/link_faults.h"

#include "uvms/bus/events.h"
#include "uvms/bus/kernel_filter.h"
#include "uvms/event_t.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

namespace uvms::bus {
namespace {

double EnvNumber(const char* name, double fallback, double lo, double hi, const char* expected) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (*end != '\0' || !std::isfinite(v) || v < lo || v >= hi) {
    throw std::invalid_argument(std::string("environment variable ") + name + "='" + text +
                                "': expected " + expected + "; unset it for a perfect link");
  }
  return v;
}

}  // namespace

LinkFaultConfig LinkFaultConfigFromEnv() {
  LinkFaultConfig c;
  c.drop = EnvNumber("UVMS_BUS_DROP", 0.0, 0.0, 1.0, "a drop probability in [0, 1)");
  c.delay_s = EnvNumber("UVMS_BUS_DELAY_MS", 0.0, 0.0, 1e4, "a delay in [0, 10000) ms") * 1e-3;
  const double seed = EnvNumber("UVMS_BUS_SEED", 1.0, 0.0, 4294967296.0,
                                "a whole number in [0, 2^32)");
  if (seed != std::floor(seed)) {
    throw std::invalid_argument("environment variable UVMS_BUS_SEED: expected a whole number");
  }
  c.seed = static_cast<uint64_t>(seed);
  return c;
}

FaultyLink::FaultyLink(lcm::LCM* lcm, LinkFaultConfig config, const std::string& salt)
    : lcm_(lcm), config_(config), source_(salt) {
  if (lcm_ == nullptr) throw std::invalid_argument("FaultyLink: lcm is null");
  // FNV-1a of the salt, so that each process draws its own sequence from one seed.
  uint64_t h = 1469598103934665603ull;
  for (const char ch : salt) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  rng_.seed(config_.seed ^ h);
}

FaultyLink::~FaultyLink() {
  for (const auto& t : taps_) {
    if (t->sub != nullptr) lcm_->unsubscribe(t->sub);
  }
}

void FaultyLink::Subscribe(const std::string& channel, Deliver deliver) {
  taps_.push_back(std::make_unique<Tap>(Tap{this, channel, std::move(deliver), nullptr, {}}));
  Tap* tap = taps_.back().get();
  if (receiver_) {
    SubscribeInline(tap);
  } else {
    tap->sub = lcm_->subscribe(channel, &Tap::OnRaw, tap);
  }
}

void FaultyLink::SubscribeInline(Tap* tap) {
  receiver_->Subscribe(tap->channel, [tap](const lcm::ReceiveBuffer* rbuf, const std::string& ch) {
    tap->OnRaw(rbuf, ch);
  });
}

std::vector<std::string> FaultyLink::channels() const {
  std::vector<std::string> out;
  for (const auto& t : taps_) {
    if (std::find(out.begin(), out.end(), t->channel) == out.end()) out.push_back(t->channel);
  }
  return out;
}

std::string FaultyLink::ReceiveInline() {
  if (receiver_) return "";
  std::string group;
  int port = 0;
  if (!internal::UdpmEndpoint(lcm_, &group, &port)) return "";  // not udpm://: nothing to do
  const char* env = std::getenv("UVMS_BUS_INLINE_RECEIVE");
  const bool keep_lcm_path = env != nullptr && std::string(env) == "0";
  std::string notes;
  auto note = [&notes](const std::string& n) { notes += (notes.empty() ? "" : "; ") + n; };
  if (!keep_lcm_path) {
    std::string why;
    receiver_ = UdpmReceiver::Open(group, port, &why);
    if (!receiver_) note("no inline receive socket (" + why + "), LCM's receive thread kept");
  } else {
    note("LCM's receive thread kept (UVMS_BUS_INLINE_RECEIVE=0)");
  }
  if (!receiver_) {
    if (!ProcessSourceAllowlist().empty()) {
      note("the source allowlist cannot be checked on LCM's receive path: every message on a "
           "listed channel is dropped");
    }
    const std::string why = RestrictToChannels(lcm_, channels());
    if (!why.empty()) note("no kernel channel filter (" + why + ")");
    return notes;
  }
  // Move every subscription over: from here on LCM's instance has none of the link's.
  for (const auto& t : taps_) {
    if (t->sub != nullptr) lcm_->unsubscribe(t->sub);
    t->sub = nullptr;
    SubscribeInline(t.get());
  }
  if (!ProcessSourceAllowlist().empty()) {
    receiver_->SetSourceFilter([this](const std::string& channel, uint32_t source) {
      const auto& allow = ProcessSourceAllowlist();
      const auto it = allow.find(channel);
      if (it == allow.end()) return true;
      for (const uint32_t a : it->second) {
        if (a == source) return true;
      }
      Refuse(channel, AuthDrop::kSourceAddress, "", source);
      return false;
    });
  }
  std::string why = RestrictSocketToChannels(receiver_->fd(), channels());
  if (!why.empty()) note("no kernel channel filter (" + why + ")");
  why = SilenceLcmReceiveSocket(lcm_);
  if (!why.empty()) note("LCM's own receive socket not silenced (" + why + ")");
  return notes;
}

int FaultyLink::Wait(int ms) { return receiver_ ? receiver_->Handle(ms) : lcm_->handleTimeout(ms); }

void FaultyLink::Refuse(const std::string& channel, AuthDrop reason, const std::string& sender,
                        uint32_t source) {
  ++auth_dropped_;
  BusDrops& drops = ProcessBusDrops();
  drops.CountDrop(channel, reason);
  if (!drops.ShouldReport(channel, reason)) return;
  const BusAuth* auth = ProcessBusAuth();
  std::string text = channel + ": dropped a message";
  if (!sender.empty()) text += " signed as '" + sender + "'";
  if (source != 0) {
    in_addr a{};
    a.s_addr = htonl(source);
    char buf[INET_ADDRSTRLEN] = "";
    inet_ntop(AF_INET, &a, buf, sizeof(buf));
    text += std::string(" from ") + buf;
  }
  const auto it = drops.drops().find({channel, reason});
  text += std::string(": ") + AuthDropName(reason) + ", " + AuthDropMeaning(reason) + "; " +
          std::to_string(it == drops.drops().end() ? 0 : it->second) +
          " dropped on this channel for this reason so far (reported at most once a second)";
  const std::string who = auth != nullptr                 ? auth->sender()
                          : !ProcessBusName().empty() ? ProcessBusName()
                                                      : source_;
  std::cerr << who << ": warning: BUS_AUTH_DROP " << text << std::endl;
  PublishEvent(lcm_, drops.newest_utime(), event_t::SEVERITY_WARNING, who, "BUS_AUTH_DROP", "",
               text);
}

void FaultyLink::OnRaw(Tap& tap, const lcm::ReceiveBuffer* rbuf,
                       const std::string& channel) {
  lcm::ReceiveBuffer payload{};
  if (BusAuth* auth = ProcessBusAuth()) {
    const BusAuth::Verdict v = auth->Verify(channel, rbuf->data, rbuf->data_size, &tap.auth);
    if (!v.ok) {
      Refuse(channel, v.reason, v.sender, 0);
      return;
    }
    payload = *rbuf;
    payload.data_size = static_cast<uint32_t>(v.payload_size);
    rbuf = &payload;
    ProcessBusDrops().CountAccepted(rbuf->data, rbuf->data_size);
  }
  if (!ProcessSourceAllowlist().empty()) {
    if (!receiver_ && ProcessSourceAllowlist().count(channel) != 0) {
      Refuse(channel, AuthDrop::kSourceAddress, "", 0);  // no address on LCM's path: fail closed
      return;
    }
    if (ProcessBusAuth() == nullptr) ProcessBusDrops().CountAccepted(rbuf->data, rbuf->data_size);
  }
  ++received_;
  touched_ = true;
  if (config_.drop > 0.0 &&
      std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < config_.drop) {
    ++dropped_;
    return;
  }
  if (config_.delay_s <= 0.0) {
    tap.deliver(rbuf, channel);
    return;
  }
  const auto* bytes = static_cast<const uint8_t*>(rbuf->data);
  queue_.push_back({Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(config_.delay_s)),
                    &tap, channel, std::vector<uint8_t>(bytes, bytes + rbuf->data_size),
                    rbuf->recv_utime});
}

int FaultyLink::DeliverDue() {
  int n = 0;
  while (!queue_.empty() && queue_.front().due <= Clock::now()) {
    const Delayed d = std::move(queue_.front());
    queue_.pop_front();
    lcm::ReceiveBuffer rbuf{};
    rbuf.data = const_cast<uint8_t*>(d.data.data());
    rbuf.data_size = static_cast<uint32_t>(d.data.size());
    rbuf.recv_utime = d.recv_utime;
    d.tap->deliver(&rbuf, d.channel);
    ++n;
  }
  return n;
}

int FaultyLink::HandleTimeout(int ms) {
  if (!config_.active()) return Wait(ms);
  int delivered = DeliverDue();
  if (delivered > 0) return delivered;
  int wait_ms = ms;
  if (!queue_.empty()) {
    const double to_due =
        std::chrono::duration<double>(queue_.front().due - Clock::now()).count();
    wait_ms = std::min(wait_ms, std::max(0, static_cast<int>(std::ceil(to_due * 1e3))));
  }
  touched_ = false;
  const int rc = Wait(wait_ms);
  if (rc < 0) return rc;
  delivered = DeliverDue();
  return delivered > 0 || touched_ ? 1 : 0;
}

}  // namespace uvms::bus
