/// DvlModel over an analytic flat seabed (no world): beam geometry, exact velocity and
/// altitude without noise at various attitudes, validity with 2 and 3 beams, the altitude
/// window, noise, dropout rate, scale factor, and the fixed draw order.
#include "uvms/plant/sensors/dvl_model.h"
#include "uvms/common/constants.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sensor_test_util.h"
#include "uvms/common/random.h"
#include "uvms/common/rotation.h"

namespace uvms::plant::sensors {
namespace {

using uvms::sensors::DvlSample;
using uvms::sensors::DvlSpec;

using uvms::math::kPi;

/// A horizontal seabed z_W = depth: the exact range along the ray.
RayCastFn FlatSeabed(double depth) {
  return [depth](const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double max_range) -> std::optional<double> {
    if (!(d.z() > 0.0) || o.z() > depth) return std::nullopt;
    const double s = (depth - o.z()) / d.z();
    if (s > max_range) return std::nullopt;
    return s;
  };
}

/// The flat seabed, but beams whose index (call order mod 4) is in `miss` see nothing.
RayCastFn SeabedMissing(double depth, std::vector<int> miss) {
  auto plane = FlatSeabed(depth);
  auto calls = std::make_shared<int>(0);
  return [plane, miss, calls](const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                              double max_range) -> std::optional<double> {
    const int j = (*calls)++ % 4;
    for (int m : miss) {
      if (m == j) return std::nullopt;
    }
    return plane(o, d, max_range);
  };
}

DvlSpec NoiseFree() {
  DvlSpec s;
  s.beam_velocity_noise_m_s = 0.0;
  s.scale_factor_error_std = 0.0;
  s.beam_dropout_prob = 0.0;
  s.range_noise_m = 0.0;
  return s;
}

BodyTruth At(const Eigen::Vector3d& p, const Eigen::Vector3d& rpy, const Eigen::Vector3d& v_W) {
  BodyTruth t;
  t.p_WB = p;
  t.R_WB = math::RotationFromRpy(rpy);
  t.v_WB_W = v_W;
  return t;
}

TEST(SensorDvl, JanusBeamGeometry) {
  DvlModel dvl(NoiseFree(), FlatSeabed(20.0), 1);
  const double a = 0.3927, az0 = 0.7854;
  for (int j = 0; j < 4; ++j) {
    const double az = az0 + j * kPi / 2;
    const Eigen::Vector3d b(std::sin(a) * std::cos(az), std::sin(a) * std::sin(az), std::cos(a));
    EXPECT_LT((dvl.beam_direction_B(j) - b).norm(), 1e-15) << j;
    EXPECT_NEAR(dvl.beam_direction_B(j).norm(), 1.0, 1e-15);
  }
}

// No noise: the velocity is exactly v_WB_B and the altitude exactly the height above the
// plane, at every attitude of a moving vehicle.
TEST(SensorDvl, ExactVelocityAndAltitudeWithoutNoise) {
  const double depth = 30.0;
  DvlModel dvl(NoiseFree(), FlatSeabed(depth), 1);
  double worst_v = 0.0, worst_alt = 0.0;
  for (double roll : {-0.3, 0.0, 0.25}) {
    for (double pitch : {-0.2, 0.0, 0.35}) {
      for (double yaw : {-2.5, 0.0, 1.0, 3.0}) {
        const Eigen::Vector3d v_W(0.8 * std::cos(yaw), -0.3, 0.1 + 0.2 * roll);
        const BodyTruth t = At(Eigen::Vector3d(4.0, -2.0, 22.5), Eigen::Vector3d(roll, pitch, yaw), v_W);
        const DvlSample s = dvl.Sample(t);
        ASSERT_TRUE(s.valid);
        for (int j = 0; j < 4; ++j) EXPECT_TRUE(s.beam_valid[static_cast<size_t>(j)]);
        const Eigen::Vector3d v_B = t.R_WB.transpose() * v_W;
        worst_v = std::max(worst_v, (s.velocity_B - v_B).norm());
        worst_alt = std::max(worst_alt, std::abs(s.altitude_m - (depth - 22.5)));
      }
    }
  }
  std::printf("[ figures  ] noise-free DVL over 36 attitudes: worst |v - v_true| = %.3g m/s, "
              "worst altitude error = %.3g m\n", worst_v, worst_alt);
  EXPECT_LT(worst_v, 1e-12);
  EXPECT_LT(worst_alt, 1e-9);
}

TEST(SensorDvl, TwoBeamsInvalidThreeBeamsExact) {
  const BodyTruth t = At(Eigen::Vector3d(0, 0, 10), Eigen::Vector3d(0.1, -0.05, 0.7),
                         Eigen::Vector3d(0.5, 0.2, -0.1));
  const Eigen::Vector3d v_B = t.R_WB.transpose() * t.v_WB_W;
  DvlModel two(NoiseFree(), SeabedMissing(25.0, {0, 2}), 1);
  const DvlSample s2 = two.Sample(t);
  EXPECT_FALSE(s2.valid);
  EXPECT_EQ(s2.velocity_B, Eigen::Vector3d::Zero());
  EXPECT_FALSE(s2.beam_valid[0]);
  EXPECT_TRUE(s2.beam_valid[1]);
  EXPECT_EQ(s2.beam_range_m[0], -1.0);
  EXPECT_GT(s2.altitude_m, 0.0);  // the two locked beams still give an altitude
  EXPECT_NEAR(s2.altitude_m, 15.0, 1e-9);
  DvlModel three(NoiseFree(), SeabedMissing(25.0, {3}), 1);
  const DvlSample s3 = three.Sample(t);
  ASSERT_TRUE(s3.valid);
  EXPECT_LT((s3.velocity_B - v_B).norm(), 1e-12);
  DvlModel none(NoiseFree(), SeabedMissing(25.0, {0, 1, 2, 3}), 1);
  const DvlSample s0 = none.Sample(t);
  EXPECT_FALSE(s0.valid);
  EXPECT_EQ(s0.altitude_m, -1.0);
}

TEST(SensorDvl, AltitudeWindow) {
  DvlSpec spec = NoiseFree();
  spec.min_altitude_m = 0.5;
  spec.max_altitude_m = 10.0;
  DvlModel dvl(spec, FlatSeabed(20.0), 1);
  // Too high: every beam's range exceeds 10 m.
  DvlSample s = dvl.Sample(At(Eigen::Vector3d(0, 0, 5.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.beam_range_m[0], -1.0);
  EXPECT_EQ(s.altitude_m, -1.0);
  // Too low: a range is reported but the beam does not lock.
  s = dvl.Sample(At(Eigen::Vector3d(0, 0, 19.7), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(s.valid);
  EXPECT_NEAR(s.beam_range_m[1], 0.3 / std::cos(0.3927), 1e-12);
  // In the window.
  s = dvl.Sample(At(Eigen::Vector3d(0, 0, 15.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.altitude_m, 5.0, 1e-12);
}

// Radial velocity noise per beam: N(0, sigma^2); range noise: altitude mean unbiased.
TEST(SensorDvl, BeamNoiseStatistics) {
  DvlSpec spec = NoiseFree();
  spec.beam_velocity_noise_m_s = 0.002;
  spec.range_noise_m = 0.05;
  DvlModel dvl(spec, FlatSeabed(20.0), 3);
  const BodyTruth t = At(Eigen::Vector3d(0, 0, 12.0), Eigen::Vector3d(0.0, 0.0, 0.4),
                         Eigen::Vector3d(1.0, 0.0, 0.0));
  const Eigen::Vector3d v_B = t.R_WB.transpose() * t.v_WB_W;
  std::vector<double> e0, e3, alt;
  for (int i = 0; i < 10000; ++i) {
    const DvlSample s = dvl.Sample(t);
    ASSERT_TRUE(s.valid);
    e0.push_back(s.beam_velocity_m_s[0] - dvl.beam_direction_B(0).dot(v_B));
    e3.push_back(s.beam_velocity_m_s[3] - dvl.beam_direction_B(3).dot(v_B));
    alt.push_back(s.altitude_m);
  }
  test::ExpectNormal(e0, 0.0, 0.002, "DVL beam 0 radial velocity error");
  test::ExpectNormal(e3, 0.0, 0.002, "DVL beam 3 radial velocity error");
  // Level: altitude = mean of 4 (r_j + n_j) cos a = h + cos(a) mean(n_j).
  test::ExpectNormal(alt, 8.0, 0.05 * std::cos(0.3927) / 2.0, "DVL altitude (range noise)");
}

TEST(SensorDvl, DropoutRateAndValidRate) {
  DvlSpec spec = NoiseFree();
  spec.beam_dropout_prob = 0.2;
  DvlModel dvl(spec, FlatSeabed(20.0), 9);
  const BodyTruth t = At(Eigen::Vector3d(0, 0, 12.0), Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0, 0));
  long dropped = 0, valid = 0;
  const long n = 10000;
  for (long i = 0; i < n; ++i) {
    const DvlSample s = dvl.Sample(t);
    for (bool b : s.beam_valid) dropped += b ? 0 : 1;
    valid += s.valid ? 1 : 0;
  }
  test::ExpectBinomial(dropped, 4 * n, 0.2, "DVL beam dropout rate");
  const double q = 0.8;
  test::ExpectBinomial(valid, n, q * q * q * q + 4 * 0.2 * q * q * q, "DVL sample valid rate (>= 3 beams)");
}

// The scale factor s: drawn once; velocity = (1 + s) v; s ~ N(0, std^2) over seeds.
TEST(SensorDvl, ScaleFactorError) {
  DvlSpec spec = NoiseFree();
  spec.scale_factor_error_std = 0.01;
  std::vector<double> s_draws;
  const BodyTruth t = At(Eigen::Vector3d(0, 0, 12.0), Eigen::Vector3d(0.1, 0.1, 1.0),
                         Eigen::Vector3d(1.0, -0.5, 0.2));
  const Eigen::Vector3d v_B = t.R_WB.transpose() * t.v_WB_W;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    DvlModel dvl(spec, FlatSeabed(20.0), random::MixSeed(3, seed, 1));
    const DvlSample a = dvl.Sample(t), b = dvl.Sample(t);
    ASSERT_LT((a.velocity_B - (1.0 + dvl.scale_factor_error()) * v_B).norm(), 1e-12);
    ASSERT_EQ(a.velocity_B, b.velocity_B);
    s_draws.push_back(dvl.scale_factor_error());
  }
  test::ExpectNormal(s_draws, 0.0, 0.01, "DVL scale-factor error over seeds");
}

// A beam without a return still consumes its draws: the other beams' noise is unchanged.
TEST(SensorDvl, DropoutDoesNotShiftOtherDraws) {
  DvlSpec spec;  // defaults: noise on
  spec.range_noise_m = 0.01;
  spec.beam_dropout_prob = 0.1;
  DvlModel all(spec, FlatSeabed(20.0), 77);
  DvlModel miss0(spec, SeabedMissing(20.0, {0}), 77);
  const BodyTruth t = At(Eigen::Vector3d(0, 0, 12.0), Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, 0.1, 0));
  for (int i = 0; i < 200; ++i) {
    const DvlSample a = all.Sample(t), b = miss0.Sample(t);
    EXPECT_FALSE(b.beam_valid[0]);
    for (size_t j = 1; j < 4; ++j) {
      EXPECT_EQ(a.beam_valid[j], b.beam_valid[j]);
      EXPECT_EQ(a.beam_velocity_m_s[j], b.beam_velocity_m_s[j]);
      EXPECT_EQ(a.beam_range_m[j], b.beam_range_m[j]);
    }
  }
}

TEST(SensorDvl, RefusesBadSpec) {
  DvlSpec spec;
  spec.beam_angle_rad = 0.0;
  EXPECT_THROW(DvlModel(spec, FlatSeabed(1.0), 1), std::invalid_argument);
  spec = DvlSpec{};
  spec.beam_dropout_prob = 1.5;
  EXPECT_THROW(DvlModel(spec, FlatSeabed(1.0), 1), std::invalid_argument);
  spec = DvlSpec{};
  spec.min_altitude_m = 60.0;
  EXPECT_THROW(DvlModel(spec, FlatSeabed(1.0), 1), std::invalid_argument);
  EXPECT_THROW(DvlModel(DvlSpec{}, RayCastFn{}, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant::sensors
