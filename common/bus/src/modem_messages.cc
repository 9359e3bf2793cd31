#include "uvms/bus/modem_messages.h"

#include <cstddef>

namespace uvms::bus {

modem_packet_t ToModemPacket(int64_t utime, int64_t seq, int64_t tick,
                             const std::vector<ModemFrame>& frames) {
  modem_packet_t p{};
  p.utime = utime;
  p.seq = seq;
  p.tick = tick;
  for (const auto& f : frames) {
    p.src.push_back(f.src);
    p.dst.push_back(f.dst);
    p.send_utime.push_back(f.send_utime);
    p.arrival_utime.push_back(f.arrival_utime);
    p.frame_bytes.push_back(static_cast<int32_t>(f.payload.size()));
    p.data.insert(p.data.end(), f.payload.begin(), f.payload.end());
  }
  p.num_frames = static_cast<int32_t>(p.src.size());
  p.num_bytes = static_cast<int32_t>(p.data.size());
  return p;
}

std::vector<ModemFrame> FramesOf(const modem_packet_t& m) {
  std::vector<ModemFrame> frames;
  size_t offset = 0;
  for (int i = 0; i < m.num_frames; ++i) {
    ModemFrame f;
    f.src = m.src[static_cast<size_t>(i)];
    f.dst = m.dst[static_cast<size_t>(i)];
    f.send_utime = m.send_utime[static_cast<size_t>(i)];
    f.arrival_utime = m.arrival_utime[static_cast<size_t>(i)];
    const size_t len = static_cast<size_t>(m.frame_bytes[static_cast<size_t>(i)]);
    f.payload.assign(m.data.begin() + static_cast<std::ptrdiff_t>(offset),
                     m.data.begin() + static_cast<std::ptrdiff_t>(offset + len));
    offset += len;
    frames.push_back(std::move(f));
  }
  return frames;
}

modem_packet_t ModemTxPacket(int64_t utime, int64_t seq, int64_t tick, int32_t me,
                             const std::vector<uint8_t>& payload) {
  std::vector<ModemFrame> frames;
  if (!payload.empty()) {
    ModemFrame f;
    f.src = me;
    f.dst = kModemBroadcast;
    f.send_utime = utime;
    f.arrival_utime = -1;
    f.payload = payload;
    frames.push_back(std::move(f));
  }
  return ToModemPacket(utime, seq, tick, frames);
}

std::vector<std::vector<uint8_t>> PayloadsFor(const modem_packet_t& rx, int32_t me) {
  std::vector<std::vector<uint8_t>> payloads;
  size_t at = 0;
  for (int i = 0; i < rx.num_frames; ++i) {
    const size_t k = static_cast<size_t>(i);
    const size_t len = static_cast<size_t>(rx.frame_bytes[k]);
    if (rx.src[k] != me && (rx.dst[k] == kModemBroadcast || rx.dst[k] == me)) {
      payloads.emplace_back(rx.data.begin() + static_cast<std::ptrdiff_t>(at),
                            rx.data.begin() + static_cast<std::ptrdiff_t>(at + len));
    }
    at += len;
  }
  return payloads;
}

}  // namespace uvms::bus
