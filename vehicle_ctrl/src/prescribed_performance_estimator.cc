#include "uvms/ctrl/prescribed_performance_estimator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "error_text.h"
#include "uvms/common/constants.h"

namespace uvms {
namespace ctrl {
namespace {

using detail::Num;

using ::uvms::math::kPi;
constexpr int kFirstAngleAxis = 3;  // x = [p (0..2); roll, pitch, yaw (3..5)]
// Relative slack so that dt an exact multiple of max_substep (up to rounding) is not split
// into one extra sub-step.
constexpr double kSubstepSlack = 1e-9;

// Wraps an angle [rad] to (-pi, pi]. (uvms::math::WrapAngle has the same convention.)
double WrapAngle(double angle) {
  double r = std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

[[noreturn]] void ThrowConfig(const std::string& field, const std::string& what) {
  detail::ThrowField("PrescribedPerformanceConfig", field, what);
}

void WrapAngles(Vector6d* x) {
  for (int j = kFirstAngleAxis; j < 6; ++j) (*x)(j) = WrapAngle((*x)(j));
}

}  // namespace

PrescribedPerformanceEstimator::PrescribedPerformanceEstimator(PrescribedPerformanceConfig config)
    : config_(std::move(config)) {
  const auto& c = config_;
  for (int j = 0; j < 6; ++j) {
    const std::string idx = "(" + std::to_string(j) + ")";
    if (!std::isfinite(c.rho_inf(j)) || !(c.rho_inf(j) > 0.0)) {
      ThrowConfig("rho_inf" + idx, "= " + Num(c.rho_inf(j)) + " must be finite and > 0");
    }
    if (!std::isfinite(c.rho_0(j)) || !(c.rho_0(j) > c.rho_inf(j))) {
      ThrowConfig("rho_0" + idx, "= " + Num(c.rho_0(j)) + " must be finite and > rho_inf" +
                                     idx + " = " + Num(c.rho_inf(j)));
    }
    if (!std::isfinite(c.k(j)) || !(c.k(j) > 0.0)) {
      ThrowConfig("k" + idx, "= " + Num(c.k(j)) + " must be finite and > 0 (paper eq12)");
    }
  }
  if (!std::isfinite(c.lambda) || !(c.lambda > 0.0)) {
    ThrowConfig("lambda", "= " + Num(c.lambda) + " 1/s must be finite and > 0");
  }
  if (!std::isfinite(c.max_substep) || !(c.max_substep > 0.0)) {
    ThrowConfig("max_substep", "= " + Num(c.max_substep) + " s must be finite and > 0");
  }
  if (!(c.ratio_limit > 0.0 && c.ratio_limit < 1.0)) {
    ThrowConfig("ratio_limit", "= " + Num(c.ratio_limit) + " must be in (0, 1)");
  }
}

void PrescribedPerformanceEstimator::Reset(const Vector6d& x0, double t0) {
  if (!x0.allFinite() || !std::isfinite(t0)) {
    throw std::invalid_argument("PrescribedPerformanceEstimator::Reset: x0 and t0 must be finite");
  }
  xhat_ = x0;  // e(t0) = 0 < rho_0
  WrapAngles(&xhat_);
  xhat_dot_prev_.setZero();  // eq12 at e = 0
  t_ = t0;
  t0_ = t0;
  initialized_ = true;
}

Vector6d PrescribedPerformanceEstimator::Rho(double t) const {
  // performane:function: rho(t) = (rho_0 - rho_inf) exp(-lambda t) + rho_inf, t since Reset.
  const double decay = std::exp(-config_.lambda * (t - t0_));
  return (config_.rho_0 - config_.rho_inf) * decay + config_.rho_inf;
}

Vector6d PrescribedPerformanceEstimator::RhoDot(double t) const {
  const double decay = std::exp(-config_.lambda * (t - t0_));
  return -config_.lambda * (config_.rho_0 - config_.rho_inf) * decay;
}

double PrescribedPerformanceEstimator::Eq12(int axis, double e, double rho, bool* clamped) const {
  double r = e / rho;
  const bool clamp = !(std::abs(r) <= config_.ratio_limit);
  if (clamp) r = std::copysign(config_.ratio_limit, r);
  if (clamped != nullptr) *clamped = clamp;
  // eq12: xhat_dot = k ln((1 + r)/(1 - r)) = 2 k atanh(r).
  return 2.0 * config_.k(axis) * std::atanh(r);
}

double PrescribedPerformanceEstimator::Eq13(int axis, double e, double edot, double rho,
                                            double rho_dot) const {
  double r = e / rho;
  if (!(std::abs(r) <= config_.ratio_limit)) r = std::copysign(config_.ratio_limit, r);
  // eq13: xhat_ddot = 2k/(1 - r^2) (edot rho - e rho_dot)/rho^2 = 2k/(1 - r^2) (edot - r rho_dot)/rho.
  return 2.0 * config_.k(axis) / (1.0 - r * r) * (edot - r * rho_dot) / rho;
}

Vector6d PrescribedPerformanceEstimator::Error(const Vector6d& x, const Vector6d& xhat) const {
  Vector6d e = x - xhat;
  WrapAngles(&e);  // angle axes: the error is the wrapped difference
  return e;
}

Vector6d PrescribedPerformanceEstimator::Rate(const Vector6d& x, const Vector6d& xhat, double t,
                                              std::int64_t* count) const {
  const Vector6d e = Error(x, xhat);
  const Vector6d rho = Rho(t);
  Vector6d rate;
  for (int j = 0; j < 6; ++j) {
    bool clamped = false;
    rate(j) = Eq12(j, e(j), rho(j), &clamped);
    if (clamped && count != nullptr) ++*count;
  }
  return rate;
}

PrescribedPerformanceOutput PrescribedPerformanceEstimator::Outputs(const Vector6d& x,
                                                                    const Vector6d& xdot,
                                                                    const Vector6d& xhat,
                                                                    double t) const {
  PrescribedPerformanceOutput out;
  out.t = t;
  out.xhat = xhat;
  out.rho = Rho(t);
  out.rho_dot = RhoDot(t);
  out.e = Error(x, xhat);
  for (int j = 0; j < 6; ++j) {
    out.ratio(j) = out.e(j) / out.rho(j);
    bool clamped = false;
    out.xhat_dot(j) = Eq12(j, out.e(j), out.rho(j), &clamped);
    out.clamped[static_cast<std::size_t>(j)] = clamped;
    // edot from the measured velocity (the acceleration is not measured, paper after eq13).
    const double edot = xdot(j) - out.xhat_dot(j);
    out.xhat_ddot(j) = Eq13(j, out.e(j), edot, out.rho(j), out.rho_dot(j));
  }
  out.xhat_ddot_mean = out.xhat_ddot;
  return out;
}

void PrescribedPerformanceEstimator::RequireReady(const char* where) const {
  if (!initialized_) {
    throw std::logic_error(std::string("PrescribedPerformanceEstimator::") + where +
                           ": call Reset(x0, t0) first");
  }
}

PrescribedPerformanceOutput PrescribedPerformanceEstimator::Evaluate(
    const Vector6d& x_meas, const Vector6d& xdot_meas) const {
  RequireReady("Evaluate");
  if (!x_meas.allFinite() || !xdot_meas.allFinite()) {
    throw std::invalid_argument(
        "PrescribedPerformanceEstimator::Evaluate: x_meas and xdot_meas must be finite");
  }
  return Outputs(x_meas, xdot_meas, xhat_, t_);
}

PrescribedPerformanceOutput PrescribedPerformanceEstimator::Step(const Vector6d& x_meas,
                                                                 const Vector6d& xdot_meas,
                                                                 double dt) {
  RequireReady("Step");
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw std::invalid_argument("PrescribedPerformanceEstimator::Step: dt = " + Num(dt) +
                                " s must be finite and > 0");
  }
  if (!x_meas.allFinite() || !xdot_meas.allFinite()) {
    throw std::invalid_argument(
        "PrescribedPerformanceEstimator::Step: x_meas and xdot_meas must be finite");
  }
  const int n = std::max(
      1, static_cast<int>(std::ceil(dt / config_.max_substep * (1.0 - kSubstepSlack))));
  const double h = dt / n;
  // First-order hold of the measurement over the step: x(s) = x_meas + xdot_meas s.
  auto hold = [&](double s) -> Vector6d { return x_meas + xdot_meas * s; };
  Vector6d xhat = xhat_;
  std::int64_t clamps = 0;
  for (int i = 0; i < n; ++i) {
    const double s = i * h;
    const Vector6d k1 = Rate(hold(s), xhat, t_ + s, &clamps);
    if (config_.integrator == PpeIntegrator::kExplicitEuler) {
      xhat += h * k1;
    } else {
      const Vector6d k2 = Rate(hold(s + 0.5 * h), xhat + 0.5 * h * k1, t_ + s + 0.5 * h, &clamps);
      const Vector6d k3 = Rate(hold(s + 0.5 * h), xhat + 0.5 * h * k2, t_ + s + 0.5 * h, &clamps);
      const Vector6d k4 = Rate(hold(s + h), xhat + h * k3, t_ + s + h, &clamps);
      xhat += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    WrapAngles(&xhat);
    // Re-acquisition (departure, docs/CONTROL.md): eq12's exact solution never leaves the
    // funnel, but a measurement jump larger than rho (or a clamped, overshooting step) would
    // leave the discrete estimate outside it for good (the clamped rate, ~25 1/s, overshoots by
    // more than rho on every sub-step). Then the axis restarts on the measurement; the
    // clamp counter and the reported ratio >= 1 of that sample keep the event visible.
    const Vector6d e_new = Error(hold(s + h), xhat);
    const Vector6d rho_new = Rho(t_ + s + h);
    for (int j = 0; j < 6 && config_.reacquire; ++j) {
      if (std::abs(e_new(j)) >= config_.ratio_limit * rho_new(j)) {
        xhat(j) = hold(s + h)(j);
        ++reacquisitions_;
      }
    }
    WrapAngles(&xhat);
  }
  PrescribedPerformanceOutput out = Outputs(hold(dt), xdot_meas, xhat, t_ + dt);
  for (bool c : out.clamped) clamps += c ? 1 : 0;
  out.xhat_ddot_mean = (out.xhat_dot - xhat_dot_prev_) / dt;
  xhat_ = xhat;
  xhat_dot_prev_ = out.xhat_dot;
  t_ += dt;
  clamp_count_ += clamps;
  return out;
}

}  // namespace ctrl
}  // namespace uvms
