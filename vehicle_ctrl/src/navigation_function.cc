#include "uvms/ctrl/navigation_function.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

// Fewest RK4 sub-steps per LeaderTrajectory::Step: a sub-step is at most dt/10.
constexpr int kMinLeaderSubsteps = 10;
// Relative slack so that a dt that is a multiple of max_substep (up to rounding) is not split
// into one extra sub-step.
constexpr double kSubstepSlack = 1e-9;
using ::uvms::math::kPi;

// Wraps an angle [rad] to (-pi, pi]. (uvms::math::WrapAngle has the same convention.)
double Wrap(double angle) {
  double r = std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

Eigen::Vector3d Wrap(const Eigen::Vector3d& a) {
  return Eigen::Vector3d(Wrap(a.x()), Wrap(a.y()), Wrap(a.z()));
}

std::string Str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

[[noreturn]] void ThrowConfig(const std::string& field, const std::string& what) {
  detail::ThrowField("NavigationFunctionConfig", field, what);
}

void RequireFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) ThrowConfig(field, "is not finite (" + Num(value) + ")");
}

void RequireFinite(const std::string& field, const Eigen::Vector3d& value) {
  if (!value.allFinite()) ThrowConfig(field, "is not finite " + Str(value));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// NavigationFunction
// ---------------------------------------------------------------------------------------

NavigationFunction::NavigationFunction(NavigationFunctionConfig config)
    : config_(std::move(config)) {
  const auto& c = config_;
  RequireFinite("p_W_goal", c.p_W_goal);
  RequireFinite("p_W_workspace_center", c.p_W_workspace_center);
  RequireFinite("workspace_radius", c.workspace_radius);
  RequireFinite("team_radius", c.team_radius);
  RequireFinite("k", c.k);
  RequireFinite("k_nf", c.k_nf);
  RequireFinite("v_max", c.v_max);
  if (c.team_radius < 0.0) {
    ThrowConfig("team_radius", "= " + Num(c.team_radius) + " m must be >= 0");
  }
  if (c.workspace_radius <= c.team_radius) {
    ThrowConfig("workspace_radius", "= " + Num(c.workspace_radius) +
                                        " m must exceed team_radius = " + Num(c.team_radius) +
                                        " m (the shrunk workspace would be empty)");
  }
  if (c.k <= 1.0) ThrowConfig("k", "= " + Num(c.k) + " must be > 1 (paper eq8)");
  if (c.k_nf <= 0.0) ThrowConfig("k_nf", "= " + Num(c.k_nf) + " 1/s must be > 0 (paper eq9)");
  if (c.v_max <= 0.0) ThrowConfig("v_max", "= " + Num(c.v_max) + " m/s must be > 0");

  const double r_free = c.workspace_radius - c.team_radius;  // shrunk workspace radius [m]
  for (std::size_t m = 0; m < c.obstacles.size(); ++m) {
    const std::string name = "obstacles[" + std::to_string(m) + "]";
    const SphereObstacle& o = c.obstacles[m];
    RequireFinite(name + ".p_W_center", o.p_W_center);
    RequireFinite(name + ".radius", o.radius);
    if (o.radius <= 0.0) ThrowConfig(name + ".radius", "= " + Num(o.radius) + " m must be > 0");
    const double grown = o.radius + c.team_radius;
    const double to_center = (o.p_W_center - c.p_W_workspace_center).norm();
    if (to_center + grown >= r_free) {
      ThrowConfig(name, "grown by team_radius (centre " + Str(o.p_W_center) + ", radius " +
                            Num(grown) + " m) is not strictly inside the workspace shrunk by "
                            "team_radius (radius " + Num(r_free) + " m)");
    }
    for (std::size_t n = 0; n < m; ++n) {
      const SphereObstacle& q = c.obstacles[n];
      const double gap = (o.p_W_center - q.p_W_center).norm() - grown - q.radius - c.team_radius;
      if (gap <= 0.0) {
        ThrowConfig(name, "grown by team_radius intersects obstacles[" + std::to_string(n) +
                              "] grown by team_radius (overlap " + Num(-gap) +
                              " m): the team cannot pass between them (sphere world)");
      }
    }
    const double goal_gap = (c.p_W_goal - o.p_W_center).norm() - grown;
    if (goal_gap <= 0.0) {
      ThrowConfig("p_W_goal", Str(c.p_W_goal) + " is inside " + name +
                                  " grown by team_radius (penetration " + Num(-goal_gap) +
                                  " m)");
    }
  }
  const double goal_out = (c.p_W_goal - c.p_W_workspace_center).norm() - r_free;
  if (goal_out >= 0.0) {
    ThrowConfig("p_W_goal", Str(c.p_W_goal) +
                                " is outside the workspace shrunk by team_radius (by " +
                                Num(goal_out) + " m)");
  }
}

double NavigationFunction::Gamma(const Eigen::Vector3d& x) const {
  return (x - config_.p_W_goal).squaredNorm();
}

Eigen::VectorXd NavigationFunction::CheckedBetas(const Eigen::Vector3d& x) const {
  const auto& c = config_;
  if (!x.allFinite()) {
    throw std::domain_error("NavigationFunction: query point " + Str(x) + " is not finite");
  }
  const std::size_t count = c.obstacles.size() + 1;
  Eigen::VectorXd betas(static_cast<Eigen::Index>(count));
  const double r_free = c.workspace_radius - c.team_radius;
  // beta_0 = (r_W - R)^2 - |x - c_W|^2: the workspace ball shrunk by R.
  betas(0) = r_free * r_free - (x - c.p_W_workspace_center).squaredNorm();
  if (!(betas(0) > 0.0)) {
    throw std::domain_error(
        "NavigationFunction: point " + Str(x) + " m is outside the workspace (centre " +
        Str(c.p_W_workspace_center) + ", radius " + Num(c.workspace_radius) +
        " m) shrunk by team_radius " + Num(c.team_radius) + " m: penetration " +
        Num((x - c.p_W_workspace_center).norm() - r_free) + " m (beta_0 = " + Num(betas(0)) +
        ")");
  }
  for (std::size_t m = 0; m < c.obstacles.size(); ++m) {
    const SphereObstacle& o = c.obstacles[m];
    const double grown = o.radius + c.team_radius;
    const Eigen::Index i = static_cast<Eigen::Index>(m + 1);
    // beta_m = |x - p_m|^2 - (r_m + R)^2: obstacle m grown by R.
    betas(i) = (x - o.p_W_center).squaredNorm() - grown * grown;
    if (!(betas(i) > 0.0)) {
      throw std::domain_error("NavigationFunction: point " + Str(x) + " m is inside obstacles[" +
                              std::to_string(m) + "] (centre " + Str(o.p_W_center) +
                              ", radius " + Num(o.radius) + " m) grown by team_radius " +
                              Num(c.team_radius) + " m: penetration " +
                              Num(grown - (x - o.p_W_center).norm()) + " m (beta_" +
                              std::to_string(m + 1) + " = " + Num(betas(i)) + ")");
    }
  }
  return betas;
}

Eigen::Matrix3Xd NavigationFunction::BetaGradients(const Eigen::Vector3d& x) const {
  const auto& c = config_;
  Eigen::Matrix3Xd grads(3, static_cast<Eigen::Index>(c.obstacles.size() + 1));
  grads.col(0) = -2.0 * (x - c.p_W_workspace_center);  // grad beta_0
  for (std::size_t m = 0; m < c.obstacles.size(); ++m) {
    grads.col(static_cast<Eigen::Index>(m + 1)) = 2.0 * (x - c.obstacles[m].p_W_center);
  }
  return grads;
}

double NavigationFunction::Beta(const Eigen::Vector3d& x) const {
  return CheckedBetas(x).prod();
}

double NavigationFunction::Clearance(const Eigen::Vector3d& x) const {
  const auto& c = config_;
  double clearance =
      (c.workspace_radius - c.team_radius) - (x - c.p_W_workspace_center).norm();
  for (const SphereObstacle& o : c.obstacles) {
    clearance = std::min(clearance, (x - o.p_W_center).norm() - (o.radius + c.team_radius));
  }
  return clearance;
}

double NavigationFunction::LogPhi(const Eigen::Vector3d& x) const {
  const double beta = Beta(x);
  const double gamma = Gamma(x);
  if (gamma == 0.0) return -std::numeric_limits<double>::infinity();  // phi(x_d) = 0
  const double k = config_.k;
  // eq8 in logarithms, so that neither gamma^k nor the sum can overflow and phi <= 1 exactly:
  //   ln phi = ln gamma - ln(gamma^k + beta)/k, with a = k ln gamma, b = ln beta.
  const double log_gamma = std::log(gamma);
  const double a = k * log_gamma;
  const double b = std::log(beta);
  if (a >= b) {
    // phi = (1 + beta/gamma^k)^(-1/k): the exponent is <= 0 by construction.
    return -std::log1p(std::exp(b - a)) / k;
  }
  return log_gamma - (b + std::log1p(std::exp(a - b))) / k;
}

double NavigationFunction::Phi(const Eigen::Vector3d& x) const {
  // eq8: phi = gamma / (gamma^k + beta)^(1/k), evaluated as exp(ln phi).
  return std::exp(LogPhi(x));
}

double NavigationFunction::PhiComplement(const Eigen::Vector3d& x) const {
  return -std::expm1(LogPhi(x));  // 1 - phi without cancellation
}

Eigen::Vector3d NavigationFunction::GradPhi(const Eigen::Vector3d& x) const {
  const Eigen::VectorXd betas = CheckedBetas(x);
  const Eigen::Matrix3Xd grads = BetaGradients(x);
  const double k = config_.k;
  const double gamma = Gamma(x);
  const double beta = betas.prod();
  // grad beta = sum_i grad(beta_i) prod_{j != i} beta_j (product rule, no division).
  Eigen::Vector3d grad_beta = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < betas.size(); ++i) {
    double others = 1.0;
    for (Eigen::Index j = 0; j < betas.size(); ++j) {
      if (j != i) others *= betas(j);
    }
    grad_beta += others * grads.col(i);
  }
  const Eigen::Vector3d grad_gamma = 2.0 * (x - config_.p_W_goal);
  // Gradient of eq8 by the quotient rule, with D = gamma^k + beta:
  //   grad phi = grad gamma D^(-1/k) - (gamma/k) D^(-1/k-1) (k gamma^(k-1) grad gamma + grad beta)
  //            = D^(-1/k-1) (beta grad gamma - (gamma/k) grad beta)   (D - gamma^k = beta).
  const double d_pow = std::pow(std::pow(gamma, k) + beta, -1.0 / k - 1.0);
  return d_pow * (beta * grad_gamma - (gamma / k) * grad_beta);
}

Eigen::Vector3d NavigationFunction::DirectionFrom(const Eigen::Vector3d& x,
                                                  const Eigen::VectorXd& betas,
                                                  const Eigen::Matrix3Xd& grads) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // sum_i grad(beta_i)/beta_i = grad beta/beta
  for (Eigen::Index i = 0; i < betas.size(); ++i) sum += grads.col(i) / betas(i);
  return (x - config_.p_W_goal) - (Gamma(x) / (2.0 * config_.k)) * sum;
}

// Why Direction() may replace grad phi (docs/CONTROL.md departure 6). With D = gamma^k + beta, the
// gradient of eq8 is (see GradPhi)
//   grad phi = D^(-1/k-1) (beta grad gamma - (gamma/k) grad beta).
// In free space every beta_i > 0, so beta > 0 and grad beta / beta = sum_i grad beta_i/beta_i
// (logarithmic derivative of the product). With grad gamma = 2 (x - x_d):
//   grad phi = 2 beta D^(-1/k-1) [ (x - x_d) - (gamma/(2k)) sum_i grad beta_i / beta_i ]
//            = c(x) d(x),      c(x) = 2 beta (gamma^k + beta)^(-(k+1)/k) > 0.
// So d(x) is grad phi times the strictly positive scalar 1/c(x): the flows x' = -K_NF grad phi
// and x' = -K_NF d(x) have the same integral curves (a positive time reparametrisation), the
// same equilibria, and phi still decreases along x' = -K_NF d (dphi/dt = -K_NF c |d|^2 <= 0).
// What changes is the speed: for k = 12, c(x) ~ 2 beta gamma^(-k-1) (4e-26 1/m^2 at 16 m in the
// tests' world), so the raw field is numerically zero there, while |d| >= ~|x - x_d|. Near the goal beta(x_d) > 0 and
// d(x) = (x - x_d) + O(|x - x_d|^2), i.e. v = -K_NF d is locally the linear law -K_NF (x - x_d).
// Scaling d (saturation below) is again a positive factor and keeps the integral curves.
Eigen::Vector3d NavigationFunction::Direction(const Eigen::Vector3d& x) const {
  const Eigen::VectorXd betas = CheckedBetas(x);
  return DirectionFrom(x, betas, BetaGradients(x));
}

double NavigationFunction::DirectionFactor(const Eigen::Vector3d& x) const {
  const double beta = Beta(x);
  const double k = config_.k;
  return 2.0 * beta * std::pow(std::pow(Gamma(x), k) + beta, -1.0 - 1.0 / k);
}

Eigen::Vector3d NavigationFunction::DesiredVelocity(const Eigen::Vector3d& x) const {
  // eq9 (position part, Direction() for grad phi): v = -K_NF d(x), saturated to |v| <= v_max.
  const Eigen::Vector3d v = -config_.k_nf * Direction(x);
  const double speed = v.norm();
  if (speed > config_.v_max) return v * (config_.v_max / speed);
  return v;
}

Eigen::Matrix3d NavigationFunction::DesiredVelocityJacobian(const Eigen::Vector3d& x) const {
  const Eigen::VectorXd betas = CheckedBetas(x);
  const Eigen::Matrix3Xd grads = BetaGradients(x);
  const double k = config_.k;
  const double gamma = Gamma(x);
  const Eigen::Vector3d grad_gamma = 2.0 * (x - config_.p_W_goal);
  // S = sum_i g_i/beta_i, dS/dx = sum_i (H_i/beta_i - g_i g_i^T/beta_i^2), with the
  // Hessians H_0 = -2 I (workspace) and H_m = +2 I (obstacles).
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ds = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < betas.size(); ++i) {
    const double hessian_scale = (i == 0) ? -2.0 : 2.0;
    s += grads.col(i) / betas(i);
    ds += (hessian_scale / betas(i)) * Eigen::Matrix3d::Identity() -
          grads.col(i) * grads.col(i).transpose() / (betas(i) * betas(i));
  }
  // d = (x - x_d) - gamma S/(2k)  =>  dd/dx = I - (S grad_gamma^T + gamma dS/dx)/(2k).
  const Eigen::Vector3d d = (x - config_.p_W_goal) - (gamma / (2.0 * k)) * s;
  const Eigen::Matrix3d dd =
      Eigen::Matrix3d::Identity() - (s * grad_gamma.transpose() + gamma * ds) / (2.0 * k);
  const double norm_d = d.norm();
  if (config_.k_nf * norm_d <= config_.v_max) return -config_.k_nf * dd;
  // Saturated: v = -v_max d/|d|  =>  dv/dx = -(v_max/|d|) (I - u u^T) dd/dx, u = d/|d|.
  const Eigen::Vector3d u = d / norm_d;
  return -(config_.v_max / norm_d) * (Eigen::Matrix3d::Identity() - u * u.transpose()) * dd;
}

Eigen::Vector3d NavigationFunction::DesiredAcceleration(const Eigen::Vector3d& x) const {
  return DesiredVelocityJacobian(x) * DesiredVelocity(x);
}

// ---------------------------------------------------------------------------------------
// LeaderTrajectory
// ---------------------------------------------------------------------------------------

LeaderTrajectory::LeaderTrajectory(NavigationFunction navigation, LeaderTrajectoryConfig config,
                                   const Vector6d& pose0, double t0)
    : navigation_(std::move(navigation)), config_(std::move(config)) {
  if (!config_.rpy_goal.allFinite()) {
    throw std::invalid_argument("LeaderTrajectoryConfig.rpy_goal is not finite " +
                                Str(config_.rpy_goal));
  }
  if (!(std::isfinite(config_.max_angular_rate) && config_.max_angular_rate > 0.0)) {
    throw std::invalid_argument("LeaderTrajectoryConfig.max_angular_rate = " +
                                Num(config_.max_angular_rate) + " rad/s must be finite and > 0");
  }
  if (!(std::isfinite(config_.max_substep) && config_.max_substep > 0.0)) {
    throw std::invalid_argument("LeaderTrajectoryConfig.max_substep = " +
                                Num(config_.max_substep) + " s must be finite and > 0");
  }
  if (!(std::isfinite(config_.ramp_time) && config_.ramp_time >= 0.0)) {
    throw std::invalid_argument("LeaderTrajectoryConfig.ramp_time = " + Num(config_.ramp_time) +
                                " s must be finite and >= 0");
  }
  Reset(pose0, t0);
}

void LeaderTrajectory::Reset(const Vector6d& pose0, double t0) {
  if (!pose0.allFinite() || !std::isfinite(t0)) {
    throw std::invalid_argument("LeaderTrajectory::Reset: pose0 and t0 must be finite");
  }
  const Eigen::Vector3d p0 = pose0.head<3>();
  navigation_.Beta(p0);  // throws std::domain_error if the start is not in free space
  p_ = p0;
  rpy_ = Wrap(Eigen::Vector3d(pose0.tail<3>()));
  t_ = t0;
  t_start_ = t0;
}

double LeaderTrajectory::Ramp(double t, double* rate) const {
  const double T = config_.ramp_time;
  const double tau = T > 0.0 ? (t - t_start_) / T : 1.0;
  if (tau >= 1.0) {
    if (rate != nullptr) *rate = 0.0;
    return 1.0;
  }
  const double a = 0.5 * kPi * std::max(0.0, tau);
  if (rate != nullptr) *rate = tau > 0.0 ? (0.5 * kPi / T) * std::sin(2.0 * a) : 0.0;
  return std::sin(a) * std::sin(a);
}

Eigen::Vector3d LeaderTrajectory::AngularRate(const Eigen::Vector3d& rpy,
                                              bool* saturated) const {
  // Orientation law (departure, see header): rpy_dot = K_NF wrap(rpy_goal - rpy), |.| bounded.
  const Eigen::Vector3d w = navigation_.config().k_nf * Wrap(Eigen::Vector3d(config_.rpy_goal - rpy));
  const double rate = w.norm();
  const bool sat = rate > config_.max_angular_rate;
  if (saturated != nullptr) *saturated = sat;
  return sat ? Eigen::Vector3d(w * (config_.max_angular_rate / rate)) : w;
}

LeaderTrajectorySample LeaderTrajectory::Step(double dt) { return Step(dt, 1.0); }

LeaderTrajectorySample LeaderTrajectory::Step(double dt, double speed_scale) {
  if (!(std::isfinite(speed_scale) && speed_scale >= 0.0 && speed_scale <= 1.0)) {
    throw std::invalid_argument("LeaderTrajectory::Step: speed_scale = " + Num(speed_scale) +
                                " must be in [0, 1]");
  }
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw std::invalid_argument("LeaderTrajectory::Step: dt = " + Num(dt) +
                                " s must be finite and > 0");
  }
  const int n = std::max(kMinLeaderSubsteps,
                         static_cast<int>(std::ceil(dt / config_.max_substep * (1.0 - kSubstepSlack))));
  const double h = dt / n;
  Eigen::Vector3d p = p_;
  Eigen::Vector3d rpy = rpy_;
  for (int i = 0; i < n; ++i) {
    // Classic RK4 on x' = s(t) v(x) (position) and rpy' = s(t) w(rpy) (orientation).
    const double t = t_ + i * h;
    const double s0 = speed_scale * Ramp(t, nullptr), sm = speed_scale * Ramp(t + 0.5 * h, nullptr),
                 s1 = speed_scale * Ramp(t + h, nullptr);
    const Eigen::Vector3d k1 = s0 * navigation_.DesiredVelocity(p);
    const Eigen::Vector3d k2 = sm * navigation_.DesiredVelocity(p + 0.5 * h * k1);
    const Eigen::Vector3d k3 = sm * navigation_.DesiredVelocity(p + 0.5 * h * k2);
    const Eigen::Vector3d k4 = s1 * navigation_.DesiredVelocity(p + h * k3);
    p += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const Eigen::Vector3d w1 = s0 * AngularRate(rpy, nullptr);
    const Eigen::Vector3d w2 = sm * AngularRate(rpy + 0.5 * h * w1, nullptr);
    const Eigen::Vector3d w3 = sm * AngularRate(rpy + 0.5 * h * w2, nullptr);
    const Eigen::Vector3d w4 = s1 * AngularRate(rpy + h * w3, nullptr);
    rpy = Wrap(Eigen::Vector3d(rpy + (h / 6.0) * (w1 + 2.0 * w2 + 2.0 * w3 + w4)));
  }
  navigation_.Beta(p);  // the committed point must be free (throws otherwise)
  p_ = p;
  rpy_ = rpy;
  t_ += dt;
  return Current();
}

LeaderTrajectorySample LeaderTrajectory::Current() const {
  LeaderTrajectorySample s;
  s.t = t_;
  s.pose << p_, rpy_;
  const Eigen::Vector3d v = navigation_.DesiredVelocity(p_);
  const Eigen::Vector3d unsaturated = -navigation_.config().k_nf * navigation_.Direction(p_);
  s.position_saturated = unsaturated.norm() > navigation_.config().v_max;
  bool sat = false;
  const Eigen::Vector3d w = AngularRate(rpy_, &sat);
  s.orientation_saturated = sat;
  s.velocity << v, w;
  // Position: analytic d/dt v(x(t)) = (dv/dx) v along the flow.
  // Orientation: unsaturated, d/dt [K_NF wrap(g - rpy)] = -K_NF rpy_dot; saturated,
  // rpy_dot = W u with u = e/|e| and du/dt = (I - u u^T) (-rpy_dot)/|e| = 0 since rpy_dot || u.
  const Eigen::Vector3d angular_acc =
      sat ? Eigen::Vector3d::Zero() : Eigen::Vector3d(-navigation_.config().k_nf * w);
  // With the ramp: x' = r v(x) => x'' = r^2 (dv/dx) v + rdot v (and likewise for rpy).
  double rdot = 0.0;
  const double r = Ramp(t_, &rdot);
  s.velocity *= r;
  s.acceleration << r * r * navigation_.DesiredAcceleration(p_) + rdot * v,
      r * r * angular_acc + rdot * w;
  s.phi = navigation_.Phi(p_);
  s.clearance = navigation_.Clearance(p_);
  return s;
}

}  // namespace ctrl
}  // namespace uvms
