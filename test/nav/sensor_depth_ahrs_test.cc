/// DepthModel and AhrsModel: exact values without noise, noise statistics, the heading bias,
/// the heading wrap, determinism.
#include <cmath>
#include "uvms/common/constants.h"
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sensor_test_util.h"
#include "uvms/common/random.h"
#include "uvms/common/rotation.h"
#include "uvms/plant/sensors/ahrs_model.h"
#include "uvms/plant/sensors/depth_model.h"

namespace uvms::plant::sensors {
namespace {

using uvms::sensors::AhrsSample;
using uvms::sensors::AhrsSpec;
using uvms::sensors::DepthSpec;

using uvms::math::kPi;

TEST(SensorDepth, OffsetAndNoise) {
  DepthSpec spec;
  spec.noise_m = 0.0;
  spec.offset_m = 0.15;
  DepthModel exact(spec, 1);
  BodyTruth t;
  t.t = 2.5;
  t.p_WB = Eigen::Vector3d(3.0, -4.0, 17.25);
  EXPECT_EQ(exact.Sample(t).depth_m, 17.25 + 0.15);
  EXPECT_EQ(exact.Sample(t).t, 2.5);
  spec.noise_m = 0.002;  // Bar30-class
  DepthModel noisy(spec, 2);
  std::vector<double> d;
  for (int i = 0; i < 20000; ++i) d.push_back(noisy.Sample(t).depth_m);
  test::ExpectNormal(d, 17.4, 0.002, "depth");
}

TEST(SensorDepth, DeterministicAndRefusesBadSpec) {
  DepthModel a(DepthSpec{}, 99), b(DepthSpec{}, 99);
  BodyTruth t;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.Sample(t).depth_m, b.Sample(t).depth_m);
  DepthSpec spec;
  spec.noise_m = -0.1;
  EXPECT_THROW(DepthModel(spec, 1), std::invalid_argument);
  spec = DepthSpec{};
  spec.rate_hz = -1.0;
  EXPECT_THROW(DepthModel(spec, 1), std::invalid_argument);
}

AhrsSpec NoiseFreeAhrs() {
  AhrsSpec s;
  s.roll_pitch_noise_rad = s.heading_noise_rad = s.heading_bias_std_rad = 0.0;
  return s;
}

TEST(SensorAhrs, ExactWithoutNoise) {
  AhrsModel ahrs(NoiseFreeAhrs(), 1);
  double worst = 0.0;
  for (double roll : {-0.5, 0.0, 0.3}) {
    for (double pitch : {-0.4, 0.0, 0.2}) {
      for (double yaw : {-3.0, -1.0, 0.0, 2.0, kPi}) {
        BodyTruth t;
        t.R_WB = math::RotationFromRpy(Eigen::Vector3d(roll, pitch, yaw));
        const AhrsSample s = ahrs.Sample(t);
        worst = std::max(worst, std::abs(s.rpy.x() - roll));
        worst = std::max(worst, std::abs(s.rpy.y() - pitch));
        worst = std::max(worst, std::abs(math::WrapAngle(s.rpy.z() - yaw)));
        EXPECT_GT(s.rpy.z(), -kPi);
        EXPECT_LE(s.rpy.z(), kPi);
      }
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(SensorAhrs, HeadingBiasAndWrap) {
  AhrsSpec spec = NoiseFreeAhrs();
  spec.heading_bias_std_rad = 0.05;
  std::vector<double> bias;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    AhrsModel ahrs(spec, random::MixSeed(1, seed, 4));
    BodyTruth t;
    t.R_WB = math::RotationFromRpy(Eigen::Vector3d(0.0, 0.0, kPi - 0.01));
    const double h = ahrs.Sample(t).rpy.z();
    EXPECT_GT(h, -kPi);
    EXPECT_LE(h, kPi);
    EXPECT_NEAR(math::WrapAngle(h - (kPi - 0.01)), ahrs.heading_bias(), 1e-12);
    bias.push_back(ahrs.heading_bias());
  }
  test::ExpectNormal(bias, 0.0, 0.05, "AHRS heading bias over seeds");
}

TEST(SensorAhrs, NoiseStatistics) {
  const AhrsSpec spec;  // defaults: 0.0035 rad roll/pitch, 0.0087 rad heading, no bias
  AhrsModel ahrs(spec, 5);
  BodyTruth t;
  t.R_WB = math::RotationFromRpy(Eigen::Vector3d(0.1, -0.2, 0.5));
  std::vector<double> r, p, h;
  for (int i = 0; i < 20000; ++i) {
    const AhrsSample s = ahrs.Sample(t);
    r.push_back(s.rpy.x());
    p.push_back(s.rpy.y());
    h.push_back(s.rpy.z());
  }
  test::ExpectNormal(r, 0.1, spec.roll_pitch_noise_rad, "AHRS roll");
  test::ExpectNormal(p, -0.2, spec.roll_pitch_noise_rad, "AHRS pitch");
  test::ExpectNormal(h, 0.5, spec.heading_noise_rad, "AHRS heading");
}

}  // namespace
}  // namespace uvms::plant::sensors
