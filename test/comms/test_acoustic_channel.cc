// The acoustic channel model alone (common/acomms): delay, collisions, half duplex, loss rate,
// determinism, refused frames; the trajectory frame's quantisation.
#include <gtest/gtest.h>

#include <cmath>

#include "uvms/acomms/channel.h"
#include "uvms/acomms/frame_codec.h"

namespace uvms::acomms {
namespace {

ChannelConfig Config(int n, double loss = 0.0, uint64_t seed = 7) {
  ChannelConfig c;
  c.num_modems = n;
  c.modem.name = "test";
  c.modem.bit_rate_bps = 640.0;
  c.modem.max_payload_bytes = 64;
  c.modem.header_bytes = 4;
  c.modem.overhead_s = 0.25;
  c.modem.max_range_m = 2000.0;
  c.modem.range_loss_width_m = 100.0;
  c.sound_speed_m_s = 1500.0;
  c.loss_rate = loss;
  c.seed = seed;
  return c;
}

Frame Make(int src, int64_t t, int bytes = 32, int dst = kBroadcast) {
  Frame f;
  f.src = src;
  f.dst = dst;
  f.hand_utime = t;
  f.payload.assign(static_cast<size_t>(bytes), static_cast<uint8_t>(src + 1));
  return f;
}

constexpr int64_t kPhysicsStepUs = 5000;  // the plant's default physics step, 5 ms

TEST(AcousticChannel, DelayIsRangeOverSoundSpeedPlusAirtime) {
  AcousticChannel ch(Config(2));
  const std::vector<Eigen::Vector3d> pos = {Eigen::Vector3d(0, 0, 10), Eigen::Vector3d(600, 800, 10)};
  const int64_t t0 = 1'000'000;
  ASSERT_EQ(ch.Transmit(Make(0, t0), pos), "");
  const double expected = 1.0 + 1000.0 / 1500.0 + (0.25 + 8.0 * (4 + 32) / 640.0);
  EXPECT_TRUE(ch.DeliverUpTo(t0 + ToUtime(expected - 1.0) - kPhysicsStepUs).empty());
  const auto d = ch.DeliverUpTo(10'000'000);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].receiver, 1);
  EXPECT_EQ(d[0].send_utime, t0);
  EXPECT_NEAR(static_cast<double>(d[0].arrival_utime) * 1e-6, expected, kPhysicsStepUs * 1e-6);
  EXPECT_NEAR(static_cast<double>(d[0].arrival_utime) * 1e-6, expected, 2e-6);  // to the microsecond
  EXPECT_EQ(d[0].payload, Make(0, t0).payload);
}

TEST(AcousticChannel, FramesThatOverlapAtAReceiverAreBothLost) {
  AcousticChannel ch(Config(3));
  // 0 and 1 at 150 m on either side of 2: their frames reach 2 at the same time.
  const std::vector<Eigen::Vector3d> pos = {Eigen::Vector3d(-150, 0, 0), Eigen::Vector3d(150, 0, 0),
                                            Eigen::Vector3d(0, 0, 0)};
  ASSERT_EQ(ch.Transmit(Make(0, 0), pos), "");
  ASSERT_EQ(ch.Transmit(Make(1, 100'000), pos), "");  // 0.1 s later: still overlapping at 2
  const auto d = ch.DeliverUpTo(20'000'000);
  for (const auto& x : d) EXPECT_NE(x.receiver, 2) << "a collided frame was delivered";
  int collided = 0;
  for (const auto& [x, cause] : ch.last_resolved()) {
    if (x.receiver == 2) {
      EXPECT_EQ(cause, LossCause::kCollision);
      ++collided;
    }
  }
  EXPECT_EQ(collided, 2);
  EXPECT_EQ(ch.stats().lost_collision, 2);
}

TEST(AcousticChannel, FramesThatDoNotOverlapBothArrive) {
  AcousticChannel ch(Config(3));
  const std::vector<Eigen::Vector3d> pos = {Eigen::Vector3d(-150, 0, 0), Eigen::Vector3d(150, 0, 0),
                                            Eigen::Vector3d(0, 0, 0)};
  const int64_t air = ToUtime(ch.Airtime(32));
  ASSERT_EQ(ch.Transmit(Make(0, 0), pos), "");
  ASSERT_EQ(ch.Transmit(Make(1, air + 1000), pos), "");  // starts just after the first ends
  const auto d = ch.DeliverUpTo(20'000'000);
  int at2 = 0;
  for (const auto& x : d) at2 += x.receiver == 2 ? 1 : 0;
  EXPECT_EQ(at2, 2);
  EXPECT_EQ(ch.stats().lost_collision, 0);
}

TEST(AcousticChannel, AModemThatTransmitsCannotReceive) {
  AcousticChannel ch(Config(2));
  const std::vector<Eigen::Vector3d> pos = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(15, 0, 0)};
  ASSERT_EQ(ch.Transmit(Make(0, 0), pos), "");
  ASSERT_EQ(ch.Transmit(Make(1, 200'000), pos), "");  // 1 starts sending while 0's frame arrives
  EXPECT_TRUE(ch.DeliverUpTo(20'000'000).empty());
  EXPECT_EQ(ch.stats().lost_half_duplex, 2);
}

TEST(AcousticChannel, AModemSendsOneFrameAtATime) {
  AcousticChannel ch(Config(2));
  const std::vector<Eigen::Vector3d> pos = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(15, 0, 0)};
  ASSERT_EQ(ch.Transmit(Make(0, 0), pos), "");
  ASSERT_EQ(ch.Transmit(Make(0, 0), pos), "");  // queued behind the first
  const auto d = ch.DeliverUpTo(20'000'000);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[1].send_utime, ToUtime(ch.Airtime(32)));
}

TEST(AcousticChannel, LossRateOverManyFramesMatchesItsValue) {
  for (const double p : {0.1, 0.3}) {
    AcousticChannel ch(Config(2, p));
    const std::vector<Eigen::Vector3d> pos = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 0, 0)};
    const int n = 20000;
    const int64_t every = ToUtime(ch.Airtime(32)) + 10'000;
    int64_t delivered = 0;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(ch.Transmit(Make(0, i * every), pos), "");
      delivered += static_cast<int64_t>(ch.DeliverUpTo((i + 1) * every).size());
    }
    delivered += static_cast<int64_t>(ch.DeliverUpTo(int64_t{n + 10} * every).size());
    const double lost = 1.0 - static_cast<double>(delivered) / n;
    const double sigma = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(lost, p, 4.0 * sigma) << "configured " << p;
    EXPECT_EQ(ch.stats().lost_random, n - delivered);
    EXPECT_EQ(ch.stats().lost_collision + ch.stats().lost_half_duplex, 0);
  }
}

TEST(AcousticChannel, LossGrowsWithRange) {
  AcousticChannel ch(Config(2, 0.1));
  EXPECT_NEAR(ch.LossProbability(0.0), 0.1, 1e-6);
  EXPECT_NEAR(ch.LossProbability(2000.0), 1.0 - 0.9 * 0.5, 1e-12);
  EXPECT_GT(ch.LossProbability(2500.0), 0.99);
  EXPECT_LT(ch.LossProbability(1000.0), ch.LossProbability(1900.0));
}

TEST(AcousticChannel, TheSameSeedGivesTheSameDeliveries) {
  auto run = [](uint64_t seed) {
    AcousticChannel ch(Config(4, 0.3, seed));
    std::vector<Eigen::Vector3d> pos;
    for (int i = 0; i < 4; ++i) pos.emplace_back(100.0 * i, 0, 0);
    std::vector<int64_t> arrivals;
    for (int k = 0; k < 400; ++k) {
      const int64_t t = int64_t{k} * 100'000;
      if (k % 7 == 0) ch.Transmit(Make(k % 4, t), pos);
      for (const auto& d : ch.DeliverUpTo(t + 100'000)) {
        arrivals.push_back(d.arrival_utime * 8 + d.receiver);
      }
    }
    return arrivals;
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(AcousticChannel, AnOversizedFrameIsRefused) {
  AcousticChannel ch(Config(2));
  const std::vector<Eigen::Vector3d> pos(2, Eigen::Vector3d::Zero());
  const std::string why = ch.Transmit(Make(0, 0, 65), pos);
  EXPECT_NE(why.find("65 bytes"), std::string::npos) << why;
  EXPECT_NE(why.find("at most 64"), std::string::npos) << why;
  EXPECT_EQ(ch.stats().refused, 1);
  EXPECT_EQ(ch.stats().frames_sent, 0);
  EXPECT_TRUE(ch.DeliverUpTo(100'000'000).empty());
  EXPECT_EQ(ch.Transmit(Make(0, 0, 64), pos), "");
}

TEST(TrajectoryFrame, RoundTripWithinItsResolution) {
  TrajectoryState s;
  s.t = 123.4567;
  s.x << 12.3456, -7.891, 10.002, 0.01, -0.02, 3.1;
  s.xdot << 0.1234, -0.05, 0.001, 0.002, -0.003, 0.0451;
  const auto bytes = EncodeTrajectoryState(s);
  ASSERT_EQ(static_cast<int>(bytes.size()), kTrajectoryFrameBytes);
  TrajectoryState r;
  ASSERT_TRUE(DecodeTrajectoryState(bytes, &r));
  EXPECT_NEAR(r.t, s.t, kTimeResolutionS);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.x(i), s.x(i), kPositionResolutionM);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(r.x(i), s.x(i), kAngleResolutionRad);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.xdot(i), s.xdot(i), kVelocityResolution);
  std::vector<uint8_t> other = bytes;
  other[0] = 0;
  EXPECT_FALSE(DecodeTrajectoryState(other, &r));
  other = bytes;
  other.pop_back();
  EXPECT_FALSE(DecodeTrajectoryState(other, &r));
}

}  // namespace
}  // namespace uvms::acomms
