// RawSensorSync (raw_sensor_sync.h): a tick is held once, on every channel it names, the
// message with the named utime and every earlier seq not taken yet are held; Take returns them
// in seq order and leaves later ones for the next tick; re-publications (same seq) are ignored,
// also after they were taken; with allow_gaps (real time) missing messages are skipped and
// counted.
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "uvms/bus/raw_sensor_sync.h"

namespace uvms::bus {
namespace {

constexpr int64_t kDtUs = 100000;

// Message seq k of a channel at utime k * kDtUs (the packet of tick k).
template <class Msg>
Msg At(int64_t seq) {
  Msg m{};
  m.seq = seq;
  m.utime = seq * kDtUs;
  return m;
}
imu_t Imu(int64_t seq) { return At<imu_t>(seq); }
dvl_t Dvl(int64_t seq) { return At<dvl_t>(seq); }
depth_t Depth(int64_t seq) { return At<depth_t>(seq); }
ahrs_t Ahrs(int64_t seq) { return At<ahrs_t>(seq); }
usbl_t Usbl(int64_t seq) { return At<usbl_t>(seq); }

// A tick naming nothing (every raw utime -1).
tick_t NoneNamed(int64_t k) {
  tick_t t{};
  t.tick = k;
  t.utime = k * kDtUs;
  t.dt = 0.1;
  t.lockstep = true;
  t.nav_utime = t.ft_utime = t.joints_utime = -1;
  t.imu_utime = t.dvl_utime = t.depth_utime = t.ahrs_utime = t.usbl_utime = -1;
  return t;
}

// A tick naming the IMU packet with `imu_seq` only.
tick_t ImuTick(int64_t imu_seq) {
  tick_t t = NoneNamed(imu_seq);
  t.imu_utime = imu_seq * kDtUs;
  return t;
}

// A tick naming message `seq` on every raw channel.
tick_t AllTick(int64_t seq) {
  tick_t t = NoneNamed(seq);
  t.imu_utime = t.dvl_utime = t.depth_utime = t.ahrs_utime = t.usbl_utime = seq * kDtUs;
  return t;
}

template <class Msg>
std::vector<int64_t> Seqs(const std::vector<Msg>& v) {
  std::vector<int64_t> s;
  for (const auto& m : v) s.push_back(m.seq);
  return s;
}

using V = std::vector<int64_t>;

TEST(RawSensorSync, InOrderMessagesAreHeldAndTakenTickByTick) {
  RawSensorSync sync;
  for (int64_t k = 0; k < 5; ++k) {
    EXPECT_FALSE(sync.Holds(AllTick(k))) << k;
    sync.Add(Imu(k));
    sync.Add(Dvl(k));
    sync.Add(Depth(k));
    sync.Add(Ahrs(k));
    EXPECT_FALSE(sync.Holds(AllTick(k))) << "USBL of tick " << k << " missing";
    sync.Add(Usbl(k));
    ASSERT_TRUE(sync.Holds(AllTick(k))) << k;
    const RawSensorSync::Batch b = sync.Take(AllTick(k), false);
    EXPECT_EQ(Seqs(b.imu), V{k});
    EXPECT_EQ(Seqs(b.dvl), V{k});
    EXPECT_EQ(Seqs(b.depth), V{k});
    EXPECT_EQ(Seqs(b.ahrs), V{k});
    EXPECT_EQ(Seqs(b.usbl), V{k});
  }
  EXPECT_EQ(sync.skipped(), 0);
}

TEST(RawSensorSync, EachChannelIsWaitedForByItsOwnNamedUtime) {
  // A tick naming only channel X is blocked by a missing X and by nothing else.
  for (int channel = 0; channel < 5; ++channel) {
    SCOPED_TRACE(channel);
    RawSensorSync sync;
    tick_t t = NoneNamed(0);
    int64_t* named[] = {&t.imu_utime, &t.dvl_utime, &t.depth_utime, &t.ahrs_utime, &t.usbl_utime};
    *named[channel] = 0;
    // Every other channel's message 0 arrives: not enough.
    if (channel != 0) sync.Add(Imu(0));
    if (channel != 1) sync.Add(Dvl(0));
    if (channel != 2) sync.Add(Depth(0));
    if (channel != 3) sync.Add(Ahrs(0));
    if (channel != 4) sync.Add(Usbl(0));
    EXPECT_FALSE(sync.Holds(t));
    switch (channel) {
      case 0: sync.Add(Imu(0)); break;
      case 1: sync.Add(Dvl(0)); break;
      case 2: sync.Add(Depth(0)); break;
      case 3: sync.Add(Ahrs(0)); break;
      default: sync.Add(Usbl(0)); break;
    }
    EXPECT_TRUE(sync.Holds(t));
    const RawSensorSync::Batch b = sync.Take(t, false);
    const size_t sizes[] = {b.imu.size(), b.dvl.size(), b.depth.size(), b.ahrs.size(),
                            b.usbl.size()};
    // Only the named channel is taken; the others (named -1) stay.
    for (int c = 0; c < 5; ++c) EXPECT_EQ(sizes[c], c == channel ? 1u : 0u) << "channel " << c;
  }
}

TEST(RawSensorSync, AMissingMiddleSeqBlocksUntilItArrives) {
  RawSensorSync sync;
  sync.Add(Imu(0));
  sync.Add(Imu(2));  // seq 1 lost (or late)
  EXPECT_TRUE(sync.Holds(ImuTick(0)));
  EXPECT_FALSE(sync.Holds(ImuTick(2)));
  // Without allow_gaps nothing past the gap is taken even if asked.
  EXPECT_FALSE(sync.Holds(ImuTick(2)));
  sync.Add(Imu(1));
  ASSERT_TRUE(sync.Holds(ImuTick(2)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(2), false).imu), (V{0, 1, 2}));
  EXPECT_EQ(sync.skipped(), 0);
}

TEST(RawSensorSync, ArrivalOrderDoesNotMatterOnlySeqDoes) {
  RawSensorSync sync;
  for (int64_t s : {3, 1, 0, 2}) sync.Add(Imu(s));
  ASSERT_TRUE(sync.Holds(ImuTick(3)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(3), false).imu), (V{0, 1, 2, 3}));
}

TEST(RawSensorSync, FirstMessageMissingBlocks) {
  RawSensorSync sync;
  sync.Add(Imu(1));  // seq 0 not (yet) here
  EXPECT_FALSE(sync.Holds(ImuTick(1)));
  EXPECT_TRUE(sync.Take(ImuTick(1), false).imu.empty());
  sync.Add(Imu(0));
  EXPECT_TRUE(sync.Holds(ImuTick(1)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(1), false).imu), (V{0, 1}));
}

TEST(RawSensorSync, DuplicatesAreIgnoredAlsoAfterTake) {
  RawSensorSync sync;
  imu_t first = Imu(0);
  first.num_samples = 0;
  first.status = imu_t::STATUS_OK;
  sync.Add(first);
  imu_t dup = first;
  dup.status = imu_t::STATUS_FAULT;  // to tell the copies apart
  sync.Add(dup);                     // a re-publication while held
  sync.Add(Imu(1));
  sync.Add(Imu(1));
  ASSERT_TRUE(sync.Holds(ImuTick(1)));
  const auto b = sync.Take(ImuTick(1), false);
  ASSERT_EQ(Seqs(b.imu), (V{0, 1}));
  EXPECT_EQ(b.imu[0].status, imu_t::STATUS_OK);  // the first copy is kept
  // Re-publications of what was taken (the plant re-publishes the tick's messages): ignored.
  sync.Add(dup);
  sync.Add(Imu(1));
  EXPECT_TRUE(sync.Holds(ImuTick(1)));  // a re-published tick already taken holds trivially
  EXPECT_TRUE(sync.Take(ImuTick(1), false).imu.empty());
  sync.Add(Imu(2));
  ASSERT_TRUE(sync.Holds(ImuTick(2)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(2), false).imu), V{2});
  EXPECT_EQ(sync.skipped(), 0);
}

TEST(RawSensorSync, ANamedUtimeOfMinusOneHoldsTrivially) {
  RawSensorSync sync;
  EXPECT_TRUE(sync.Holds(NoneNamed(0)));
  const auto empty = sync.Take(NoneNamed(0), false);
  EXPECT_TRUE(empty.imu.empty() && empty.dvl.empty() && empty.depth.empty() &&
              empty.ahrs.empty() && empty.usbl.empty());
  // Held messages are not taken by a tick that names none.
  sync.Add(Dvl(0));
  sync.Add(Imu(5));  // with a gap: still holds, nothing is named
  EXPECT_TRUE(sync.Holds(NoneNamed(1)));
  const auto b = sync.Take(NoneNamed(1), false);
  EXPECT_TRUE(b.dvl.empty());
  EXPECT_TRUE(b.imu.empty());
  tick_t t = NoneNamed(2);
  t.dvl_utime = 0;
  EXPECT_TRUE(sync.Holds(t));
  EXPECT_EQ(Seqs(sync.Take(t, false).dvl), V{0});
}

TEST(RawSensorSync, MessagesAfterTheNamedUtimeStayForTheNextTick) {
  RawSensorSync sync;
  for (int64_t s = 0; s < 4; ++s) sync.Add(Imu(s));  // the nav process fell behind the bus
  ASSERT_TRUE(sync.Holds(ImuTick(1)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(1), false).imu), (V{0, 1}));
  ASSERT_TRUE(sync.Holds(ImuTick(2)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(2), false).imu), V{2});
  ASSERT_TRUE(sync.Holds(ImuTick(3)));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(3), false).imu), V{3});
  EXPECT_FALSE(sync.Holds(ImuTick(4)));
}

TEST(RawSensorSync, AllowGapsSkipsMissingMessagesAndCountsThem) {
  RawSensorSync sync;
  sync.Add(Imu(0));
  sync.Add(Imu(3));  // 1 and 2 lost
  sync.Add(Imu(4));  // beyond the tick
  sync.Add(Dvl(1));  // 0 lost
  tick_t t = ImuTick(3);
  t.dvl_utime = 1 * kDtUs;
  EXPECT_FALSE(sync.Holds(t));
  const auto b = sync.Take(t, true);
  EXPECT_EQ(Seqs(b.imu), (V{0, 3}));
  EXPECT_EQ(Seqs(b.dvl), V{1});
  EXPECT_EQ(sync.skipped(), 3);  // IMU 1, 2 and DVL 0
  // A skipped message arriving late is not taken any more (it would be out of order).
  sync.Add(Imu(1));
  sync.Add(Imu(2));
  sync.Add(Dvl(0));
  EXPECT_TRUE(sync.Holds(ImuTick(4)));
  const auto c = sync.Take(ImuTick(4), true);
  EXPECT_EQ(Seqs(c.imu), V{4});
  EXPECT_TRUE(c.dvl.empty());
  EXPECT_EQ(sync.skipped(), 3);
}

TEST(RawSensorSync, AllowGapsTakesWhatIsHeldWhenTheNamedMessageIsMissing) {
  RawSensorSync sync;
  sync.Add(Imu(0));
  sync.Add(Imu(1));
  // The packet the tick names (seq 2) is lost: the ones up to its utime are taken.
  const auto b = sync.Take(ImuTick(2), true);
  EXPECT_EQ(Seqs(b.imu), (V{0, 1}));
  EXPECT_EQ(sync.skipped(), 0);
  sync.Add(Imu(3));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(3), true).imu), V{3});
  EXPECT_EQ(sync.skipped(), 1);  // seq 2
}

TEST(RawSensorSync, TheLargestSeqDoesNotWrapTheCounter) {
  // A (checked, seq >= 0) message with seq 2^63 - 1: taking it would make the next expected
  // seq overflow, and every earlier seq would then be taken again.
  RawSensorSync sync;
  sync.Add(Imu(0));
  imu_t last = Imu(1);
  last.seq = std::numeric_limits<int64_t>::max();
  sync.Add(last);
  EXPECT_EQ(Seqs(sync.Take(ImuTick(1), true).imu), V{0});
  sync.Add(Imu(0));  // a re-publication of what was taken
  EXPECT_TRUE(sync.Take(ImuTick(2), true).imu.empty());
  sync.Add(Imu(1));
  EXPECT_EQ(Seqs(sync.Take(ImuTick(2), true).imu), V{1});
  EXPECT_EQ(sync.skipped(), 0);
}

}  // namespace
}  // namespace uvms::bus
