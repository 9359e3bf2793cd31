#include "uvms/plant/current_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "uvms/common/constants.h"

namespace uvms::plant {
namespace {

using ::uvms::math::kPi;
// Largest grid index GaussMarkovCurrent generates (1e9 points of 0.1 s = 3 years).
constexpr double kMaxGridIndex = 1e9;
// Below this mu dt [-] the exact variance formula is replaced by its limit sigma^2 dt.
constexpr double kRandomWalkLimit = 1e-12;

std::string Describe(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

void CheckQueryTime(double t, const char* who) {
  if (!std::isfinite(t) || t < 0.0) {
    std::ostringstream out;
    out << who << ": query time t = " << t << " s is invalid; expected a finite t >= 0";
    throw std::out_of_range(out.str());
  }
}

void RequireFinite(const Eigen::Vector3d& v, const char* who, const char* field) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string(who) + ": " + field + " = " + Describe(v) +
                                " is not finite");
  }
}

void RequireNonNegative(const Eigen::Vector3d& v, const char* who, const char* field) {
  RequireFinite(v, who, field);
  if ((v.array() < 0.0).any()) {
    throw std::invalid_argument(std::string(who) + ": " + field + " = " + Describe(v) +
                                " must be >= 0 on every axis");
  }
}

}  // namespace

// ---- SinusoidalCurrent ------------------------------------------------------------------

SinusoidalCurrent::SinusoidalCurrent(const SinusoidalCurrentParams& params) : params_(params) {
  constexpr const char* kWho = "SinusoidalCurrent";
  RequireFinite(params_.amplitude_W, kWho, "amplitude_W");
  RequireFinite(params_.half_period_s, kWho, "half_period_s");
  RequireFinite(params_.phase_rad, kWho, "phase_rad");
  if ((params_.half_period_s.array() <= 0.0).any()) {
    throw std::invalid_argument("SinusoidalCurrent: half_period_s = " +
                                Describe(params_.half_period_s) +
                                " s must be > 0 on every axis (the argument is pi t / T)");
  }
}

Eigen::Vector3d SinusoidalCurrent::VelocityW(double t) const {
  CheckQueryTime(t, "SinusoidalCurrent::VelocityW");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const double omega = kPi / params_.half_period_s[i];  // [rad/s]
    v[i] = params_.amplitude_W[i] * std::sin(omega * t + params_.phase_rad[i]);
  }
  return v;
}

Eigen::Vector3d SinusoidalCurrent::AccelerationW(double t) const {
  CheckQueryTime(t, "SinusoidalCurrent::AccelerationW");
  Eigen::Vector3d a;
  for (int i = 0; i < 3; ++i) {
    const double omega = kPi / params_.half_period_s[i];  // [rad/s]
    a[i] = params_.amplitude_W[i] * omega * std::cos(omega * t + params_.phase_rad[i]);
  }
  return a;
}

// ---- ConstantCurrent --------------------------------------------------------------------

ConstantCurrent::ConstantCurrent(const Eigen::Vector3d& v_W) : v_W_(v_W) {
  RequireFinite(v_W_, "ConstantCurrent", "v_W");
}

Eigen::Vector3d ConstantCurrent::VelocityW(double t) const {
  CheckQueryTime(t, "ConstantCurrent::VelocityW");
  return v_W_;
}

Eigen::Vector3d ConstantCurrent::AccelerationW(double t) const {
  CheckQueryTime(t, "ConstantCurrent::AccelerationW");
  return Eigen::Vector3d::Zero();
}

// ---- GaussMarkovCurrent -----------------------------------------------------------------

GaussMarkovCurrent::GaussMarkovCurrent(const GaussMarkovCurrentParams& params)
    : params_(params), rng_(params.seed) {
  constexpr const char* kWho = "GaussMarkovCurrent";
  RequireFinite(params_.mean_W, kWho, "mean_W");
  RequireNonNegative(params_.mu_per_s, kWho, "mu_per_s");
  RequireNonNegative(params_.sigma, kWho, "sigma");
  RequireFinite(params_.v_min_W, kWho, "v_min_W");
  RequireFinite(params_.v_max_W, kWho, "v_max_W");
  if ((params_.v_min_W.array() > params_.mean_W.array()).any() ||
      (params_.mean_W.array() > params_.v_max_W.array()).any()) {
    throw std::invalid_argument("GaussMarkovCurrent: need v_min_W <= mean_W <= v_max_W on every "
                                "axis; got v_min_W = " + Describe(params_.v_min_W) +
                                ", mean_W = " + Describe(params_.mean_W) +
                                ", v_max_W = " + Describe(params_.v_max_W));
  }
  if (!std::isfinite(params_.dt_s) || params_.dt_s <= 0.0) {
    throw std::invalid_argument("GaussMarkovCurrent: dt_s = " + std::to_string(params_.dt_s) +
                                " s must be finite and > 0");
  }
  if (!std::isfinite(params_.history_s) || params_.history_s <= 0.0) {
    throw std::invalid_argument("GaussMarkovCurrent: history_s = " +
                                std::to_string(params_.history_s) + " s must be finite and > 0");
  }
  const double dt = params_.dt_s;
  for (int i = 0; i < 3; ++i) {
    const double mu = params_.mu_per_s[i];
    const double s2 = params_.sigma[i] * params_.sigma[i];
    phi_[i] = std::exp(-mu * dt);
    // Exact OU transition variance sigma^2 (1 - e^{-2 mu dt}) / (2 mu); sigma^2 dt as mu -> 0.
    const double variance = (mu * dt < kRandomWalkLimit)
                                ? s2 * dt
                                : s2 * (-std::expm1(-2.0 * mu * dt)) / (2.0 * mu);
    noise_std_[i] = std::sqrt(variance);
  }
  const double history_points = std::ceil(params_.history_s / dt) + 2.0;
  max_samples_ = static_cast<std::size_t>(std::min(history_points, kMaxGridIndex));
  samples_.push_back(params_.mean_W);  // v(t_0 = 0) = mean
  first_index_ = 0;
}

double GaussMarkovCurrent::StandardNormal() const {
  // Box-Muller on 53-bit uniforms: u1 in (0, 1], u2 in [0, 1).
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  const double u1 = static_cast<double>((rng_() >> 11) + 1) * kTwoToMinus53;
  const double u2 = static_cast<double>(rng_() >> 11) * kTwoToMinus53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

void GaussMarkovCurrent::ExtendTo(std::int64_t k) const {
  while (first_index_ + static_cast<std::int64_t>(samples_.size()) - 1 < k) {
    const Eigen::Vector3d& v_k = samples_.back();
    Eigen::Vector3d v_next;
    for (int i = 0; i < 3; ++i) {
      const double x_k = v_k[i] - params_.mean_W[i];
      const double x_next = phi_[i] * x_k + noise_std_[i] * StandardNormal();
      // Saturating integrator (Fossen 2011, Sec. 8.3): the state itself is clamped.
      v_next[i] = std::clamp(params_.mean_W[i] + x_next, params_.v_min_W[i], params_.v_max_W[i]);
    }
    samples_.push_back(v_next);
    if (samples_.size() > max_samples_) {
      samples_.pop_front();
      ++first_index_;
    }
  }
}

std::size_t GaussMarkovCurrent::Locate(double t, double* fraction) const {
  CheckQueryTime(t, "GaussMarkovCurrent");
  const double x = t / params_.dt_s;
  if (x + 1.0 > kMaxGridIndex) {
    std::ostringstream out;
    out << "GaussMarkovCurrent: query time t = " << t << " s needs more than " << kMaxGridIndex
        << " grid points of dt_s = " << params_.dt_s << " s";
    throw std::out_of_range(out.str());
  }
  const auto k = static_cast<std::int64_t>(std::floor(x));
  ExtendTo(k + 1);
  if (k < first_index_) {
    std::ostringstream out;
    out << "GaussMarkovCurrent: query time t = " << t
        << " s is before the retained history (earliest t = "
        << static_cast<double>(first_index_) * params_.dt_s
        << " s); increase history_s (now " << params_.history_s << " s)";
    throw std::out_of_range(out.str());
  }
  *fraction = x - static_cast<double>(k);
  return static_cast<std::size_t>(k - first_index_);
}

Eigen::Vector3d GaussMarkovCurrent::VelocityW(double t) const {
  double f = 0.0;
  const std::size_t i = Locate(t, &f);
  return (1.0 - f) * samples_[i] + f * samples_[i + 1];
}

Eigen::Vector3d GaussMarkovCurrent::AccelerationW(double t) const {
  double f = 0.0;
  const std::size_t i = Locate(t, &f);
  return (samples_[i + 1] - samples_[i]) / params_.dt_s;
}

// ---- factory ----------------------------------------------------------------------------

std::unique_ptr<CurrentModel> MakeCurrentModel(const std::string& type,
                                               const CurrentModelParams& params) {
  if (type == "sinusoidal") {
    return std::make_unique<SinusoidalCurrent>(params.sinusoidal);
  }
  if (type == "constant") {
    return std::make_unique<ConstantCurrent>(params.constant_v_W);
  }
  if (type == "gauss_markov") {
    return std::make_unique<GaussMarkovCurrent>(params.gauss_markov);
  }
  throw std::invalid_argument("unknown current model '" + type +
                              "'; expected one of: sinusoidal, constant, gauss_markov");
}

}  // namespace uvms::plant
