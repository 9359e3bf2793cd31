#pragma once
/// <V>_MODEM_TX and <V>_MODEM_RX (modem_packet_t, docs/ICD.md "Acoustic communication") to
/// and from plain frames.
#include <cstdint>
#include <vector>

#include "uvms/modem_packet_t.hpp"

namespace uvms::bus {

/// modem_packet_t.dst of a frame for every modem.
constexpr int32_t kModemBroadcast = modem_packet_t::DST_BROADCAST;

/// One acoustic frame: sender and addressee (vehicle indices; dst kModemBroadcast for all),
/// when the modem starts to send it, when its last bit arrived (RX; -1 in TX) [us].
struct ModemFrame {
  int32_t src = 0;
  int32_t dst = kModemBroadcast;
  int64_t send_utime = 0;
  int64_t arrival_utime = -1;
  std::vector<uint8_t> payload;
};

/// A packet of `frames` (in send or arrival order).
modem_packet_t ToModemPacket(int64_t utime, int64_t seq, int64_t tick,
                             const std::vector<ModemFrame>& frames);

/// The frames of a checked packet (validate.h CheckModemPacket), in its order.
std::vector<ModemFrame> FramesOf(const modem_packet_t& m);

/// <V>_MODEM_TX of a tick at `utime`: the frame vehicle `me` handed its modem, broadcast, sent
/// at once; no frame if `payload` is empty.
modem_packet_t ModemTxPacket(int64_t utime, int64_t seq, int64_t tick, int32_t me,
                             const std::vector<uint8_t>& payload);

/// The payloads of a checked <V>_MODEM_RX addressed to vehicle `me` (broadcast or its index),
/// not sent by it, in arrival order.
std::vector<std::vector<uint8_t>> PayloadsFor(const modem_packet_t& rx, int32_t me);

}  // namespace uvms::bus
