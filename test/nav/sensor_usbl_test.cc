/// UsblModel: the ping schedule, the latency r/c + processing (exact), the delivery queue,
/// the stated sigma and the noise against it, bias, dropout and outlier rates, max range,
/// determinism.
#include "uvms/plant/sensors/usbl_model.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sensor_test_util.h"
#include "uvms/common/random.h"

namespace uvms::plant::sensors {
namespace {

using uvms::sensors::UsblFix;
using uvms::sensors::UsblSpec;

UsblSpec Quiet() {
  UsblSpec s;
  s.noise_fraction_of_range = 0.0;
  s.noise_floor_m = 0.0;
  s.bias_std_m = 0.0;
  s.dropout_prob = 0.0;
  s.outlier_prob = 0.0;
  return s;
}

BodyTruth At(double t, const Eigen::Vector3d& p) {
  BodyTruth b;
  b.t = t;
  b.p_WB = p;
  return b;
}

// Pings at k / rate with a 10 ms physics step; each fix delivered exactly at
// t_m + r / c + processing.
TEST(SensorUsbl, PingScheduleAndExactLatency) {
  UsblSpec spec = Quiet();
  spec.rate_hz = 2.0;
  spec.transceiver_p_W = Eigen::Vector3d(0.0, 0.0, 0.5);
  spec.sound_speed_m_s = 1500.0;
  spec.processing_latency_s = 0.2;
  UsblModel usbl(spec, 1);
  std::vector<UsblFix> got;
  std::vector<double> ping_times;
  for (int i = 0; i <= 500; ++i) {  // 5 s
    const double t = i * 0.01;
    const Eigen::Vector3d p(300.0 + 2.0 * t, -400.0, 50.0);
    if (usbl.Update(At(t, p))) ping_times.push_back(t);
    for (const UsblFix& f : usbl.TakeDelivered(t)) {
      EXPECT_LE(f.t_delivered, t);
      EXPECT_GT(f.t_delivered, t - 0.01 - 1e-12);  // handed over at the first step after
      got.push_back(f);
    }
  }
  ASSERT_EQ(ping_times.size(), 11u);  // 0, 0.5, ..., 5.0
  for (size_t k = 0; k < ping_times.size(); ++k) EXPECT_NEAR(ping_times[k], 0.5 * k, 1e-9);
  ASSERT_EQ(got.size() + usbl.pending(), 11u);
  double worst = 0.0;
  for (const UsblFix& f : got) {
    const Eigen::Vector3d p(300.0 + 2.0 * f.t_measured, -400.0, 50.0);
    const double r = (p - spec.transceiver_p_W).norm();
    worst = std::max(worst, std::abs(f.t_delivered - (f.t_measured + r / 1500.0 + 0.2)));
    EXPECT_EQ(f.p_W, p);  // no noise configured
    EXPECT_NEAR(f.slant_range_m, r, 1e-9);
    EXPECT_EQ(f.sigma_m, 0.0);
  }
  std::printf("[ figures  ] USBL latency: worst |t_d - (t_m + r/c + 0.2)| = %.3g s over %zu fixes "
              "(r/c about %.4f s)\n", worst, got.size(), 500.0 / 1500.0);
  EXPECT_LT(worst, 1e-12);
}

// Fixes come out in delivery order, even when a later ping is delivered first (shorter range).
TEST(SensorUsbl, DeliveryOrderQueue) {
  UsblSpec spec = Quiet();
  spec.rate_hz = 10.0;
  spec.processing_latency_s = 0.0;
  UsblModel usbl(spec, 1);
  usbl.Update(At(0.0, Eigen::Vector3d(900.0, 0, 0)));   // delivered at 0.6
  usbl.Update(At(0.1, Eigen::Vector3d(15.0, 0, 0)));    // delivered at 0.11
  EXPECT_TRUE(usbl.TakeDelivered(0.105).empty());
  std::vector<UsblFix> a = usbl.TakeDelivered(0.2);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_DOUBLE_EQ(a[0].t_measured, 0.1);
  EXPECT_EQ(usbl.pending(), 1u);
  std::vector<UsblFix> b = usbl.TakeDelivered(1.0);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_DOUBLE_EQ(b[0].t_delivered, 0.6);
  EXPECT_EQ(usbl.pending(), 0u);
}

// The noise per axis against the stated sigma = floor + fraction * r, over many pings.
TEST(SensorUsbl, NoiseMatchesStatedSigma) {
  UsblSpec spec = Quiet();
  spec.rate_hz = 100.0;
  spec.noise_floor_m = 0.02;
  spec.noise_fraction_of_range = 0.01;
  UsblModel usbl(spec, 17);
  const Eigen::Vector3d p(120.0, 160.0, 0.0);  // r = 200 m, sigma = 2.02 m
  std::vector<double> ex, ez;
  for (int i = 0; i < 10000; ++i) {
    usbl.Update(At(i * 0.01, p));
    for (const UsblFix& f : usbl.TakeDelivered(i * 0.01)) {
      ASSERT_DOUBLE_EQ(f.sigma_m, 0.02 + 0.01 * 200.0);
      ex.push_back(f.p_W.x() - p.x());
      ez.push_back(f.p_W.z() - p.z());
    }
  }
  ASSERT_GT(ex.size(), 9900u);
  test::ExpectNormal(ex, 0.0, 2.02, "USBL x error at r = 200 m");
  test::ExpectNormal(ez, 0.0, 2.02, "USBL z error at r = 200 m");
}

TEST(SensorUsbl, ConstantBiasOverSeeds) {
  UsblSpec spec = Quiet();
  spec.bias_std_m = 0.5;
  std::vector<double> bx;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    UsblModel usbl(spec, random::MixSeed(2, seed, 5));
    usbl.Update(At(0.0, Eigen::Vector3d(10, 0, 0)));
    usbl.Update(At(1.0, Eigen::Vector3d(10, 0, 0)));
    const std::vector<UsblFix> f = usbl.TakeDelivered(10.0);
    ASSERT_EQ(f.size(), 2u);
    ASSERT_EQ(f[0].p_W, f[1].p_W);  // constant
    ASSERT_LT((f[0].p_W - Eigen::Vector3d(10, 0, 0) - usbl.bias_W()).norm(), 1e-12);
    bx.push_back(usbl.bias_W().x());
  }
  test::ExpectNormal(bx, 0.0, 0.5, "USBL bias x over seeds");
}

TEST(SensorUsbl, DropoutOutlierRatesAndMaxRange) {
  UsblSpec spec = Quiet();
  spec.rate_hz = 100.0;
  spec.dropout_prob = 0.1;
  spec.outlier_prob = 0.05;
  spec.outlier_magnitude_m = 20.0;
  UsblModel usbl(spec, 23);
  const Eigen::Vector3d p(30.0, 40.0, 0.0);
  long pings = 0, fixes = 0, outliers = 0;
  for (int i = 0; i < 20000; ++i) {
    pings += usbl.Update(At(i * 0.01, p)) ? 1 : 0;
    for (const UsblFix& f : usbl.TakeDelivered(i * 0.01)) {
      ++fixes;
      outliers += (f.p_W - p).norm() > 1e-9 ? 1 : 0;  // no other noise configured
    }
  }
  fixes += static_cast<long>(usbl.pending());
  EXPECT_EQ(pings, 20000);
  test::ExpectBinomial(pings - fixes, pings, 0.1, "USBL dropout rate");
  test::ExpectBinomial(outliers, fixes - static_cast<long>(usbl.pending()), 0.05, "USBL outlier rate");
  // Beyond max range: no fix.
  UsblSpec far = Quiet();
  far.max_range_m = 100.0;
  UsblModel u2(far, 1);
  EXPECT_TRUE(u2.Update(At(0.0, Eigen::Vector3d(100.5, 0, 0))));
  EXPECT_TRUE(u2.TakeDelivered(100.0).empty());
  EXPECT_TRUE(u2.Update(At(1.0, Eigen::Vector3d(99.5, 0, 0))));
  EXPECT_EQ(u2.TakeDelivered(100.0).size(), 1u);
}

TEST(SensorUsbl, DeterministicAndRefusesBadSpec) {
  UsblSpec spec;  // defaults: noise on
  spec.outlier_prob = 0.1;
  spec.dropout_prob = 0.1;
  UsblModel a(spec, 4), b(spec, 4);
  for (int i = 0; i < 300; ++i) {
    const BodyTruth t = At(i * 0.1, Eigen::Vector3d(50.0 + i, 20.0, 10.0));
    a.Update(t);
    b.Update(t);
    const auto fa = a.TakeDelivered(t.t), fb = b.TakeDelivered(t.t);
    ASSERT_EQ(fa.size(), fb.size());
    for (size_t k = 0; k < fa.size(); ++k) {
      ASSERT_EQ(fa[k].p_W, fb[k].p_W);
      ASSERT_EQ(fa[k].t_delivered, fb[k].t_delivered);
    }
  }
  UsblSpec bad;
  bad.rate_hz = 0.0;
  EXPECT_THROW(UsblModel(bad, 1), std::invalid_argument);
  bad = UsblSpec{};
  bad.outlier_prob = -0.1;
  EXPECT_THROW(UsblModel(bad, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant::sensors
