#pragma once
/// Seeded, portable random numbers: the same seed gives the same draws with every standard
/// library (std::normal_distribution differs between them, and runs must be identical byte for
/// byte). Every noise source of the stack takes its own stream, derived from the scenario seed
/// by MixSeed, so that adding a source never changes another source's draws.
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace uvms::random {

/// A seed for stream (a, b) of `seed` (e.g. a = vehicle index, b = sensor id): splitmix64-style
/// finaliser over the three, so that neighbouring streams are uncorrelated.
inline uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b) {
  uint64_t x = seed ^ (0x9E3779B97F4A7C15ULL * (a + 1)) ^ (0xC2B2AE3D27D4EB4FULL * (b + 7));
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

/// Standard normal draws by Box-Muller on raw 64-bit mt19937_64 draws, and uniform draws.
class Gaussian {
 public:
  explicit Gaussian(uint64_t seed) : rng_(seed) {}
  /// A normal draw with standard deviation `sigma` (0 for sigma <= 0, without a draw).
  double operator()(double sigma) {
    if (sigma <= 0.0) return 0.0;
    if (has_spare_) {
      has_spare_ = false;
      return sigma * spare_;
    }
    const double u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    constexpr double kTwoPi = 6.283185307179586476925286766559;
    spare_ = r * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return sigma * r * std::cos(kTwoPi * u2);
  }
  /// Three independent normal draws.
  Eigen::Vector3d Vec(double sigma) {
    const double a = (*this)(sigma), b = (*this)(sigma), c = (*this)(sigma);
    return Eigen::Vector3d(a, b, c);
  }
  /// A uniform draw in (0, 1).
  double Uniform() { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53; }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace uvms::random
