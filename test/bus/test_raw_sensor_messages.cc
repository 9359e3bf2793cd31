// The raw sensor bus types (imu_t, dvl_t, depth_t, ahrs_t, usbl_t, nav_status_t): sample ->
// message -> bytes -> Decode -> Check -> sample gives the sample back; every Check refuses a
// non-finite number in each kind of field, wrong counts and bad times, naming the channel and
// the field; Decode refuses a datagram whose declared array count does not fit its size before
// LCM's generated decode allocates for it (measured with a replaced global operator new).
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uvms/bus/sensor_messages.h"
#include "uvms/bus/validate.h"

// The largest single allocation requested while `g_track` is set (Decode must not ask for the
// memory a forged count declares).
namespace {
std::atomic<bool> g_track{false};
std::atomic<size_t> g_largest{0};
}  // namespace

// Not inlined: GCC would otherwise pair the inlined malloc/free with new/delete expressions and
// warn (-Wmismatched-new-delete) about its own replacement.
__attribute__((noinline)) void* operator new(size_t n) {
  if (g_track.load()) {
    size_t prev = g_largest.load();
    while (n > prev && !g_largest.compare_exchange_weak(prev, n)) {
    }
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace uvms::bus {
namespace {

// `s` contains `part` (gtest only, no gmock).
::testing::AssertionResult Contains(const std::string& s, const std::string& part) {
  if (s.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << s << "' does not contain '" << part << "'";
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

// Encodes, decodes (validate.h) and checks `m`; the decoded message.
template <class Msg, class CheckFn>
Msg RoundTrip(const Msg& m, const std::string& channel, CheckFn check) {
  const std::vector<uint8_t> bytes = Encode(m);
  Msg out;
  EXPECT_EQ(Decode(bytes.data(), static_cast<int>(bytes.size()), channel, &out), "");
  EXPECT_EQ(check(out, channel), "");
  return out;
}

void PutInt32(std::vector<uint8_t>* b, size_t at, uint32_t v) {
  ASSERT_LE(at + 4, b->size());
  (*b)[at] = static_cast<uint8_t>(v >> 24);
  (*b)[at + 1] = static_cast<uint8_t>(v >> 16);
  (*b)[at + 2] = static_cast<uint8_t>(v >> 8);
  (*b)[at + 3] = static_cast<uint8_t>(v);
}
int32_t GetInt32(const std::vector<uint8_t>& b, size_t at) {
  return static_cast<int32_t>((uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) |
                              (uint32_t{b[at + 2]} << 8) | uint32_t{b[at + 3]});
}

// ---- samples ------------------------------------------------------------------------------

std::vector<sensors::ImuSample> ImuSamples() {
  std::vector<sensors::ImuSample> s(3);
  for (int i = 0; i < 3; ++i) {
    s[i].t = 1.0 + 0.005 * i;  // 1.000, 1.005, 1.010 s
    s[i].specific_force_B = Eigen::Vector3d(0.1 * i, -0.2, -9.81 + 0.01 * i);
    s[i].angular_rate_B = Eigen::Vector3d(0.001, -0.002 * i, 0.03);
  }
  return s;
}

sensors::DvlSample DvlWithDroppedBeam() {
  sensors::DvlSample s;
  s.t = 2.3;
  s.beam_range_m = {5.1, 5.2, -1.0, 5.05};
  s.beam_velocity_m_s = {0.11, -0.09, 0.0, 0.1};  // a dropped beam carries 0
  s.beam_valid = {true, true, false, true};
  s.velocity_B = Eigen::Vector3d(0.3, -0.05, 0.01);
  s.valid = true;
  s.altitude_m = 4.7;
  return s;
}

sensors::UsblFix Fix(double t_measured, double t_delivered, double x, bool valid) {
  sensors::UsblFix f;
  f.t_measured = t_measured;
  f.t_delivered = t_delivered;
  f.p_W = Eigen::Vector3d(x, -3.0, 12.5);
  f.slant_range_m = 25.0 + x;
  f.sigma_m = 0.25;
  f.valid = valid;
  return f;
}

void ExpectEq(const sensors::ImuSample& a, const sensors::ImuSample& b) {
  EXPECT_DOUBLE_EQ(a.t, b.t);
  EXPECT_EQ(a.specific_force_B, b.specific_force_B);
  EXPECT_EQ(a.angular_rate_B, b.angular_rate_B);
  EXPECT_EQ(a.valid, b.valid);
}

// ---- round trips --------------------------------------------------------------------------

TEST(RawSensorMessages, ImuPacketWithSeveralSamplesRoundTrips) {
  const auto samples = ImuSamples();
  const imu_t m = ToImuMessage(samples, 7, 0);
  EXPECT_EQ(m.num_samples, 3);
  EXPECT_EQ(m.utime, 1010000);  // the newest sample's time
  EXPECT_EQ(m.seq, 7);
  EXPECT_EQ(m.status, imu_t::STATUS_OK);
  const imu_t d = RoundTrip(m, "UVMS0_IMU", CheckImu);
  EXPECT_EQ(d.seq, 7);
  EXPECT_EQ(d.utime, m.utime);
  const auto back = FromMessage(d);
  ASSERT_EQ(back.size(), samples.size());
  for (size_t i = 0; i < back.size(); ++i) ExpectEq(back[i], samples[i]);
}

TEST(RawSensorMessages, EmptyImuPacketAndFaultPacketRoundTrip) {
  const imu_t empty = ToImuMessage({}, 0, 500000);
  EXPECT_EQ(empty.utime, 500000);
  EXPECT_TRUE(FromMessage(RoundTrip(empty, "UVMS0_IMU", CheckImu)).empty());

  auto samples = ImuSamples();
  samples[1].valid = false;
  const imu_t fault = ToImuMessage(samples, 1, 0);
  EXPECT_EQ(fault.status, imu_t::STATUS_FAULT);
  const auto back = FromMessage(RoundTrip(fault, "UVMS0_IMU", CheckImu));
  ASSERT_EQ(back.size(), 3u);
  for (const auto& s : back) EXPECT_FALSE(s.valid);  // a fault packet: no sample to be used
}

TEST(RawSensorMessages, DvlWithADroppedBeamRoundTrips) {
  const sensors::DvlSample s = DvlWithDroppedBeam();
  const dvl_t m = ToDvlMessage(s, 3);
  EXPECT_EQ(m.num_beams, 4);
  const sensors::DvlSample b = FromMessage(RoundTrip(m, "UVMS0_DVL", CheckDvl));
  EXPECT_DOUBLE_EQ(b.t, s.t);
  EXPECT_EQ(b.beam_range_m, s.beam_range_m);
  EXPECT_EQ(b.beam_velocity_m_s, s.beam_velocity_m_s);
  EXPECT_EQ(b.beam_valid, s.beam_valid);
  EXPECT_EQ(b.velocity_B, s.velocity_B);
  EXPECT_EQ(b.valid, s.valid);
  EXPECT_EQ(b.altitude_m, s.altitude_m);
}

TEST(RawSensorMessages, DvlWithoutLockCarriesZeroVelocity) {
  sensors::DvlSample s = DvlWithDroppedBeam();
  s.valid = false;
  s.beam_valid = {false, false, false, true};
  s.altitude_m = -1.0;
  const sensors::DvlSample b = FromMessage(RoundTrip(ToDvlMessage(s, 0), "UVMS0_DVL", CheckDvl));
  EXPECT_FALSE(b.valid);
  EXPECT_EQ(b.velocity_B, Eigen::Vector3d::Zero());
  EXPECT_EQ(b.beam_velocity_m_s[0], 0.0);
  EXPECT_EQ(b.beam_velocity_m_s[3], s.beam_velocity_m_s[3]);
  EXPECT_EQ(b.altitude_m, -1.0);
}

TEST(RawSensorMessages, DepthRoundTrips) {
  sensors::DepthSample s;
  s.t = 4.25;
  s.depth_m = 12.345;
  s.valid = true;
  const sensors::DepthSample b =
      FromMessage(RoundTrip(ToDepthMessage(s, 9), "UVMS0_DEPTH", CheckDepth));
  EXPECT_DOUBLE_EQ(b.t, s.t);
  EXPECT_EQ(b.depth_m, s.depth_m);
  EXPECT_TRUE(b.valid);
  s.valid = false;
  EXPECT_FALSE(FromMessage(RoundTrip(ToDepthMessage(s, 10), "UVMS0_DEPTH", CheckDepth)).valid);
}

TEST(RawSensorMessages, AhrsRoundTrips) {
  sensors::AhrsSample s;
  s.t = 0.1;
  s.rpy = Eigen::Vector3d(0.01, -0.02, 3.1);
  s.valid = true;
  const sensors::AhrsSample b = FromMessage(RoundTrip(ToAhrsMessage(s, 1), "UVMS0_AHRS", CheckAhrs));
  EXPECT_DOUBLE_EQ(b.t, s.t);
  EXPECT_EQ(b.rpy, s.rpy);
  EXPECT_TRUE(b.valid);
}

TEST(RawSensorMessages, UsblPacketsWithNoneAndTwoFixesRoundTrip) {
  const usbl_t none = ToUsblMessage({}, 4, 2000000);
  EXPECT_EQ(none.num_fixes, 0);
  EXPECT_EQ(none.utime, 2000000);
  EXPECT_TRUE(FromMessage(RoundTrip(none, "UVMS0_USBL", CheckUsbl)).empty());

  const std::vector<sensors::UsblFix> fixes = {Fix(1.0, 1.95, 1.5, true),
                                               Fix(1.9, 2.0, 2.5, false)};
  const usbl_t two = ToUsblMessage(fixes, 5, 2000000);
  EXPECT_EQ(two.num_fixes, 2);
  const auto back = FromMessage(RoundTrip(two, "UVMS0_USBL", CheckUsbl));
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(back[i].t_measured, fixes[i].t_measured);
    EXPECT_DOUBLE_EQ(back[i].t_delivered, fixes[i].t_delivered);
    EXPECT_EQ(back[i].p_W, fixes[i].p_W);
    EXPECT_EQ(back[i].slant_range_m, fixes[i].slant_range_m);
    EXPECT_EQ(back[i].sigma_m, fixes[i].sigma_m);
    EXPECT_EQ(back[i].valid, fixes[i].valid);
  }
}

TEST(RawSensorMessages, NavStatusDecodes) {
  nav_status_t m{};
  m.utime = 300000;
  m.health = nav_status_t::HEALTH_DEGRADED;
  m.num_sensors = 5;
  m.accepted = {10, 2, 4, 1, 0};
  m.rejected = {0, 1, 0, 0, 3};
  m.last_nis = {0.0, 1.5, 0.2, 0.7, 9.1};
  m.last_innovation = {{0, 0, 0}, {0.01, -0.02, 0.0}, {0.03, 0, 0}, {1e-3, 2e-3, -1e-3}, {0.4, -0.1, 0.2}};
  m.time_since_usbl = -1.0;
  m.late_fixes = 2;
  const auto bytes = Encode(m);
  nav_status_t d;
  ASSERT_EQ(Decode(bytes.data(), static_cast<int>(bytes.size()), "UVMS0_NAV_STATUS", &d), "");
  EXPECT_EQ(d.accepted, m.accepted);
  EXPECT_EQ(d.rejected, m.rejected);
  EXPECT_EQ(d.last_nis, m.last_nis);
  EXPECT_EQ(d.last_innovation, m.last_innovation);
  EXPECT_EQ(d.late_fixes, 2);
}

// ---- Check rejections ---------------------------------------------------------------------

// `problem` is one line naming the channel and the field.
void ExpectNames(const std::string& problem, const std::string& channel,
                 const std::string& field) {
  EXPECT_TRUE(Contains(problem, channel + ": field '" + field)) << problem;
  EXPECT_EQ(problem.find('\n'), std::string::npos);
}

TEST(RawSensorMessages, CheckImuRejectsNonFiniteNumbersNamingTheField) {
  const imu_t good = ToImuMessage(ImuSamples(), 0, 0);
  ASSERT_EQ(CheckImu(good, "UVMS0_IMU"), "");
  imu_t m = good;
  m.specific_force[1][2] = kNaN;
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "specific_force[1][2]");
  m = good;
  m.angular_rate[2][0] = std::numeric_limits<double>::infinity();
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "angular_rate[2][0]");
}

TEST(RawSensorMessages, CheckImuRejectsWrongCountsAndBadTimes) {
  const imu_t good = ToImuMessage(ImuSamples(), 0, 0);
  imu_t m = good;
  m.num_samples = 2;  // arrays of 3
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "num_samples");
  m = good;
  m.angular_rate.pop_back();
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "num_samples");
  m = good;
  m.num_samples = -1;
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "num_samples");
  m = good;
  m.specific_force[0].resize(2);  // an inner array of the wrong length
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "num_samples");
  m = good;
  m.angular_rate[2].resize(4);
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "num_samples");
  {
    std::vector<sensors::ImuSample> many(kMaxImuSamplesPerPacket + 1);
    for (size_t i = 0; i < many.size(); ++i) many[i].t = 1e-4 * static_cast<double>(i + 1);
    ExpectNames(CheckImu(ToImuMessage(many, 0, 0), "UVMS0_IMU"), "UVMS0_IMU", "num_samples");
    many.pop_back();
    EXPECT_EQ(CheckImu(ToImuMessage(many, 0, 0), "UVMS0_IMU"), "");
  }
  m = good;
  std::swap(m.sample_utime[0], m.sample_utime[1]);  // decreasing
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "sample_utime[1]");
  m = good;
  m.sample_utime[2] = m.sample_utime[1];  // not increasing
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "sample_utime[2]");
  m = good;
  m.utime = m.sample_utime[2] - 1;  // a sample after the packet's time
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "sample_utime[2]");
  m = good;
  m.sample_utime[0] = -5;
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "sample_utime[0]");
  m = good;
  m.seq = -1;
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "seq");
  m = good;
  m.utime = -1;
  ExpectNames(CheckImu(m, "UVMS0_IMU"), "UVMS0_IMU", "utime");
}

TEST(RawSensorMessages, CheckDvlRejectsNonFiniteNumbersAndWrongCounts) {
  const dvl_t good = ToDvlMessage(DvlWithDroppedBeam(), 0);
  ASSERT_EQ(CheckDvl(good, "UVMS0_DVL"), "");
  dvl_t m = good;
  m.velocity[1] = kNaN;
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "velocity[1]");
  m = good;
  m.altitude = kNaN;
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "altitude");
  m = good;
  m.beam_range[3] = -std::numeric_limits<double>::infinity();
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "beam_range[3]");
  m = good;
  m.beam_velocity[0] = kNaN;
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "beam_velocity[0]");
  m = good;
  m.num_beams = 3;
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "num_beams");
  m = good;
  m.beam_valid.pop_back();
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "num_beams");
  m = good;
  m.seq = -2;
  ExpectNames(CheckDvl(m, "UVMS0_DVL"), "UVMS0_DVL", "seq");
}

TEST(RawSensorMessages, CheckDepthAndAhrsRejectNonFiniteNumbers) {
  sensors::DepthSample ds;
  ds.t = 1.0;
  ds.depth_m = 3.0;
  depth_t d = ToDepthMessage(ds, 0);
  ASSERT_EQ(CheckDepth(d, "UVMS0_DEPTH"), "");
  d.depth = kNaN;
  ExpectNames(CheckDepth(d, "UVMS0_DEPTH"), "UVMS0_DEPTH", "depth");
  d.depth = 3.0;
  d.utime = -1;
  ExpectNames(CheckDepth(d, "UVMS0_DEPTH"), "UVMS0_DEPTH", "utime");

  sensors::AhrsSample as;
  as.t = 1.0;
  ahrs_t a = ToAhrsMessage(as, 0);
  ASSERT_EQ(CheckAhrs(a, "UVMS0_AHRS"), "");
  a.rpy[2] = kNaN;
  ExpectNames(CheckAhrs(a, "UVMS0_AHRS"), "UVMS0_AHRS", "rpy[2]");
  a.rpy[2] = 0.0;
  a.seq = -1;
  ExpectNames(CheckAhrs(a, "UVMS0_AHRS"), "UVMS0_AHRS", "seq");
}

TEST(RawSensorMessages, CheckUsblRejectsNonFiniteNumbersBadTimesAndSigma) {
  const usbl_t good =
      ToUsblMessage({Fix(1.0, 1.95, 1.5, true), Fix(1.9, 2.0, 2.5, true)}, 0, 2000000);
  ASSERT_EQ(CheckUsbl(good, "UVMS0_USBL"), "");
  usbl_t m = good;
  m.position[1][0] = kNaN;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "position[1][0]");
  m = good;
  m.slant_range[0] = kNaN;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "slant_range[0]");
  m = good;
  m.sigma[1] = kNaN;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "sigma[1]");
  m = good;
  m.sigma[0] = 0.0;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "sigma[0]");
  m = good;
  m.sigma[1] = -0.5;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "sigma[1]");
  m = good;
  m.fix_utime[1] = m.fix_delivery_utime[1] + 1;  // measured after its delivery
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "fix_utime[1]");
  m = good;
  m.fix_delivery_utime[0] = m.utime + 1;  // delivered after the packet's time
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "fix_utime[0]");
  m = good;
  m.fix_utime[0] = -1;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "fix_utime[0]");
  m = good;
  m.num_fixes = 3;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "num_fixes");
  m = good;
  m.sigma.pop_back();
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "num_fixes");
  m = good;
  m.position[0].resize(2);  // an inner array of the wrong length
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "num_fixes");
  m = good;
  m.num_fixes = kMaxUsblFixesPerPacket + 1;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "num_fixes");
  m = good;
  m.seq = -1;
  ExpectNames(CheckUsbl(m, "UVMS0_USBL"), "UVMS0_USBL", "seq");
}

// ---- Decode refuses forged counts ---------------------------------------------------------

// Decodes `bytes` as Msg with allocation tracking: the problem, and the largest allocation.
template <class Msg>
std::string DecodeTracked(const std::vector<uint8_t>& bytes, const std::string& channel,
                          size_t* largest) {
  Msg out;
  g_largest = 0;
  g_track = true;
  std::string problem = Decode(bytes.data(), static_cast<int>(bytes.size()), channel, &out);
  g_track = false;
  *largest = g_largest.load();
  return problem;
}

// `valid` encodes a message with `count` elements whose count field is at byte `at` (the
// layouts in validate.cc): it decodes; with the count patched to count + 1, 2^20, 2^31 - 1 and
// 2^31 (negative as int32) it is refused with a problem naming the channel, and nothing large
// is allocated.
template <class Msg>
void ExpectForgedCountsRefused(const Msg& valid, size_t at, int32_t count,
                               const std::string& channel) {
  SCOPED_TRACE(channel);
  const std::vector<uint8_t> bytes = Encode(valid);
  ASSERT_EQ(GetInt32(bytes, at), count) << "the count is not at byte " << at;
  size_t largest = 0;
  ASSERT_EQ(DecodeTracked<Msg>(bytes, channel, &largest), "");
  for (const uint32_t forged :
       {static_cast<uint32_t>(count + 1), 1u << 20, 0x7fffffffu, 0x80000000u, 0xffffffffu}) {
    std::vector<uint8_t> b = bytes;
    PutInt32(&b, at, forged);
    const std::string problem = DecodeTracked<Msg>(b, channel, &largest);
    EXPECT_TRUE(Contains(problem, channel + ": ")) << "count " << forged;
    EXPECT_TRUE(Contains(problem, Msg::getTypeName())) << "count " << forged;
    EXPECT_LT(largest, size_t{1} << 16) << "count " << forged << ": allocated " << largest;
  }
  // Truncated: the last byte missing.
  std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 1);
  EXPECT_NE(DecodeTracked<Msg>(cut, channel, &largest), "");
}

TEST(RawSensorMessages, DecodeRefusesA40ByteImuDatagramDeclaring2To31Samples) {
  std::vector<uint8_t> b = Encode(ToImuMessage({}, 0, 0));
  ASSERT_EQ(b.size(), 29u);  // fingerprint 8, utime 8, seq 8, status 1, num_samples 4
  b.resize(40, 0);
  for (const uint32_t forged : {0x80000000u, 0x7fffffffu}) {
    PutInt32(&b, 25, forged);
    size_t largest = 0;
    const std::string problem = DecodeTracked<imu_t>(b, "UVMS1_IMU", &largest);
    EXPECT_TRUE(Contains(problem, "UVMS1_IMU: 40 bytes do not decode as imu_t"));
    EXPECT_LT(largest, size_t{1} << 16) << "allocated " << largest;
  }
}

// The measurement can fail: LCM's generated decode on its own, handed a count of 2^20, asks
// for the memory (8 MB for sample_utime) before it finds that the datagram is too short.
TEST(RawSensorMessages, UnguardedGeneratedDecodeAllocatesForAForgedCount) {
  std::vector<uint8_t> b = Encode(ToImuMessage({}, 0, 0));
  b.resize(40, 0);
  PutInt32(&b, 25, 1u << 20);
  imu_t out;
  g_largest = 0;
  g_track = true;
  const int rc = out.decode(b.data(), 0, static_cast<int>(b.size()));
  g_track = false;
  EXPECT_LT(rc, 0);
  EXPECT_GE(g_largest.load(), size_t{8} << 20);
}

TEST(RawSensorMessages, DecodeRefusesForgedCountsOfEveryRawType) {
  ExpectForgedCountsRefused(ToImuMessage(ImuSamples(), 0, 0), 8 + 8 + 8 + 1, 3, "UVMS0_IMU");
  ExpectForgedCountsRefused(ToDvlMessage(DvlWithDroppedBeam(), 0), 8 + 8 + 8 + 1 + 24 + 8, 4,
                            "UVMS0_DVL");
  ExpectForgedCountsRefused(
      ToUsblMessage({Fix(1.0, 1.95, 1.5, true), Fix(1.9, 2.0, 2.5, true)}, 0, 2000000),
      8 + 8 + 8, 2, "UVMS0_USBL");
  nav_status_t ns{};
  ns.num_sensors = 5;
  ns.accepted.assign(5, 1);
  ns.rejected.assign(5, 0);
  ns.last_nis.assign(5, 0.5);
  ns.last_innovation.assign(5, std::vector<double>(3, 0.1));
  ExpectForgedCountsRefused(ns, 8 + 8 + 1 + 120, 5, "UVMS0_NAV_STATUS");
}

TEST(RawSensorMessages, DecodeRefusesAnotherTypeAndDamagedFixedSizeTypes) {
  sensors::DepthSample ds;
  const auto depth = Encode(ToDepthMessage(ds, 0));
  imu_t imu;
  EXPECT_TRUE(Contains(Decode(depth.data(), static_cast<int>(depth.size()), "UVMS0_IMU", &imu),
                       "UVMS0_IMU: "));
  ahrs_t ahrs;
  EXPECT_NE(Decode(depth.data(), static_cast<int>(depth.size()), "UVMS0_AHRS", &ahrs), "");
  depth_t d;
  EXPECT_NE(Decode(depth.data(), static_cast<int>(depth.size()) - 1, "UVMS0_DEPTH", &d), "");
  EXPECT_EQ(Decode(depth.data(), static_cast<int>(depth.size()), "UVMS0_DEPTH", &d), "");
}

}  // namespace
}  // namespace uvms::bus
