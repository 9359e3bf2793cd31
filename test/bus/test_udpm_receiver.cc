// UdpmReceiver: reads LCM's udpm:// datagrams in the calling thread and hands its handlers
// exactly what an LCM subscriber gets (short and fragmented messages, byte for byte), drops
// what is not LCM's, and keeps two senders' fragments apart.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "uvms/bus/kernel_filter.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/udpm_receiver.h"

namespace uvms::bus {
namespace {

const char* kGroup = "239.255.76.67";

struct Seen {
  std::map<std::string, std::vector<std::vector<uint8_t>>> messages;
  UdpmReceiver::Handler Handler() {
    return [this](const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      const auto* p = static_cast<const uint8_t*>(rbuf->data);
      messages[channel].emplace_back(p, p + rbuf->data_size);
    };
  }
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    Handler()(rbuf, channel);
  }
};

std::vector<uint8_t> Payload(size_t size, int salt) {
  std::vector<uint8_t> p(size);
  for (size_t i = 0; i < size; ++i) p[i] = static_cast<uint8_t>((i * 131 + salt * 17) & 0xff);
  return p;
}

// Lets `rx` (and the reference LCM subscriber `ref`) handle until both saw `n` messages or 2 s.
void Drain(UdpmReceiver* rx, const Seen& seen, lcm::LCM* ref, const Seen& ref_seen, size_t n) {
  auto count = [](const Seen& s) {
    size_t c = 0;
    for (const auto& [ch, m] : s.messages) c += m.size();
    return c;
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < until && (count(seen) < n || count(ref_seen) < n)) {
    rx->Handle(5);
    if (ref != nullptr) ref->handleTimeout(5);
  }
}

TEST(UdpmReceiver, DeliversWhatAnLcmSubscriberGetsByteForByte) {
  const int port = 17740;
  const std::string url = "udpm://" + std::string(kGroup) + ":" + std::to_string(port) + "?ttl=0";
  std::string why;
  auto rx = UdpmReceiver::Open(kGroup, port, &why);
  ASSERT_NE(rx, nullptr) << why;
  Seen seen, ref_seen;
  rx->Subscribe("UVMS0_NAV", seen.Handler());
  rx->Subscribe("BIG", seen.Handler());
  rx->Subscribe("EMPTY", seen.Handler());
  auto ref = OpenLcm(url);
  ref->subscribe("UVMS0_NAV|BIG|EMPTY", &Seen::Handle, &ref_seen);
  auto tx = OpenLcm(url);
  // Short messages up to LCM's datagram limit, and fragmented ones of 2, 4 and 74 fragments.
  const std::vector<size_t> sizes = {1, 100, 1300, 1500, 5000, 100000};
  size_t sent = 0;
  for (size_t i = 0; i < sizes.size(); ++i) {
    const auto p = Payload(sizes[i], static_cast<int>(i));
    tx->publish(i % 2 == 0 ? "UVMS0_NAV" : "BIG", p.data(), static_cast<unsigned>(p.size()));
    tx->publish("UVMS1_NAV", p.data(), static_cast<unsigned>(p.size()));  // nobody's
    ++sent;
  }
  tx->publish("EMPTY", nullptr, 0);
  ++sent;
  Drain(rx.get(), seen, ref.get(), ref_seen, sent);
  EXPECT_EQ(seen.messages, ref_seen.messages);
  ASSERT_EQ(seen.messages["UVMS0_NAV"].size(), 3u);
  ASSERT_EQ(seen.messages["BIG"].size(), 3u);
  ASSERT_EQ(seen.messages["EMPTY"].size(), 1u);
  EXPECT_TRUE(seen.messages["EMPTY"][0].empty());
  EXPECT_EQ(seen.messages["BIG"][2], Payload(100000, 5));
  EXPECT_EQ(seen.messages.count("UVMS1_NAV"), 0u);
  EXPECT_EQ(rx->malformed(), 0);
  EXPECT_EQ(rx->incomplete(), 0);
  EXPECT_EQ(rx->channels(), (std::vector<std::string>{"UVMS0_NAV", "BIG", "EMPTY"}));
  // Nothing more: Handle times out with 0.
  EXPECT_EQ(rx->Handle(10), 0);
}

// Raw datagrams to the group, from a socket of this test.
class RawSender {
 public:
  explicit RawSender(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    unsigned char ttl = 0;
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl));
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, kGroup, &to_.sin_addr);
  }
  ~RawSender() { ::close(fd_); }
  void Send(const std::vector<uint8_t>& d) {
    ::sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof(to_));
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

void Put32(std::vector<uint8_t>* d, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) d->push_back(static_cast<uint8_t>(v >> s));
}
void Put16(std::vector<uint8_t>* d, uint16_t v) {
  d->push_back(static_cast<uint8_t>(v >> 8));
  d->push_back(static_cast<uint8_t>(v));
}
void PutText(std::vector<uint8_t>* d, const std::string& s, bool nul = true) {
  d->insert(d->end(), s.begin(), s.end());
  if (nul) d->push_back(0);
}
std::vector<uint8_t> Short(uint32_t seq, const std::string& channel, const std::string& body) {
  std::vector<uint8_t> d;
  Put32(&d, 0x4c433032);
  Put32(&d, seq);
  PutText(&d, channel);
  PutText(&d, body, false);
  return d;
}
std::vector<uint8_t> Fragment(uint32_t seq, uint32_t total, uint32_t offset, uint16_t no,
                              uint16_t count, const std::string& channel,
                              const std::string& body) {
  std::vector<uint8_t> d;
  Put32(&d, 0x4c433033);
  Put32(&d, seq);
  Put32(&d, total);
  Put32(&d, offset);
  Put16(&d, no);
  Put16(&d, count);
  if (no == 0) PutText(&d, channel);
  PutText(&d, body, false);
  return d;
}

std::string Text(const std::vector<uint8_t>& v) { return std::string(v.begin(), v.end()); }

TEST(UdpmReceiver, DropsWhatIsNotLcmAndKeepsTwoSendersFragmentsApart) {
  const int port = 17741;
  std::string why;
  auto rx = UdpmReceiver::Open(kGroup, port, &why);
  ASSERT_NE(rx, nullptr) << why;
  Seen seen;
  rx->Subscribe("CH", seen.Handler());
  RawSender a(port), b(port);
  // Not LCM's: too short, a wrong magic, a channel without its NUL, a fragment numbered past
  // its count, a fragment whose data runs past the message's size.
  a.Send({1, 2, 3});
  a.Send(Short(1, "CH", "x"));  // the one good one among them
  std::vector<uint8_t> bad_magic = Short(2, "CH", "payload");
  bad_magic[3] = '9';
  a.Send(bad_magic);
  std::vector<uint8_t> no_nul;
  Put32(&no_nul, 0x4c433032);
  Put32(&no_nul, 3);
  PutText(&no_nul, "CH", false);
  a.Send(no_nul);
  a.Send(Fragment(4, 10, 0, 2, 2, "CH", "0123456789"));
  a.Send(Fragment(5, 4, 0, 0, 2, "CH", "0123456789"));
  // Two senders' fragmented messages, interleaved; the same sequence number on purpose.
  a.Send(Fragment(7, 10, 0, 0, 2, "CH", "AAAAA"));
  b.Send(Fragment(7, 6, 0, 0, 2, "CH", "bbb"));
  b.Send(Fragment(7, 6, 3, 1, 2, "", "BBB"));
  a.Send(Fragment(7, 10, 5, 1, 2, "", "aaaaa"));
  // A message of which one fragment is lost, then the same sender's next one.
  a.Send(Fragment(8, 8, 0, 0, 2, "CH", "LOST"));
  a.Send(Short(9, "CH", "after"));
  a.Send(Fragment(10, 4, 0, 0, 2, "CH", "ne"));
  a.Send(Fragment(10, 4, 2, 1, 2, "", "xt"));
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < until && seen.messages["CH"].size() < 5) rx->Handle(5);
  const auto& m = seen.messages["CH"];
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(Text(m[0]), "x");  // the one good short message among the bad ones
  EXPECT_EQ(Text(m[1]), "bbbBBB");
  EXPECT_EQ(Text(m[2]), "AAAAAaaaaa");
  EXPECT_EQ(Text(m[3]), "after");
  EXPECT_EQ(Text(m[4]), "next");
  EXPECT_EQ(rx->malformed(), 5);
  // The lost message was not complete when the next fragmented one of its sender began (a
  // short message in between does not end it, as in LCM, whose short path does not touch the
  // fragment buffers).
  EXPECT_EQ(rx->incomplete(), 1);
}

TEST(UdpmReceiver, TheKernelFilterKeepsOnlyTheSubscribedChannels) {
  const int port = 17742;
  const std::string url = "udpm://" + std::string(kGroup) + ":" + std::to_string(port) + "?ttl=0";
  std::string why;
  auto rx = UdpmReceiver::Open(kGroup, port, &why);
  ASSERT_NE(rx, nullptr) << why;
  Seen seen;
  rx->Subscribe("SIM_TICK", seen.Handler());
  rx->Subscribe("UVMS0_NAV", seen.Handler());
  ASSERT_EQ(RestrictSocketToChannels(rx->fd(), rx->channels()), "");
  auto tx = OpenLcm(url);
  const auto p = Payload(40, 1);
  for (const char* c : {"UVMS1_NAV", "SIM_TICK", "UVMS0_NA", "UVMS0_NAV", "SIM_TRUTH"}) {
    tx->publish(c, p.data(), static_cast<unsigned>(p.size()));
  }
  // Only the two subscribed datagrams reach the socket: Handle reads 2 datagrams in all.
  int read = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < until && read < 2) read += rx->Handle(5);
  EXPECT_EQ(rx->Handle(50), 0);
  EXPECT_EQ(read, 2);
  EXPECT_EQ(seen.messages["SIM_TICK"].size(), 1u);
  EXPECT_EQ(seen.messages["UVMS0_NAV"].size(), 1u);
}

// What uvms_plant and uvms_ctrl do with the LCM instance they no longer read: its socket leaves
// the group and gets nothing, while a receiver of the same process still gets everything.
TEST(UdpmReceiver, ASilencedLcmInstanceHearsNothingWhileTheReceiverHearsAll) {
  const int port = 17744;
  const std::string url = "udpm://" + std::string(kGroup) + ":" + std::to_string(port) + "?ttl=0";
  auto quiet = OpenLcm(url);
  Seen lcm_seen, rx_seen;
  quiet->subscribe(".*", &Seen::Handle, &lcm_seen);
  std::string why;
  auto rx = UdpmReceiver::Open(kGroup, port, &why);
  ASSERT_NE(rx, nullptr) << why;
  rx->Subscribe("A", rx_seen.Handler());
  auto tx = OpenLcm(url);
  const auto p = Payload(30, 2);
  auto exchange = [&] {
    tx->publish("A", p.data(), static_cast<unsigned>(p.size()));
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
    while (std::chrono::steady_clock::now() < until) {
      quiet->handleTimeout(5);
      rx->Handle(5);
    }
  };
  exchange();
  EXPECT_EQ(lcm_seen.messages["A"].size(), 1u);  // before: both hear it
  EXPECT_EQ(rx_seen.messages["A"].size(), 1u);
  ASSERT_EQ(SilenceLcmReceiveSocket(quiet.get()), "");
  exchange();
  exchange();
  EXPECT_EQ(lcm_seen.messages["A"].size(), 1u) << "the silenced instance still receives";
  EXPECT_EQ(rx_seen.messages["A"].size(), 3u);
  // An instance that OpenLcm did not make (memq://) cannot be silenced, and says why.
  lcm::LCM memq("memq://");
  EXPECT_NE(SilenceLcmReceiveSocket(&memq), "");
}

TEST(UdpmReceiver, OpenSaysWhyNot) {
  std::string why;
  EXPECT_EQ(UdpmReceiver::Open("not-an-address", 17743, &why), nullptr);
  EXPECT_NE(why.find("not-an-address"), std::string::npos) << why;
}

}  // namespace
}  // namespace uvms::bus
