// Current models: the paper's sinusoid at hand-picked times, the constant current, and the
// seeded Gauss-Markov process (determinism, stationary statistics, bounds, history).

#include "uvms/plant/current_model.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "uvms/common/constants.h"

namespace uvms::plant {
namespace {

using uvms::test::CompareMatrices;

using ::uvms::math::kPi;

TEST(SinusoidalCurrent, PaperDefaultAtHandPickedTimes) {
  const SinusoidalCurrent c;
  // v_cx = 0.3 sin(pi t / 15), v_cy = 0.3 cos(pi t / 15), v_cz = 0.
  EXPECT_TRUE(CompareMatrices(c.VelocityW(0.0), Eigen::Vector3d(0.0, 0.3, 0.0), 1e-12));
  EXPECT_TRUE(CompareMatrices(c.VelocityW(7.5), Eigen::Vector3d(0.3, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(CompareMatrices(c.VelocityW(15.0), Eigen::Vector3d(0.0, -0.3, 0.0), 1e-12));
  // Derivative: 0.3 pi / 15 (cos, -sin) = (0.0628319, 0) at t = 0, (0, -0.0628319) at 7.5 s.
  EXPECT_TRUE(CompareMatrices(c.AccelerationW(0.0), Eigen::Vector3d(0.3 * kPi / 15.0, 0.0, 0.0),
                           1e-12));
  EXPECT_TRUE(CompareMatrices(c.AccelerationW(7.5), Eigen::Vector3d(0.0, -0.3 * kPi / 15.0, 0.0),
                           1e-12));
}

TEST(SinusoidalCurrent, AccelerationIsTheDerivativeOfVelocity) {
  SinusoidalCurrentParams params;
  params.amplitude_W = Eigen::Vector3d(0.2, -0.1, 0.05);
  params.half_period_s = Eigen::Vector3d(10.0, 4.0, 7.0);
  params.phase_rad = Eigen::Vector3d(0.3, 1.0, -0.2);
  const SinusoidalCurrent c(params);
  for (double t : {0.5, 3.0, 11.2, 40.0}) {
    const double h = 1e-5;
    const Eigen::Vector3d numeric = (c.VelocityW(t + h) - c.VelocityW(t - h)) / (2 * h);
    EXPECT_TRUE(CompareMatrices(c.AccelerationW(t), numeric, 1e-9)) << "t = " << t;
  }
}

TEST(SinusoidalCurrent, PerAxisParametersAndValidation) {
  SinusoidalCurrentParams params;
  params.amplitude_W.z() = 0.1;
  params.half_period_s.z() = 5.0;
  const SinusoidalCurrent c(params);
  EXPECT_NEAR(c.VelocityW(2.5).z(), 0.1, 1e-15);  // 0.1 sin(pi/2)
  params.half_period_s.y() = 0.0;
  EXPECT_THROW(SinusoidalCurrent{params}, std::invalid_argument);
  EXPECT_THROW(c.VelocityW(-1.0), std::out_of_range);
  EXPECT_THROW(c.VelocityW(std::nan("")), std::out_of_range);
}

TEST(ConstantCurrent, ConstantWithZeroAcceleration) {
  const ConstantCurrent c(Eigen::Vector3d(0.1, -0.2, 0.03));
  EXPECT_TRUE(CompareMatrices(c.VelocityW(123.0), Eigen::Vector3d(0.1, -0.2, 0.03), 0.0));
  EXPECT_TRUE(CompareMatrices(c.AccelerationW(5.0), Eigen::Vector3d::Zero(), 0.0));
  EXPECT_THROW(ConstantCurrent(Eigen::Vector3d(INFINITY, 0, 0)), std::invalid_argument);
}

GaussMarkovCurrentParams NoisyParams(std::uint64_t seed) {
  GaussMarkovCurrentParams p;
  p.mean_W = Eigen::Vector3d(0.1, -0.05, 0.0);
  p.mu_per_s = Eigen::Vector3d(0.5, 0.2, 1.0);
  p.sigma = Eigen::Vector3d(0.2, 0.1, 0.05);
  p.v_min_W = Eigen::Vector3d::Constant(-100.0);
  p.v_max_W = Eigen::Vector3d::Constant(100.0);
  p.dt_s = 0.1;
  p.seed = seed;
  return p;
}

TEST(GaussMarkovCurrent, SameSeedSameValuesWhateverTheQueryOrder) {
  const GaussMarkovCurrent forward(NoisyParams(11));
  const GaussMarkovCurrent backward(NoisyParams(11));
  const std::vector<double> times = {0.0, 0.05, 0.1, 0.37, 3.33, 10.0, 99.99, 100.0};
  // `backward` jumps to the end first, then walks back inside its history.
  backward.VelocityW(200.0);
  for (auto it = times.rbegin(); it != times.rend(); ++it) {
    backward.VelocityW(*it);
  }
  for (double t : times) {
    const Eigen::Vector3d v = forward.VelocityW(t);
    EXPECT_EQ(v, backward.VelocityW(t)) << "t = " << t;
    EXPECT_EQ(v, forward.VelocityW(t)) << "same t twice, t = " << t;
    EXPECT_EQ(forward.AccelerationW(t), backward.AccelerationW(t)) << "t = " << t;
  }
  EXPECT_TRUE(CompareMatrices(forward.VelocityW(0.0), NoisyParams(11).mean_W, 0.0));
}

TEST(GaussMarkovCurrent, DifferentSeedDifferentValues) {
  const GaussMarkovCurrent a(NoisyParams(11));
  const GaussMarkovCurrent b(NoisyParams(12));
  for (double t : {0.1, 1.0, 10.0}) {
    const Eigen::Vector3d d = a.VelocityW(t) - b.VelocityW(t);
    EXPECT_GT(d.cwiseAbs().minCoeff(), 0.0) << "t = " << t;
  }
}

TEST(GaussMarkovCurrent, InterpolatesLinearlyAndAccelerationIsTheSlope) {
  const GaussMarkovCurrent c(NoisyParams(5));
  const Eigen::Vector3d v1 = c.VelocityW(1.0);
  const Eigen::Vector3d v2 = c.VelocityW(1.1);
  EXPECT_TRUE(CompareMatrices(c.VelocityW(1.025), 0.75 * v1 + 0.25 * v2, 1e-12));
  EXPECT_TRUE(CompareMatrices(c.AccelerationW(1.025), (v2 - v1) / 0.1, 1e-9));
}

TEST(GaussMarkovCurrent, StationaryVarianceIsSigmaSquaredOverTwoMu) {
  const GaussMarkovCurrentParams p = NoisyParams(2024);
  const GaussMarkovCurrent c(p);
  constexpr int kBurnIn = 1000;   // 100 s = 20 correlation times of the slowest axis (mu = 0.2)
  constexpr int kN = 400000;      // 40000 s of grid points
  Eigen::Array3d sum = Eigen::Array3d::Zero(), sum2 = Eigen::Array3d::Zero();
  Eigen::Array3d lag1 = Eigen::Array3d::Zero();
  Eigen::Array3d previous = (c.VelocityW(kBurnIn * p.dt_s) - p.mean_W).array();
  for (int k = 1; k <= kN; ++k) {
    const Eigen::Array3d x = (c.VelocityW((kBurnIn + k) * p.dt_s) - p.mean_W).array();
    sum += x;
    sum2 += x * x;
    lag1 += x * previous;
    previous = x;
  }
  const Eigen::Array3d mean = sum / kN;
  const Eigen::Array3d variance = sum2 / kN - mean * mean;
  const Eigen::Array3d expected = p.sigma.array().square() / (2.0 * p.mu_per_s.array());
  const Eigen::Array3d phi = (-p.mu_per_s.array() * p.dt_s).exp();
  for (int i = 0; i < 3; ++i) {
    // Std of the variance estimate ~ expected * sqrt(2 (1 + phi^2) / ((1 - phi^2) N)) <= 1.6 %
    // on the slowest axis: allow 8 %.
    EXPECT_NEAR(variance[i] / expected[i], 1.0, 0.08) << "axis " << i;
    EXPECT_NEAR(mean[i], 0.0, 5.0 * std::sqrt(expected[i] * (1 + phi[i]) / ((1 - phi[i]) * kN)))
        << "axis " << i;
    EXPECT_NEAR(lag1[i] / sum2[i], phi[i], 0.01) << "axis " << i;  // exp(-mu dt)
  }
}

TEST(GaussMarkovCurrent, StaysWithinBounds) {
  GaussMarkovCurrentParams p = NoisyParams(9);
  p.mean_W = Eigen::Vector3d(0.0, 0.02, 0.0);
  p.mu_per_s = Eigen::Vector3d(0.0, 0.01, 0.05);  // includes the random walk (mu = 0)
  p.sigma = Eigen::Vector3d::Constant(0.3);       // far wider than the bounds
  p.v_min_W = Eigen::Vector3d(-0.05, 0.0, -0.1);
  p.v_max_W = Eigen::Vector3d(0.05, 0.1, 0.0);
  const GaussMarkovCurrent c(p);
  Eigen::Array3i at_min = Eigen::Array3i::Zero(), at_max = Eigen::Array3i::Zero();
  for (int k = 0; k <= 20000; ++k) {
    const Eigen::Vector3d v = c.VelocityW(0.037 * k);  // off-grid too
    for (int i = 0; i < 3; ++i) {
      ASSERT_GE(v[i], p.v_min_W[i]) << "axis " << i << " k " << k;
      ASSERT_LE(v[i], p.v_max_W[i]) << "axis " << i << " k " << k;
      at_min[i] += v[i] == p.v_min_W[i];
      at_max[i] += v[i] == p.v_max_W[i];
    }
  }
  EXPECT_GT(at_min.minCoeff(), 0);
  EXPECT_GT(at_max.minCoeff(), 0);
}

TEST(GaussMarkovCurrent, HistoryWindowAndInvalidQueries) {
  GaussMarkovCurrentParams p = NoisyParams(1);
  p.history_s = 10.0;
  const GaussMarkovCurrent c(p);
  const Eigen::Vector3d v95 = c.VelocityW(95.0);
  c.VelocityW(100.0);
  EXPECT_EQ(c.VelocityW(95.0), v95);  // within the retained 10 s
  EXPECT_THROW(c.VelocityW(50.0), std::out_of_range);
  EXPECT_THROW(c.VelocityW(-0.1), std::out_of_range);
  EXPECT_THROW(c.AccelerationW(INFINITY), std::out_of_range);
}

TEST(GaussMarkovCurrent, RejectsInvalidParameters) {
  GaussMarkovCurrentParams p = NoisyParams(1);
  p.mu_per_s.x() = -0.1;
  EXPECT_THROW(GaussMarkovCurrent{p}, std::invalid_argument);
  p = NoisyParams(1);
  p.dt_s = 0.0;
  EXPECT_THROW(GaussMarkovCurrent{p}, std::invalid_argument);
  p = NoisyParams(1);
  p.v_max_W.y() = -1.0;  // below the mean
  EXPECT_THROW(GaussMarkovCurrent{p}, std::invalid_argument);
  p = NoisyParams(1);
  p.sigma.z() = std::nan("");
  EXPECT_THROW(GaussMarkovCurrent{p}, std::invalid_argument);
}

TEST(MakeCurrentModel, BuildsEachTypeAndNamesTheChoicesOtherwise) {
  CurrentModelParams params;
  params.constant_v_W = Eigen::Vector3d(0.0, 0.4, 0.0);
  EXPECT_TRUE(CompareMatrices(MakeCurrentModel("sinusoidal", params)->VelocityW(7.5),
                           Eigen::Vector3d(0.3, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(CompareMatrices(MakeCurrentModel("constant", params)->VelocityW(1.0),
                           Eigen::Vector3d(0.0, 0.4, 0.0), 0.0));
  EXPECT_NE(dynamic_cast<GaussMarkovCurrent*>(MakeCurrentModel("gauss_markov", params).get()),
            nullptr);
  try {
    MakeCurrentModel("tidal", params);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown current model 'tidal'; expected one of: sinusoidal, constant, "
              "gauss_markov");
  }
}

}  // namespace
}  // namespace uvms::plant
