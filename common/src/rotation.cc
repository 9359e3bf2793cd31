#include "uvms/common/rotation.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include "uvms/common/constants.h"

namespace uvms {
namespace math {

namespace {
constexpr double kRadToDeg = 180.0 / kPi;
}  // namespace

void ThrowIfNearGimbalLock(double pitch, std::string_view caller) {
  if (std::abs(std::cos(pitch)) >= kGimbalLockCos) return;
  std::ostringstream msg;
  msg << std::fixed << std::setprecision(3) << caller << ": pitch theta = " << pitch * kRadToDeg
      << " deg is within " << kGimbalLockMarginDeg
      << " deg of +-90 deg, where roll-pitch-yaw (ZYX) Euler angles are singular "
         "(roll and yaw are not separable and Euler rates are unbounded). Represent this "
         "attitude by a rotation matrix or quaternion, or keep |pitch| below "
      << 90.0 - kGimbalLockMarginDeg << " deg.";
  throw std::domain_error(msg.str());
}


Eigen::Vector3d Unskew(const Eigen::Matrix3d& S) {
  return 0.5 * Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  // Paper eq. (rotation), written out entry by entry.
  const double cf = std::cos(rpy(0)), sf = std::sin(rpy(0));
  const double ct = std::cos(rpy(1)), st = std::sin(rpy(1));
  const double cp = std::cos(rpy(2)), sp = std::sin(rpy(2));
  Eigen::Matrix3d R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
       sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
       -st, ct * sf, ct * cf;
  return R;
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  // cos(theta) >= 0 from the first column; theta in [-pi/2, pi/2].
  const double cos_theta = std::hypot(R(0, 0), R(1, 0));
  const double theta = std::atan2(-R(2, 0), cos_theta);
  ThrowIfNearGimbalLock(theta, "RpyFromRotation");
  const double phi = std::atan2(R(2, 1), R(2, 2));
  const double psi = std::atan2(R(1, 0), R(0, 0));
  // atan2 returns [-pi, pi]; bring -pi to pi for the documented (-pi, pi].
  return Eigen::Vector3d(WrapAngle(phi), theta, WrapAngle(psi));
}

Eigen::Quaterniond QuaternionFromRpy(const Eigen::Vector3d& rpy) {
  return Eigen::AngleAxisd(rpy(2), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(rpy(1), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy(0), Eigen::Vector3d::UnitX());
}

Eigen::Vector3d RpyFromQuaternion(const Eigen::Quaterniond& q) {
  return RpyFromRotation(q.normalized().toRotationMatrix());
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  // A = sin(angle)/angle, B = (1 - cos(angle))/angle^2 = 2 (sin(angle/2)/angle)^2, the latter
  // form free of cancellation; both tend to (1, 1/2) as angle -> 0.
  double A = 1.0;
  double B = 0.5;
  if (angle > 1e-12) {
    A = std::sin(angle) / angle;
    const double s = std::sin(0.5 * angle) / angle;
    B = 2.0 * s * s;
  }
  const Eigen::Matrix3d S = Skew(w);
  return Eigen::Matrix3d::Identity() + A * S + B * S * S;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // angle in [0, pi]
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();  // sin(angle/2)
  if (n < 1e-12) return 2.0 * v / q.w();  // angle = 2 n / w + O(n^3)
  return (2.0 * std::atan2(n, q.w()) / n) * v;
}

double WrapAngle(double angle) {
  if (!std::isfinite(angle)) {
    throw std::domain_error("WrapAngle: angle is " + std::to_string(angle) +
                            " (not finite); a NaN or infinite angle upstream must be fixed "
                            "at its source.");
  }
  double a = std::remainder(angle, 2.0 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

Eigen::Vector3d WrapRpy(const Eigen::Vector3d& rpy) {
  return Eigen::Vector3d(WrapAngle(rpy(0)), WrapAngle(rpy(1)), WrapAngle(rpy(2)));
}

}  // namespace math
}  // namespace uvms
