#pragma once

/// @file
/// Models of a uniform (spatially constant), irrotational sea current, queried by simulation
/// time. Velocities are of the water C in the world frame W (NED), expressed in W [m/s];
/// accelerations are their time derivatives in W [m/s^2]. Time t is simulation time [s], t >= 0.
/// No clock, no globals: randomness comes only from an explicit seed.

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>

namespace uvms::plant {

/// A uniform current as a function of simulation time.
class CurrentModel {
 public:
  virtual ~CurrentModel() = default;

  /// Water velocity v_WC_W(t) [m/s] in W (NED).
  /// @param t simulation time [s], finite and >= 0.
  /// @throws std::out_of_range if t is negative or not finite (and see subclasses).
  virtual Eigen::Vector3d VelocityW(double t) const = 0;

  /// Time derivative in W of v_WC_W at t [m/s^2].
  /// @param t simulation time [s], finite and >= 0.
  /// @throws std::out_of_range if t is negative or not finite (and see subclasses).
  virtual Eigen::Vector3d AccelerationW(double t) const = 0;
};

/// Parameters of SinusoidalCurrent: per axis i (N, E, D),
///   v_i(t) = amplitude_i sin(pi t / half_period_i + phase_i).
/// The defaults are the paper's current (seed/000, Sec. IV):
///   v_cx = 0.3 sin(pi t / 15), v_cy = 0.3 cos(pi t / 15), v_cz = 0   [m/s].
struct SinusoidalCurrentParams {
  /// Amplitude per axis of W [m/s].
  Eigen::Vector3d amplitude_W = Eigen::Vector3d(0.3, 0.3, 0.0);
  /// T per axis [s], > 0: the argument is pi t / T, so the full period is 2 T (30 s default).
  Eigen::Vector3d half_period_s = Eigen::Vector3d(15.0, 15.0, 15.0);
  /// Phase per axis [rad]; pi/2 turns the sine into the paper's cosine for y.
  Eigen::Vector3d phase_rad = Eigen::Vector3d(0.0, 1.5707963267948966, 0.0);
};

/// The paper's sinusoidal current (default), generalised per axis.
class SinusoidalCurrent final : public CurrentModel {
 public:
  /// @throws std::invalid_argument if a value is not finite or a half period is <= 0.
  explicit SinusoidalCurrent(const SinusoidalCurrentParams& params = SinusoidalCurrentParams());

  Eigen::Vector3d VelocityW(double t) const override;
  Eigen::Vector3d AccelerationW(double t) const override;

  const SinusoidalCurrentParams& params() const { return params_; }

 private:
  SinusoidalCurrentParams params_;
};

/// A constant current: v_WC_W(t) = v_W, zero acceleration.
class ConstantCurrent final : public CurrentModel {
 public:
  /// @param v_W current velocity in W [m/s], finite.
  /// @throws std::invalid_argument if v_W is not finite.
  explicit ConstantCurrent(const Eigen::Vector3d& v_W);

  Eigen::Vector3d VelocityW(double t) const override;
  Eigen::Vector3d AccelerationW(double t) const override;

 private:
  Eigen::Vector3d v_W_;
};

/// Parameters of GaussMarkovCurrent (per axis of W).
struct GaussMarkovCurrentParams {
  /// Mean velocity per axis [m/s]; the process starts there at t = 0.
  Eigen::Vector3d mean_W = Eigen::Vector3d::Zero();
  /// Inverse correlation time mu per axis [1/s], >= 0 (0 gives a bounded random walk).
  Eigen::Vector3d mu_per_s = Eigen::Vector3d::Constant(0.02);
  /// sigma per axis [m s^-3/2]: the white noise w has spectral density sigma^2 [m^2/s^3], so
  /// the stationary variance is sigma^2 / (2 mu) [m^2/s^2] (0.1 m/s std by default).
  Eigen::Vector3d sigma = Eigen::Vector3d::Constant(0.02);
  /// Lower bound per axis [m/s], <= mean_W.
  Eigen::Vector3d v_min_W = Eigen::Vector3d::Constant(-0.5);
  /// Upper bound per axis [m/s], >= mean_W.
  Eigen::Vector3d v_max_W = Eigen::Vector3d::Constant(0.5);
  /// Fixed internal grid step dt_gm [s], > 0; queries interpolate linearly between grid points.
  double dt_s = 0.1;
  /// Seed of the std::mt19937_64 that drives the noise (from the scenario config).
  std::uint64_t seed = 1;
  /// How far back before the newest computed grid point a query may reach [s], > 0. Older grid
  /// points are discarded; a query before the retained history throws.
  double history_s = 3600.0;
};

/// First-order Gauss-Markov current per axis (Fossen 2011, Sec. 8.3: V_c_dot + mu V_c = w,
/// with a saturating integrator V_min <= V_c <= V_max):
///   x = v - mean,  x_dot = -mu x + w,  E[w(t) w(s)] = sigma^2 delta(t - s),
/// discretised exactly on the grid t_k = k dt_gm (Ornstein-Uhlenbeck transition):
///   x_{k+1} = exp(-mu dt) x_k + sqrt(sigma^2 (1 - exp(-2 mu dt)) / (2 mu)) n_k,  n_k ~ N(0, 1)
///   (-> sigma^2 dt when mu = 0), then v_{k+1} = clamp(mean + x_{k+1}, v_min, v_max).
/// The grid is generated lazily in order k = 1, 2, ... from the seed alone, so every query is a
/// deterministic function of (params, t): the same t twice gives the same answer, whatever the
/// order of queries; querying backwards within the retained history is allowed.
/// VelocityW is the linear interpolant of the grid; AccelerationW is its derivative, the
/// constant (v_{k+1} - v_k) / dt_gm on [t_k, t_{k+1}) (the white-noise process itself has no
/// derivative). N(0, 1) draws use Box-Muller on the raw 64-bit output of std::mt19937_64
/// (std::normal_distribution is implementation-defined, so it would not reproduce across
/// standard libraries); draw order is x, y, z per step, also for axes with sigma = 0.
/// Cost: O(t / dt_gm) the first time t is reached. Not thread-safe (queries extend a cache).
class GaussMarkovCurrent final : public CurrentModel {
 public:
  /// @throws std::invalid_argument naming the field if a value is not finite, mu < 0,
  ///         sigma < 0, dt_s <= 0, history_s <= 0 or not v_min <= mean <= v_max.
  explicit GaussMarkovCurrent(const GaussMarkovCurrentParams& params);

  /// @throws std::out_of_range if t < 0, not finite, before the retained history, or so far
  ///         ahead that the grid would exceed 1e9 points.
  Eigen::Vector3d VelocityW(double t) const override;
  /// @throws as VelocityW.
  Eigen::Vector3d AccelerationW(double t) const override;

  const GaussMarkovCurrentParams& params() const { return params_; }

 private:
  // For k = floor(t / dt): makes grid points k and k + 1 available and returns the position of
  // k in samples_; *fraction = t / dt - k in [0, 1].
  std::size_t Locate(double t, double* fraction) const;
  // Generates grid points up to and including index k.
  void ExtendTo(std::int64_t k) const;
  double StandardNormal() const;

  GaussMarkovCurrentParams params_;
  Eigen::Array3d phi_;        // exp(-mu dt) per axis
  Eigen::Array3d noise_std_;  // standard deviation of the discrete noise per axis [m/s]
  std::size_t max_samples_ = 0;
  mutable std::mt19937_64 rng_;
  mutable std::deque<Eigen::Vector3d> samples_;  // v at grid indices first_index_, ...
  mutable std::int64_t first_index_ = 0;
};

/// Parameters for MakeCurrentModel; only the block of the chosen type is read.
struct CurrentModelParams {
  SinusoidalCurrentParams sinusoidal;
  /// Velocity for type "constant" [m/s] in W.
  Eigen::Vector3d constant_v_W = Eigen::Vector3d::Zero();
  GaussMarkovCurrentParams gauss_markov;
};

/// Builds a current model by name: "sinusoidal", "constant" or "gauss_markov".
/// @throws std::invalid_argument "unknown current model 'X'; expected one of: sinusoidal,
///         constant, gauss_markov", or the constructor's error for invalid parameters.
std::unique_ptr<CurrentModel> MakeCurrentModel(const std::string& type,
                                               const CurrentModelParams& params);

}  // namespace uvms::plant
