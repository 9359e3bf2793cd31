#include "uvms/acomms/channel.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace uvms::acomms {
namespace {

// Stream ids of the link draws (MixSeed's `a`): far from the ids of the other noise sources.
constexpr uint64_t kLinkStreamBase = 0xAC0000;
// Receptions and transmissions are kept this long after their end, for the overlap tests of
// receptions resolved later (longer than any frame's airtime) [us].
constexpr int64_t kKeepUs = 600'000'000;

bool Overlap(int64_t a0, int64_t a1, int64_t b0, int64_t b1) { return a0 < b1 && b0 < a1; }

}  // namespace


AcousticChannel::AcousticChannel(ChannelConfig config) : config_(std::move(config)) {
  const auto& m = config_.modem;
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("AcousticChannel: " + what);
  };
  if (config_.num_modems < 1) fail("num_modems must be >= 1");
  if (!(m.bit_rate_bps > 0.0) || !std::isfinite(m.bit_rate_bps)) fail("modem.bit_rate_bps must be > 0");
  if (m.max_payload_bytes < 1) fail("modem.max_payload_bytes must be >= 1");
  if (m.header_bytes < 0) fail("modem.header_bytes must be >= 0");
  if (!(m.overhead_s >= 0.0) || !std::isfinite(m.overhead_s)) fail("modem.overhead_s must be >= 0");
  if (!(m.max_range_m > 0.0)) fail("modem.max_range_m must be > 0");
  if (!(m.range_loss_width_m > 0.0)) fail("modem.range_loss_width_m must be > 0");
  if (!(config_.sound_speed_m_s > 0.0)) fail("sound_speed_m_s must be > 0");
  if (!(config_.loss_rate >= 0.0 && config_.loss_rate < 1.0)) fail("loss_rate must be in [0, 1)");
  for (const auto& [from, to] : config_.outages) {
    if (from < 0 || to <= from) fail("an outage must have 0 <= from < to");
  }
  const int n = config_.num_modems;
  link_rng_.reserve(static_cast<size_t>(n * n));
  for (int s = 0; s < n; ++s) {
    for (int r = 0; r < n; ++r) {
      link_rng_.emplace_back(random::MixSeed(config_.seed, kLinkStreamBase + static_cast<uint64_t>(s),
                                             static_cast<uint64_t>(r)));
    }
  }
  busy_until_.assign(static_cast<size_t>(n), 0);
}

double AcousticChannel::Airtime(int payload_bytes) const {
  const auto& m = config_.modem;
  return m.overhead_s + 8.0 * static_cast<double>(m.header_bytes + payload_bytes) / m.bit_rate_bps;
}

double AcousticChannel::LossProbability(double range_m) const {
  const auto& m = config_.modem;
  const double p_range = 1.0 / (1.0 + std::exp(-(range_m - m.max_range_m) / m.range_loss_width_m));
  return 1.0 - (1.0 - config_.loss_rate) * (1.0 - p_range);
}

std::string AcousticChannel::Transmit(const Frame& frame, const std::vector<Eigen::Vector3d>& positions) {
  const int n = config_.num_modems;
  const auto& m = config_.modem;
  std::ostringstream why;
  if (frame.src < 0 || frame.src >= n) {
    why << "frame from modem " << frame.src << ": no such modem (0.." << n - 1 << ")";
  } else if (frame.dst != kBroadcast && (frame.dst < 0 || frame.dst >= n || frame.dst == frame.src)) {
    why << "frame from modem " << frame.src << " to " << frame.dst
        << ": no such receiver (another modem 0.." << n - 1 << ", or broadcast)";
  } else if (static_cast<int>(frame.payload.size()) > m.max_payload_bytes) {
    why << "frame of " << frame.payload.size() << " bytes from modem " << frame.src
        << " refused: the " << m.name << " modem carries at most " << m.max_payload_bytes
        << " bytes per frame (comms.modem.max_payload_bytes)";
  } else if (frame.payload.empty()) {
    why << "empty frame from modem " << frame.src << " refused";
  } else if (static_cast<int>(positions.size()) != n) {
    why << "positions of " << positions.size() << " modems given, expected " << n;
  } else if (frame.hand_utime < 0) {
    why << "frame handed at a negative time";
  }
  if (!why.str().empty()) {
    ++stats_.refused;
    return why.str();
  }
  const size_t s = static_cast<size_t>(frame.src);
  const int64_t start = std::max(frame.hand_utime, busy_until_[s]);
  const int64_t air = ToUtime(Airtime(static_cast<int>(frame.payload.size())));
  busy_until_[s] = start + air;
  transmissions_.push_back({frame.src, start, start + air});
  ++stats_.frames_sent;
  stats_.bytes_sent += static_cast<int64_t>(frame.payload.size());
  const uint64_t order = order_++;
  for (int r = 0; r < n; ++r) {
    if (r == frame.src) continue;
    // One draw per (frame, receiver), always, so that the draws never depend on collisions.
    const double u = link_rng_[s * static_cast<size_t>(n) + static_cast<size_t>(r)].Uniform();
    const double range = (positions[static_cast<size_t>(r)] - positions[s]).norm();
    Reception rec;
    rec.start_utime = start + ToUtime(range / config_.sound_speed_m_s);
    rec.d.receiver = r;
    rec.d.src = frame.src;
    rec.d.dst = frame.dst;
    rec.d.send_utime = start;
    rec.d.arrival_utime = rec.start_utime + air;
    rec.d.payload = frame.payload;
    rec.random_loss = u < LossProbability(range);
    rec.order = order;
    pending_.push_back(std::move(rec));
  }
  return "";
}

std::vector<Delivery> AcousticChannel::DeliverUpTo(int64_t utime) {
  resolved_.clear();
  std::vector<Reception> due;
  std::vector<Reception> later;
  for (auto& r : pending_) (r.d.arrival_utime <= utime ? due : later).push_back(std::move(r));
  pending_ = std::move(later);
  std::stable_sort(due.begin(), due.end(), [](const Reception& a, const Reception& b) {
    if (a.d.arrival_utime != b.d.arrival_utime) return a.d.arrival_utime < b.d.arrival_utime;
    if (a.d.receiver != b.d.receiver) return a.d.receiver < b.d.receiver;
    return a.order < b.order;
  });
  auto collides = [&](const Reception& a, const std::vector<Reception>& others) {
    for (const auto& b : others) {
      if (&a == &b || b.d.receiver != a.d.receiver) continue;
      if (b.order == a.order) continue;
      if (Overlap(a.start_utime, a.d.arrival_utime, b.start_utime, b.d.arrival_utime)) return true;
    }
    return false;
  };
  std::vector<Delivery> out;
  for (const auto& a : due) {
    LossCause cause = LossCause::kNone;
    if (collides(a, due) || collides(a, pending_) || collides(a, done_)) {
      cause = LossCause::kCollision;
    } else {
      for (const auto& t : transmissions_) {
        if (t.modem == a.d.receiver &&
            Overlap(a.start_utime, a.d.arrival_utime, t.start_utime, t.end_utime)) {
          cause = LossCause::kHalfDuplex;
          break;
        }
      }
    }
    if (cause == LossCause::kNone) {
      for (const auto& [from, to] : config_.outages) {
        if (a.d.arrival_utime >= from && a.d.arrival_utime < to) cause = LossCause::kOutage;
      }
    }
    if (cause == LossCause::kNone && a.random_loss) cause = LossCause::kRandom;
    const bool addressed = a.d.dst == kBroadcast || a.d.dst == a.d.receiver;
    switch (cause) {
      case LossCause::kCollision: ++stats_.lost_collision; break;
      case LossCause::kHalfDuplex: ++stats_.lost_half_duplex; break;
      case LossCause::kRandom: ++stats_.lost_random; break;
      case LossCause::kOutage: ++stats_.lost_outage; break;
      case LossCause::kNone:
        if (addressed) {
          ++stats_.delivered;
          out.push_back(a.d);
        }
        break;
    }
    resolved_.emplace_back(a.d, cause);
  }
  for (auto& a : due) done_.push_back(std::move(a));
  // Forget what nothing can overlap any more.
  const int64_t horizon = utime - kKeepUs;
  done_.erase(std::remove_if(done_.begin(), done_.end(),
                             [&](const Reception& r) { return r.d.arrival_utime < horizon; }),
              done_.end());
  transmissions_.erase(std::remove_if(transmissions_.begin(), transmissions_.end(),
                                      [&](const Transmission& t) { return t.end_utime < horizon; }),
                       transmissions_.end());
  return out;
}

}  // namespace uvms::acomms
