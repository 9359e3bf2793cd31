#include "uvms/plant/thrusters.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

namespace uvms::plant {
namespace {

std::string Describe(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

[[noreturn]] void Fail(int index, const std::string& what) {
  std::ostringstream out;
  out << "ThrusterBank: thruster " << index << ": " << what;
  throw std::invalid_argument(out.str());
}

void CheckConfig(const ThrusterConfig& c, int i) {
  if (!c.position_B.allFinite()) {
    Fail(i, "position_B = " + Describe(c.position_B) + " m is not finite");
  }
  const double norm = c.direction_B.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > ThrusterBank::kUnitTolerance) {
    std::ostringstream out;
    out << "direction_B = " << Describe(c.direction_B) << " has norm " << norm
        << "; expected a unit vector";
    Fail(i, out.str());
  }
  if (!std::isfinite(c.max_forward_N) || c.max_forward_N <= 0.0) {
    Fail(i, "max_forward_N = " + std::to_string(c.max_forward_N) + " N must be finite and > 0");
  }
  if (!std::isfinite(c.max_reverse_N) || c.max_reverse_N <= 0.0) {
    Fail(i, "max_reverse_N = " + std::to_string(c.max_reverse_N) +
                " N must be finite and > 0 (a magnitude)");
  }
  if (!std::isfinite(c.time_constant_s) || c.time_constant_s < 0.0) {
    Fail(i, "time_constant_s = " + std::to_string(c.time_constant_s) +
                " s must be finite and >= 0");
  }
}

}  // namespace

ThrusterBank::ThrusterBank(std::vector<ThrusterConfig> configs) : configs_(std::move(configs)) {
  if (configs_.empty()) {
    throw std::invalid_argument("ThrusterBank: no thrusters configured");
  }
  allocation_.resize(6, size());
  for (int i = 0; i < size(); ++i) {
    const ThrusterConfig& c = configs_[static_cast<std::size_t>(i)];
    CheckConfig(c, i);
    allocation_.col(i).head<3>() = c.direction_B;
    allocation_.col(i).tail<3>() = c.position_B.cross(c.direction_B);
  }
  thrust_N_ = Eigen::VectorXd::Zero(size());
}

Eigen::Matrix<double, 6, Eigen::Dynamic> ThrusterBank::AllocationMatrix() const {
  return allocation_;
}

void ThrusterBank::CheckSetpoints(const Eigen::VectorXd& setpoints_N, const char* who) const {
  if (setpoints_N.size() != size()) {
    std::ostringstream out;
    out << "ThrusterBank::" << who << ": expected " << size() << " thrust values [N], got "
        << setpoints_N.size();
    throw std::invalid_argument(out.str());
  }
  for (int i = 0; i < size(); ++i) {
    if (!std::isfinite(setpoints_N[i])) {
      std::ostringstream out;
      out << "ThrusterBank::" << who << ": value " << i << " is " << setpoints_N[i]
          << "; expected a finite thrust in N";
      throw std::invalid_argument(out.str());
    }
  }
}

Eigen::VectorXd ThrusterBank::Saturate(const Eigen::VectorXd& setpoints_N) const {
  CheckSetpoints(setpoints_N, "Saturate");
  Eigen::VectorXd u(size());
  for (int i = 0; i < size(); ++i) {
    const ThrusterConfig& c = configs_[static_cast<std::size_t>(i)];
    u[i] = std::clamp(setpoints_N[i], -c.max_reverse_N, c.max_forward_N);
  }
  return u;
}

void ThrusterBank::Step(const Eigen::VectorXd& setpoints_N, double dt_s) {
  if (!std::isfinite(dt_s) || dt_s < 0.0) {
    throw std::invalid_argument("ThrusterBank::Step: dt_s = " + std::to_string(dt_s) +
                                " s must be finite and >= 0");
  }
  CheckSetpoints(setpoints_N, "Step");
  if (dt_s != gain_dt_s_) {  // the plant steps with one h: the gains are computed once
    gain_.resize(size());
    for (int i = 0; i < size(); ++i) {
      const double tau = configs_[static_cast<std::size_t>(i)].time_constant_s;
      // Exact zero-order-hold solution of tau Tdot = u - T: gain 1 - exp(-dt/tau) = -expm1(-dt/tau).
      gain_[i] = (tau == 0.0) ? 1.0 : -std::expm1(-dt_s / tau);
    }
    gain_dt_s_ = dt_s;
  }
  for (int i = 0; i < size(); ++i) {
    const ThrusterConfig& c = configs_[static_cast<std::size_t>(i)];
    const double u = c.efficiency * std::clamp(setpoints_N[i], -c.max_reverse_N, c.max_forward_N);
    thrust_N_[i] += gain_[i] * (u - thrust_N_[i]);
  }
}

Eigen::Matrix<double, 6, 1> ThrusterBank::BodyWrench() const { return allocation_ * thrust_N_; }

void ThrusterBank::Reset(const Eigen::VectorXd& thrust_N) {
  CheckSetpoints(thrust_N, "Reset");
  for (int i = 0; i < size(); ++i) {
    const ThrusterConfig& c = configs_[static_cast<std::size_t>(i)];
    if (thrust_N[i] > c.max_forward_N || thrust_N[i] < -c.max_reverse_N) {
      std::ostringstream out;
      out << "ThrusterBank::Reset: value " << i << " = " << thrust_N[i]
          << " N is outside [" << -c.max_reverse_N << ", " << c.max_forward_N << "] N";
      throw std::invalid_argument(out.str());
    }
  }
  thrust_N_ = thrust_N;
}

std::vector<ThrusterConfig> BlueRov2HeavyThrusters(double time_constant_s) {
  // Approximate BlueROV2 Heavy geometry [m], body origin at the centre of gravity; see header.
  constexpr double kHorizontalX = 0.156;
  constexpr double kHorizontalY = 0.111;
  constexpr double kHorizontalZ = 0.085;
  constexpr double kVerticalX = 0.120;
  constexpr double kVerticalY = 0.218;
  constexpr double kVerticalZ = 0.0;
  const double c = std::sqrt(0.5);  // cos 45 deg

  struct Layout {
    double x, y, z, dx, dy, dz;
  };
  const Layout layout[] = {
      {kHorizontalX, kHorizontalY, kHorizontalZ, c, -c, 0.0},     // 0 front-starboard
      {kHorizontalX, -kHorizontalY, kHorizontalZ, c, c, 0.0},     // 1 front-port
      {-kHorizontalX, kHorizontalY, kHorizontalZ, -c, -c, 0.0},   // 2 rear-starboard
      {-kHorizontalX, -kHorizontalY, kHorizontalZ, -c, c, 0.0},   // 3 rear-port
      {kVerticalX, kVerticalY, kVerticalZ, 0.0, 0.0, 1.0},        // 4 front-starboard vertical
      {kVerticalX, -kVerticalY, kVerticalZ, 0.0, 0.0, 1.0},       // 5 front-port vertical
      {-kVerticalX, kVerticalY, kVerticalZ, 0.0, 0.0, 1.0},       // 6 rear-starboard vertical
      {-kVerticalX, -kVerticalY, kVerticalZ, 0.0, 0.0, 1.0},      // 7 rear-port vertical
  };
  std::vector<ThrusterConfig> configs;
  for (const Layout& l : layout) {
    ThrusterConfig t;
    t.position_B = Eigen::Vector3d(l.x, l.y, l.z);
    t.direction_B = Eigen::Vector3d(l.dx, l.dy, l.dz).normalized();
    t.time_constant_s = time_constant_s;
    configs.push_back(t);
  }
  return configs;
}

}  // namespace uvms::plant
