/// ImuModel: the specific force at rest and under acceleration at attitude, the white noise
/// per sample, the turn-on bias, the bias random walk's growth (Var = walk^2 T), determinism.
#include "uvms/plant/sensors/imu_model.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sensor_test_util.h"
#include "uvms/common/random.h"
#include "uvms/common/rotation.h"
#include "uvms/plant/sensors/sensor_streams.h"

namespace uvms::plant::sensors {
namespace {

using uvms::sensors::ImuSample;
using uvms::sensors::ImuSpec;

constexpr double kG = 9.81;

ImuSpec NoiseFree() {
  ImuSpec s;
  s.gyro_noise_density = s.gyro_bias_walk = s.gyro_turn_on_bias_std = 0.0;
  s.accel_noise_density = s.accel_bias_walk = s.accel_turn_on_bias_std = 0.0;
  return s;
}

TEST(SensorImu, AtRestLevelFeelsMinusG) {
  ImuModel imu(NoiseFree(), kG, 1);
  BodyTruth truth;
  const ImuSample s = imu.Sample(truth);
  EXPECT_EQ(s.specific_force_B, Eigen::Vector3d(0.0, 0.0, -kG));
  EXPECT_EQ(s.angular_rate_B, Eigen::Vector3d::Zero());
  EXPECT_TRUE(s.valid);
}

TEST(SensorImu, AcceleratingAtAttitude) {
  ImuModel imu(NoiseFree(), kG, 1);
  BodyTruth truth;
  truth.t = 3.0;
  truth.R_WB = math::RotationFromRpy(Eigen::Vector3d(0.3, -0.2, 2.0));
  truth.a_WB_W = Eigen::Vector3d(0.5, -1.0, 0.25);
  truth.w_WB_B = Eigen::Vector3d(0.01, -0.02, 0.3);
  const ImuSample s = imu.Sample(truth);
  const Eigen::Vector3d f = truth.R_WB.transpose() * (truth.a_WB_W - Eigen::Vector3d(0, 0, kG));
  EXPECT_LT((s.specific_force_B - f).norm(), 1e-12);
  EXPECT_EQ(s.angular_rate_B, truth.w_WB_B);
  EXPECT_EQ(s.t, 3.0);
  // Free fall feels nothing.
  truth.a_WB_W = Eigen::Vector3d(0.0, 0.0, kG);
  EXPECT_LT(imu.Sample(truth).specific_force_B.norm(), 1e-12);
}

// White noise per sample: std = density * sqrt(rate), zero mean (no walk, no turn-on bias).
TEST(SensorImu, WhiteNoisePerSample) {
  ImuSpec spec = NoiseFree();
  spec.rate_hz = 200.0;
  spec.gyro_noise_density = 3.4e-4;
  spec.accel_noise_density = 4.0e-3;
  ImuModel imu(spec, kG, 42);
  std::vector<double> gx, gz, ax, az;
  BodyTruth truth;
  for (int i = 0; i < 20000; ++i) {
    truth.t = i / spec.rate_hz;
    const ImuSample s = imu.Sample(truth);
    gx.push_back(s.angular_rate_B.x());
    gz.push_back(s.angular_rate_B.z());
    ax.push_back(s.specific_force_B.x());
    az.push_back(s.specific_force_B.z());
  }
  const double sg = 3.4e-4 * std::sqrt(200.0), sa = 4.0e-3 * std::sqrt(200.0);
  EXPECT_DOUBLE_EQ(imu.gyro_noise_std(), sg);
  test::ExpectNormal(gx, 0.0, sg, "gyro x noise");
  test::ExpectNormal(gz, 0.0, sg, "gyro z noise");
  test::ExpectNormal(ax, 0.0, sa, "accel x noise");
  test::ExpectNormal(az, -kG, sa, "accel z noise");
}

// Turn-on bias: drawn once (constant without walk), N(0, std^2) over seeds.
TEST(SensorImu, TurnOnBias) {
  ImuSpec spec = NoiseFree();
  spec.gyro_turn_on_bias_std = 0.002;
  spec.accel_turn_on_bias_std = 0.05;
  std::vector<double> g, a;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    ImuModel imu(spec, kG, random::MixSeed(7, seed, 0));
    const Eigen::Vector3d b = imu.gyro_bias();
    const ImuSample s = imu.Sample(BodyTruth{});
    EXPECT_EQ(imu.gyro_bias(), b);
    EXPECT_EQ(s.angular_rate_B, b);
    g.push_back(b.x());
    a.push_back(imu.accel_bias().y());
  }
  test::ExpectNormal(g, 0.0, 0.002, "gyro turn-on bias x over seeds");
  test::ExpectNormal(a, 0.0, 0.05, "accel turn-on bias y over seeds");
}

// Bias random walk: b(T) ~ N(0, walk^2 T) with T = steps / rate, over many seeds, at T and 2T
// (the variance grows linearly).
TEST(SensorImu, BiasRandomWalkGrowsAsWalkSquaredT) {
  ImuSpec spec = NoiseFree();
  spec.rate_hz = 100.0;
  spec.gyro_bias_walk = 3.9e-5;
  spec.accel_bias_walk = 6.0e-3;
  const int steps = 200;  // T = 2 s
  std::vector<double> g1, g2, a1, a2;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    ImuModel imu(spec, kG, random::MixSeed(11, seed, 3));
    for (int i = 1; i <= 2 * steps; ++i) {
      imu.Sample(BodyTruth{});
      if (i == steps || i == 2 * steps) {
        auto& g = i == steps ? g1 : g2;
        auto& a = i == steps ? a1 : a2;
        for (int k = 0; k < 3; ++k) {
          g.push_back(imu.gyro_bias()(k));
          a.push_back(imu.accel_bias()(k));
        }
      }
    }
  }
  const double T = steps / spec.rate_hz;
  test::ExpectNormal(g1, 0.0, 3.9e-5 * std::sqrt(T), "gyro bias after T=2 s (1000 seeds x 3 axes)");
  test::ExpectNormal(g2, 0.0, 3.9e-5 * std::sqrt(2 * T), "gyro bias after 2T=4 s");
  test::ExpectNormal(a1, 0.0, 6.0e-3 * std::sqrt(T), "accel bias after T=2 s");
  test::ExpectNormal(a2, 0.0, 6.0e-3 * std::sqrt(2 * T), "accel bias after 2T=4 s");
}

TEST(SensorImu, SameSeedSameDrawsDifferentStreamsIndependent) {
  const ImuSpec spec;  // defaults: noise and walk on
  ImuModel a(spec, kG, random::MixSeed(5, 0, 0));
  ImuModel b(spec, kG, random::MixSeed(5, 0, 0));
  ImuModel c(spec, kG, random::MixSeed(5, 0, 1));
  ImuModel d(spec, kG, random::MixSeed(5, 1, 0));
  std::vector<double> xa, xc, xd;
  for (int i = 0; i < 5000; ++i) {
    BodyTruth t;
    t.t = i * 0.005;
    const ImuSample sa = a.Sample(t), sb = b.Sample(t), sc = c.Sample(t), sd = d.Sample(t);
    ASSERT_EQ(std::memcmp(sa.specific_force_B.data(), sb.specific_force_B.data(), 3 * sizeof(double)), 0);
    ASSERT_EQ(std::memcmp(sa.angular_rate_B.data(), sb.angular_rate_B.data(), 3 * sizeof(double)), 0);
    xa.push_back(sa.angular_rate_B.x() - a.gyro_bias().x());
    xc.push_back(sc.angular_rate_B.x() - c.gyro_bias().x());
    xd.push_back(sd.angular_rate_B.x() - d.gyro_bias().x());
  }
  const double bound = 4.0 / std::sqrt(5000.0);
  const double rc = test::Correlation(xa, xc), rd = test::Correlation(xa, xd);
  std::printf("[ figures  ] gyro noise correlation between streams: sensor %.4f, vehicle %.4f "
              "(bound %.4f)\n", rc, rd, bound);
  EXPECT_LT(std::abs(rc), bound);
  EXPECT_LT(std::abs(rd), bound);
}

// The stream seeds of the six sensors of three vehicles are all distinct, and distinct from
// the plant's older streams 1-4.
TEST(SensorStreams, SeedsDistinct) {
  std::vector<uint64_t> seeds;
  for (uint64_t v = 0; v < 3; ++v) {
    for (uint64_t old = 1; old <= 4; ++old) seeds.push_back(random::MixSeed(123, v, old));
    for (SensorStream s : {SensorStream::kImu, SensorStream::kDvl, SensorStream::kDepth,
                           SensorStream::kAhrs, SensorStream::kUsbl, SensorStream::kFtDrift}) {
      seeds.push_back(SensorSeed(123, v, s));
    }
  }
  for (size_t i = 0; i < seeds.size(); ++i) {
    for (size_t j = i + 1; j < seeds.size(); ++j) EXPECT_NE(seeds[i], seeds[j]) << i << " " << j;
  }
}

TEST(SensorImu, RefusesBadSpec) {
  ImuSpec spec;
  spec.rate_hz = 0.0;
  EXPECT_THROW(ImuModel(spec, kG, 1), std::invalid_argument);
  spec = ImuSpec{};
  spec.gyro_noise_density = -1.0;
  EXPECT_THROW(ImuModel(spec, kG, 1), std::invalid_argument);
  EXPECT_THROW(ImuModel(ImuSpec{}, 0.0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant::sensors
