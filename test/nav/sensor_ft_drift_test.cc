/// FtBiasDrift: Var(b(T)) = walk^2 T over many seeds, independence of the step size,
/// determinism.
#include "uvms/plant/sensors/ft_drift.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sensor_test_util.h"
#include "uvms/common/random.h"

namespace uvms::plant::sensors {
namespace {

TEST(SensorFtDrift, VarianceGrowsAsWalkSquaredT) {
  const double fw = 0.05, tw = 0.002, T = 10.0;
  for (double dt : {0.01, 0.5}) {
    std::vector<double> f, tq;
    for (uint64_t seed = 0; seed < 1000; ++seed) {
      FtBiasDrift drift(fw, tw, random::MixSeed(8, seed, 6));
      const int steps = static_cast<int>(std::lround(T / dt));
      for (int i = 0; i < steps; ++i) drift.Step(dt);
      for (int k = 0; k < 3; ++k) {
        f.push_back(drift.bias_force_n()(k));
        tq.push_back(drift.bias_torque_nm()(k));
      }
    }
    const std::string dts = " (dt = " + std::to_string(dt) + " s, T = 10 s, 1000 seeds x 3 axes)";
    test::ExpectNormal(f, 0.0, fw * std::sqrt(T), "F/T force bias" + dts);
    test::ExpectNormal(tq, 0.0, tw * std::sqrt(T), "F/T torque bias" + dts);
  }
}

TEST(SensorFtDrift, DeterministicAndRefusesBadArguments) {
  FtBiasDrift a(0.1, 0.01, 3), b(0.1, 0.01, 3);
  for (int i = 0; i < 100; ++i) {
    a.Step(0.01);
    b.Step(0.01);
  }
  EXPECT_EQ(a.bias_force_n(), b.bias_force_n());
  EXPECT_EQ(a.bias_torque_nm(), b.bias_torque_nm());
  EXPECT_NE(a.bias_force_n(), Eigen::Vector3d::Zero());
  EXPECT_THROW(FtBiasDrift(-1.0, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(a.Step(-0.1), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant::sensors
