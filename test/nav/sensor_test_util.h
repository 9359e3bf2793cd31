#pragma once
/// Statistics shared by the sensor model tests (test/nav/sensor_*_test.cc): sample moments and
/// the bounds that make a statistical check meaningful for its sample count.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace uvms::plant::sensors::test {

/// Sample mean.
inline double Mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

/// Unbiased sample variance.
inline double Variance(const std::vector<double>& x) {
  const double m = Mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

/// Second moment about a known mean (e.g. 0 for a random walk started at 0).
inline double MeanSquare(const std::vector<double>& x, double about = 0.0) {
  double s = 0.0;
  for (double v : x) s += (v - about) * (v - about);
  return s / static_cast<double>(x.size());
}

/// Checks that x is a sample of N(mean, sigma^2): the sample mean within 4 standard errors
/// (4 sigma / sqrt(N)), and the sample variance within the chi-square bound
/// |s^2 / sigma^2 - 1| <= 4 sqrt(2 / (N - 1)) (the normal approximation of chi^2(N-1)/(N-1),
/// 4 of its standard deviations). Prints the measured figures.
inline void ExpectNormal(const std::vector<double>& x, double mean, double sigma,
                         const std::string& what) {
  const double n = static_cast<double>(x.size());
  const double m = Mean(x);
  const double s2 = Variance(x);
  const double se = sigma / std::sqrt(n);
  const double var_bound = 4.0 * std::sqrt(2.0 / (n - 1.0));
  std::printf("[ figures  ] %s: N=%.0f mean=%.6g (expected %.6g, 4 SE=%.3g) std=%.6g "
              "(expected %.6g, ratio^2-1=%.4f, bound %.4f)\n",
              what.c_str(), n, m, mean, 4.0 * se, std::sqrt(s2), sigma, s2 / (sigma * sigma) - 1.0,
              var_bound);
  EXPECT_NEAR(m, mean, 4.0 * se) << what;
  EXPECT_NEAR(s2 / (sigma * sigma), 1.0, var_bound) << what;
}

/// Checks that `count` successes out of `n` Bernoulli(p) trials lie within 4 binomial
/// standard deviations of n p. Prints the measured rate.
inline void ExpectBinomial(long count, long n, double p, const std::string& what) {
  const double expected = static_cast<double>(n) * p;
  const double sd = std::sqrt(static_cast<double>(n) * p * (1.0 - p));
  std::printf("[ figures  ] %s: %ld / %ld = %.5f (expected %.5f, 4 sd = %.5f)\n", what.c_str(),
              count, n, static_cast<double>(count) / static_cast<double>(n), p,
              4.0 * sd / static_cast<double>(n));
  EXPECT_NEAR(static_cast<double>(count), expected, 4.0 * sd + 1e-9) << what;
}

/// Sample correlation coefficient of two equally long sequences.
inline double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double ma = Mean(a), mb = Mean(b);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

}  // namespace uvms::plant::sensors::test
