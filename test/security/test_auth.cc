// The authentication trailer (common/bus auth.h): round trip, every single-bit flip refused,
// wrong sender for the channel, old sequence numbers, truncated trailers, key files, and that
// the typed decoders read a signed message as they read the bare payload.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/bus/auth.h"
#include "uvms/bus/validate.h"
#include "uvms/tick_t.hpp"

namespace uvms::bus {
namespace {

std::vector<uint8_t> Key(uint8_t fill = 7) { return std::vector<uint8_t>(32, fill); }

std::vector<uint8_t> TickBytes(int64_t k) {
  tick_t t{};
  t.utime = k * 100000;
  t.tick = k;
  t.dt = 0.1;
  t.nav_utime = t.ft_utime = t.joints_utime = -1;
  t.imu_utime = t.dvl_utime = t.depth_utime = t.ahrs_utime = t.usbl_utime = -1;
  t.modem_utime = -1;
  std::vector<uint8_t> b(static_cast<size_t>(t.getEncodedSize()));
  t.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::string Hex(const uint8_t* b, size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += d[b[i] >> 4];
    s += d[b[i] & 15];
  }
  return s;
}

// RFC 4231 ("Identifier and Test Vectors for HMAC-SHA-224, -256, -384, and -512"), section 4:
// test case 2 (a short key), 3 (50 bytes 0xdd under 20 bytes 0xaa) and 6 (a key longer than the
// 64-byte block, hashed first), HMAC-SHA-256 results.
TEST(HmacSha256, Rfc4231TestVectors) {
  uint8_t mac[kAuthMacBytes];
  const std::string jefe = "Jefe", what = "what do ya want for nothing?";
  HmacSha256(reinterpret_cast<const uint8_t*>(jefe.data()), jefe.size(),
             reinterpret_cast<const uint8_t*>(what.data()), what.size(), mac);
  EXPECT_EQ(Hex(mac, kAuthMacBytes), "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  const std::vector<uint8_t> k3(20, 0xaa), d3(50, 0xdd);
  HmacSha256(k3.data(), k3.size(), d3.data(), d3.size(), mac);
  EXPECT_EQ(Hex(mac, kAuthMacBytes), "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  const std::vector<uint8_t> k6(131, 0xaa);
  const std::string d6 = "Test Using Larger Than Block-Size Key - Hash Key First";
  HmacSha256(k6.data(), k6.size(), reinterpret_cast<const uint8_t*>(d6.data()), d6.size(), mac);
  EXPECT_EQ(Hex(mac, kAuthMacBytes), "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

// The trailer's code is HMAC-SHA256 over exactly the bytes docs/ICD.md gives: "uvms-bus-auth-1",
// u8 len(channel), channel, u8 n, sender id, seq (u64 big-endian), payload; consecutive
// messages (the keyed state reused) each match.
TEST(HmacSha256, TrailerCodeIsTheHmacOfTheDocumentedBytes) {
  const std::vector<uint8_t> key = Key(9);
  BusAuth plant(key, PlantSender(), 0x0102030405060708ull);
  for (int k = 0; k < 3; ++k) {
    const std::vector<uint8_t> payload = TickBytes(k);
    std::vector<uint8_t> wire;
    plant.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
    Trailer t;
    ASSERT_TRUE(ParseTrailer(wire.data(), wire.size(), &t));
    std::vector<uint8_t> framed;
    for (const char c : std::string("uvms-bus-auth-1")) framed.push_back(static_cast<uint8_t>(c));
    framed.push_back(8);
    for (const char c : std::string("SIM_TICK")) framed.push_back(static_cast<uint8_t>(c));
    framed.push_back(5);
    for (const char c : std::string("plant")) framed.push_back(static_cast<uint8_t>(c));
    const uint64_t seq = 0x0102030405060708ull + static_cast<uint64_t>(k);
    EXPECT_EQ(t.seq, seq);
    for (int i = 7; i >= 0; --i) framed.push_back(static_cast<uint8_t>(seq >> (8 * i)));
    framed.insert(framed.end(), payload.begin(), payload.end());
    uint8_t mac[kAuthMacBytes];
    HmacSha256(key.data(), key.size(), framed.data(), framed.size(), mac);
    EXPECT_EQ(Hex(t.mac, kAuthMacBytes), Hex(mac, kAuthMacBytes)) << "message " << k;
  }
}

TEST(Trailer, RoundTripGivesThePayloadBack) {
  BusAuth plant(Key(), PlantSender(), 1000);
  BusAuth ctrl(Key(), CtrlSender("UVMS1"), 5);
  const std::vector<uint8_t> payload = TickBytes(3);
  std::vector<uint8_t> wire;
  plant.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
  ASSERT_EQ(wire.size(), payload.size() + PlantSender().size() + kAuthFixedBytes);
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), wire.begin()));
  Trailer t;
  ASSERT_TRUE(ParseTrailer(wire.data(), wire.size(), &t));
  EXPECT_EQ(t.sender, "plant");
  EXPECT_EQ(t.seq, 1000u);
  EXPECT_EQ(t.payload_size, payload.size());
  const BusAuth::Verdict v = ctrl.Verify("SIM_TICK", wire.data(), wire.size());
  ASSERT_TRUE(v.ok) << AuthDropName(v.reason);
  EXPECT_EQ(v.payload_size, payload.size());
  EXPECT_EQ(v.sender, "plant");
}

TEST(Trailer, EverySingleBitFlipIsRefused) {
  BusAuth plant(Key(), PlantSender(), 1);
  const std::vector<uint8_t> payload = TickBytes(9);
  std::vector<uint8_t> wire;
  plant.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
  int refused = 0, bits = 0;
  for (size_t byte = 0; byte < wire.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      BusAuth rx(Key(), CtrlSender("UVMS0"), 1);  // fresh state: a flip, not a replay
      std::vector<uint8_t> bad = wire;
      bad[byte] ^= static_cast<uint8_t>(1u << bit);
      ++bits;
      const BusAuth::Verdict v = rx.Verify("SIM_TICK", bad.data(), bad.size());
      if (!v.ok) ++refused;
      else ADD_FAILURE() << "flip of bit " << bit << " of byte " << byte << " accepted";
    }
  }
  EXPECT_EQ(refused, bits);
  EXPECT_EQ(bits, static_cast<int>(wire.size()) * 8);
  std::cout << refused << " of " << bits << " single-bit flips of a " << wire.size()
            << "-byte signed tick refused\n";
  // The channel name is covered too.
  BusAuth rx(Key(), CtrlSender("UVMS0"), 1);
  EXPECT_EQ(rx.Verify("SIM_TOCK", wire.data(), wire.size()).reason, AuthDrop::kBadMac);
}

TEST(Trailer, WrongKeyIsABadMac) {
  BusAuth forger(Key(9), PlantSender(), 1);
  BusAuth rx(Key(7), CtrlSender("UVMS0"), 1);
  const std::vector<uint8_t> payload = TickBytes(1);
  std::vector<uint8_t> wire;
  forger.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
  const BusAuth::Verdict v = rx.Verify("SIM_TICK", wire.data(), wire.size());
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.reason, AuthDrop::kBadMac);
}

TEST(Trailer, WrongSenderForTheChannelIsRefused) {
  BusAuth ctrl1(Key(), CtrlSender("UVMS1"), 1);
  BusAuth plant(Key(), PlantSender(), 1);
  const std::vector<uint8_t> payload = TickBytes(1);
  std::vector<uint8_t> wire;
  // UVMS1's controller signs a tick: valid code, wrong owner.
  ctrl1.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
  EXPECT_EQ(plant.Verify("SIM_TICK", wire.data(), wire.size()).reason, AuthDrop::kWrongSender);
  // ... and a command for UVMS2.
  ctrl1.Sign("UVMS2_CMD", payload.data(), payload.size(), &wire);
  EXPECT_EQ(plant.Verify("UVMS2_CMD", wire.data(), wire.size()).reason, AuthDrop::kWrongSender);
  ctrl1.Sign("UVMS1_CMD", payload.data(), payload.size(), &wire);
  EXPECT_TRUE(plant.Verify("UVMS1_CMD", wire.data(), wire.size()).ok);
  // Anyone with the key may report an event.
  ctrl1.Sign("SIM_EVENT", payload.data(), payload.size(), &wire);
  EXPECT_TRUE(plant.Verify("SIM_EVENT", wire.data(), wire.size()).ok);
}

TEST(Trailer, ChannelOwnersFollowTheIcd) {
  EXPECT_EQ(ChannelOwners("SIM_TICK"), std::vector<std::string>{"plant"});
  EXPECT_EQ(ChannelOwners("SIM_TRUTH"), std::vector<std::string>{"plant"});
  EXPECT_EQ(ChannelOwners("UVMS3_CMD"), std::vector<std::string>{"ctrl:UVMS3"});
  EXPECT_EQ(ChannelOwners("A_B_CTRL"), std::vector<std::string>{"ctrl:A_B"});
  EXPECT_EQ(ChannelOwners("UVMS0_NAV"), (std::vector<std::string>{"plant", "nav:UVMS0"}));
  EXPECT_EQ(ChannelOwners("UVMS0_NAV_STATUS"), std::vector<std::string>{"nav:UVMS0"});
  EXPECT_EQ(ChannelOwners("UVMS0_IMU"), std::vector<std::string>{"plant"});
  EXPECT_EQ(ChannelOwners("UVMS0_MODEM_RX"), std::vector<std::string>{"acomms"});
  EXPECT_EQ(ChannelOwners("UVMS0_MODEM_TX"), std::vector<std::string>{"ctrl:UVMS0"});
  EXPECT_TRUE(ChannelOwners("SIM_EVENT").empty());
  EXPECT_TRUE(ChannelOwners("_CMD").empty());  // no vehicle name: no owner
}

TEST(Trailer, OldOrRepeatedSequenceNumbersAreReplays) {
  BusAuth ctrl(Key(), CtrlSender("UVMS1"), 100);
  BusAuth plant(Key(), PlantSender(), 1);
  const std::vector<uint8_t> payload = TickBytes(1);
  std::vector<uint8_t> m1, m2, m3;
  ctrl.Sign("UVMS1_CMD", payload.data(), payload.size(), &m1);  // seq 100
  ctrl.Sign("UVMS1_CMD", payload.data(), payload.size(), &m2);  // seq 101
  ctrl.Sign("UVMS1_CTRL", payload.data(), payload.size(), &m3);  // seq 102, another channel
  EXPECT_TRUE(plant.Verify("UVMS1_CMD", m2.data(), m2.size()).ok);
  EXPECT_EQ(plant.Verify("UVMS1_CMD", m2.data(), m2.size()).reason, AuthDrop::kReplay);
  EXPECT_EQ(plant.Verify("UVMS1_CMD", m1.data(), m1.size()).reason, AuthDrop::kReplay);
  // Per channel: the newest seq on UVMS1_CTRL is its own.
  EXPECT_TRUE(plant.Verify("UVMS1_CTRL", m3.data(), m3.size()).ok);
  // A re-publication (lockstep retransmit) is a new message with a new seq: accepted.
  std::vector<uint8_t> m4;
  ctrl.Sign("UVMS1_CMD", payload.data(), payload.size(), &m4);
  EXPECT_TRUE(plant.Verify("UVMS1_CMD", m4.data(), m4.size()).ok);
  // A restarted controller numbers from its start time: above its predecessor's.
  BusAuth restarted(Key(), CtrlSender("UVMS1"));
  std::vector<uint8_t> m5;
  restarted.Sign("UVMS1_CMD", payload.data(), payload.size(), &m5);
  EXPECT_TRUE(plant.Verify("UVMS1_CMD", m5.data(), m5.size()).ok);
}

TEST(Trailer, EachSubscriptionJudgesReplaysOnItsOwn) {
  // Two subscriptions to one channel in one process (uvms_cmd_player: a lockstep client per
  // vehicle) both get every datagram: the second copy is not a replay for the second one.
  BusAuth plant(Key(), PlantSender(), 10);
  BusAuth player(Key(), "tool:uvms_cmd_player", 1);
  const std::vector<uint8_t> payload = TickBytes(2);
  std::vector<uint8_t> wire;
  plant.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
  BusAuth::ReceiveState a, b;
  EXPECT_TRUE(player.Verify("SIM_TICK", wire.data(), wire.size(), &a).ok);
  EXPECT_TRUE(player.Verify("SIM_TICK", wire.data(), wire.size(), &b).ok);
  EXPECT_EQ(player.Verify("SIM_TICK", wire.data(), wire.size(), &a).reason, AuthDrop::kReplay);
  EXPECT_EQ(player.Verify("SIM_TICK", wire.data(), wire.size(), &b).reason, AuthDrop::kReplay);
}

TEST(Trailer, TruncatedOrMissingTrailerIsRefused) {
  BusAuth plant(Key(), PlantSender(), 1);
  const std::vector<uint8_t> payload = TickBytes(4);
  std::vector<uint8_t> wire;
  plant.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
  for (size_t cut = 1; cut <= wire.size() - payload.size(); ++cut) {
    BusAuth rx(Key(), CtrlSender("UVMS0"), 1);
    const BusAuth::Verdict v = rx.Verify("SIM_TICK", wire.data(), wire.size() - cut);
    EXPECT_FALSE(v.ok) << "cut " << cut;
    EXPECT_EQ(v.reason, AuthDrop::kNoTrailer) << "cut " << cut;
  }
  BusAuth rx(Key(), CtrlSender("UVMS0"), 1);
  EXPECT_EQ(rx.Verify("SIM_TICK", payload.data(), payload.size()).reason, AuthDrop::kNoTrailer);
  EXPECT_EQ(rx.Verify("SIM_TICK", nullptr, 0).reason, AuthDrop::kNoTrailer);
}

TEST(Trailer, DecodersReadASignedMessageAsTheBarePayload) {
  // The generated decode and the project's validating Decode ignore the trailing bytes: tools
  // read logs with or without trailers.
  actuator_cmd_t cmd{};
  cmd.utime = 100000;
  cmd.tick = 1;
  cmd.num_thrusters = 8;
  cmd.thrust.assign(8, 1.5);
  cmd.num_joints = 4;
  cmd.joint_torque.assign(4, -0.25);
  cmd.num_joint_refs = 0;
  std::vector<uint8_t> bare(static_cast<size_t>(cmd.getEncodedSize()));
  cmd.encode(bare.data(), 0, static_cast<int>(bare.size()));
  BusAuth ctrl(Key(), CtrlSender("UVMS0"), 1);
  std::vector<uint8_t> wire;
  ctrl.Sign("UVMS0_CMD", bare.data(), bare.size(), &wire);
  actuator_cmd_t a{}, b{};
  ASSERT_EQ(a.decode(bare.data(), 0, static_cast<int>(bare.size())), static_cast<int>(bare.size()));
  ASSERT_EQ(b.decode(wire.data(), 0, static_cast<int>(wire.size())), static_cast<int>(bare.size()));
  EXPECT_EQ(a.thrust, b.thrust);
  EXPECT_EQ(a.joint_torque, b.joint_torque);
  actuator_cmd_t c{};
  EXPECT_EQ(Decode(wire.data(), static_cast<int>(wire.size()), "UVMS0_CMD", &c), "");
  EXPECT_EQ(c.thrust, a.thrust);
}

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/uvms_keyfile_" + std::to_string(::getpid());
    ::mkdir(dir_.c_str(), 0700);
  }
  std::string Write(const std::string& name, size_t bytes, mode_t mode) {
    const std::string p = dir_ + "/" + name;
    std::remove(p.c_str());
    std::ofstream(p, std::ios::binary) << std::string(bytes, 'k');
    ::chmod(p.c_str(), mode);
    return p;
  }
  std::string Error(const std::string& path) {
    try {
      ReadBusKeyFile(path);
    } catch (const BusKeyError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(KeyFile, A0600FileOf32BytesIsTheKey) {
  EXPECT_EQ(ReadBusKeyFile(Write("good", 32, 0600)).size(), 32u);
  EXPECT_EQ(ReadBusKeyFile(Write("ro", 64, 0400)).size(), 64u);
}

TEST_F(KeyFile, GroupOrOtherAccessIsRefusedWithTheFix) {
  const std::string p = Write("open", 32, 0644);
  const std::string e = Error(p);
  EXPECT_NE(e.find(p), std::string::npos) << e;
  EXPECT_NE(e.find("0644"), std::string::npos) << e;
  EXPECT_NE(e.find("chmod 600"), std::string::npos) << e;
  EXPECT_NE(Error(Write("group", 32, 0640)).find("chmod 600"), std::string::npos);
  EXPECT_NE(Error(Write("gw", 32, 0620)).find("chmod 600"), std::string::npos);
}

TEST_F(KeyFile, ShortLongOrMissingKeysAreRefused) {
  EXPECT_NE(Error(Write("short", 31, 0600)).find("holds 31 bytes, expected 32 to 4096"),
            std::string::npos);
  EXPECT_NE(Error(Write("empty", 0, 0600)).find("holds 0 bytes"), std::string::npos);
  EXPECT_NE(Error(Write("long", 4097, 0600)).find("holds 4097 bytes"), std::string::npos);
  EXPECT_NE(Error(dir_ + "/none").find("cannot be opened"), std::string::npos);
  EXPECT_NE(Error(dir_).find("not a regular file"), std::string::npos);
}

TEST(SourceAllowlist, ParsesAndRefusesBadEntries) {
  const SourceAllowlist a = ParseSourceAllowlist("SIM_TICK=10.213.0.2;UVMS1_CMD=10.213.0.4,10.213.0.5");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.at("SIM_TICK"), std::vector<uint32_t>{0x0ad50002u});
  EXPECT_EQ(a.at("UVMS1_CMD").size(), 2u);
  EXPECT_THROW(ParseSourceAllowlist("SIM_TICK"), std::invalid_argument);
  EXPECT_THROW(ParseSourceAllowlist("SIM_TICK=10.213.0"), std::invalid_argument);
  EXPECT_THROW(ParseSourceAllowlist("=10.0.0.1"), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::bus
