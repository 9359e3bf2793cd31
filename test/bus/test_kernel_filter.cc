// RestrictToChannels: the kernel hands a udpm:// instance only the datagrams of its channels
// (the instance below subscribes to every channel, so whatever reaches it was let through).
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "uvms/bus/kernel_filter.h"
#include "uvms/bus/lcm_open.h"

namespace uvms::bus {
namespace {

struct Counter {
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    ++count[channel];
    bytes[channel] = rbuf->data_size;
  }
  std::map<std::string, int> count;
  std::map<std::string, uint32_t> bytes;
};

// Publishes on `channels` (payload of `size` bytes) from `tx`, then lets `rx` handle for a while.
void Exchange(lcm::LCM* tx, lcm::LCM* rx, const std::vector<std::string>& channels, size_t size) {
  const std::vector<uint8_t> payload(size, 0x5a);
  for (const auto& c : channels) tx->publish(c, payload.data(), static_cast<unsigned>(size));
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < until) rx->handleTimeout(20);
}

const std::vector<std::string> kSent = {"UVMS0_NAV", "UVMS1_NAV", "UVMS0_NA", "UVMS0_NAVX",
                                        "SIM_TICK", "SIM_TIC", "SIM_TICKS", "A", "AB", "ABC"};

TEST(KernelFilter, OnlyTheListedChannelsReachTheProcess) {
  const std::string url = "udpm://239.255.76.67:17711?ttl=0";
  auto rx = OpenLcm(url);
  auto tx = OpenLcm(url);
  Counter all;
  rx->subscribe(".*", &Counter::Handle, &all);
  // Without a filter everything arrives.
  Exchange(tx.get(), rx.get(), kSent, 40);
  Exchange(tx.get(), rx.get(), kSent, 0);
  for (const auto& c : kSent) EXPECT_EQ(all.count[c], 2) << c;

  ASSERT_EQ(RestrictToChannels(rx.get(), {"UVMS0_NAV", "SIM_TICK", "AB"}), "");
  all = Counter();
  // Payloads of 0, 1, 3 and 40 bytes: the comparison never reads past the name's NUL, and a
  // datagram too short for one name is still judged against the others ("AB" with nothing
  // after it is shorter than "UVMS0_NAV").
  for (size_t size : {0, 1, 3, 40}) {
    Exchange(tx.get(), rx.get(), kSent, size);
  }
  EXPECT_EQ(all.count["UVMS0_NAV"], 4);
  EXPECT_EQ(all.count["SIM_TICK"], 4);
  EXPECT_EQ(all.count["AB"], 4);
  for (const auto& c : kSent) {
    if (c != "UVMS0_NAV" && c != "SIM_TICK" && c != "AB") {
      EXPECT_EQ(all.count[c], 0) << c;
    }
  }
  // A fragmented message (above LCM's 1400-byte datagram) on a listed channel arrives whole.
  all = Counter();
  Exchange(tx.get(), rx.get(), {"UVMS0_NAV"}, 5000);
  EXPECT_EQ(all.count["UVMS0_NAV"], 1);
  EXPECT_EQ(all.bytes["UVMS0_NAV"], 5000u);
  // The sender's own instance is untouched.
  Counter tx_all;
  tx->subscribe(".*", &Counter::Handle, &tx_all);
  Exchange(rx.get(), tx.get(), {"UVMS1_NAV"}, 8);
  EXPECT_EQ(tx_all.count["UVMS1_NAV"], 1);
}

TEST(KernelFilter, RefusesWhatItCannotFilter) {
  auto memq = OpenLcm("memq://");
  EXPECT_NE(RestrictToChannels(memq.get(), {"SIM_TICK"}), "");
  auto udpm = OpenLcm("udpm://239.255.76.67:17712?ttl=0");
  EXPECT_NE(RestrictToChannels(udpm.get(), {}), "");
  EXPECT_NE(RestrictToChannels(udpm.get(), {std::string(64, 'A')}), "");
  EXPECT_TRUE(ChannelFilterProgram({}).empty());
  EXPECT_FALSE(ChannelFilterProgram({"SIM_TICK"}).empty());
}

}  // namespace
}  // namespace uvms::bus
