#include "uvms/common/euler_jacobian.h"

#include <cmath>

#include "uvms/common/rotation.h"

namespace uvms {
namespace math {

Eigen::Matrix3d EulerRateJacobianBody(const Eigen::Vector3d& rpy) {
  ThrowIfNearGimbalLock(rpy(1), "EulerRateJacobianBody");
  const double cf = std::cos(rpy(0)), sf = std::sin(rpy(0));
  const double ct = std::cos(rpy(1)), tt = std::tan(rpy(1));
  // Paper eq. (object_Euler-vel) with the (2,3) entry corrected from -sin(theta) to
  // -sin(phi) (Fossen's T(Theta)).
  Eigen::Matrix3d T;
  T << 1.0, sf * tt, cf * tt,
       0.0, cf, -sf,
       0.0, sf / ct, cf / ct;
  return T;
}

Eigen::Matrix3d EulerRateJacobianBodyInverse(const Eigen::Vector3d& rpy) {
  const double cf = std::cos(rpy(0)), sf = std::sin(rpy(0));
  const double ct = std::cos(rpy(1)), st = std::sin(rpy(1));
  Eigen::Matrix3d Tinv;
  Tinv << 1.0, 0.0, -st,
          0.0, cf, ct * sf,
          0.0, -sf, ct * cf;
  return Tinv;
}

Eigen::Matrix3d EulerRateJacobianWorld(const Eigen::Vector3d& rpy) {
  ThrowIfNearGimbalLock(rpy(1), "EulerRateJacobianWorld");
  const double ct = std::cos(rpy(1)), tt = std::tan(rpy(1));
  const double cp = std::cos(rpy(2)), sp = std::sin(rpy(2));
  Eigen::Matrix3d Tw;
  Tw << cp / ct, sp / ct, 0.0,
        -sp, cp, 0.0,
        cp * tt, sp * tt, 1.0;
  return Tw;
}

Eigen::Matrix3d EulerRateJacobianWorldInverse(const Eigen::Vector3d& rpy) {
  const double ct = std::cos(rpy(1)), st = std::sin(rpy(1));
  const double cp = std::cos(rpy(2)), sp = std::sin(rpy(2));
  Eigen::Matrix3d E;
  E << cp * ct, -sp, 0.0,
       sp * ct, cp, 0.0,
       -st, 0.0, 1.0;
  return E;
}

Matrix6d ObjectRepresentationJacobian(const Eigen::Vector3d& rpy) {
  ThrowIfNearGimbalLock(rpy(1), "ObjectRepresentationJacobian");
  Matrix6d J = Matrix6d::Identity();
  J.bottomRightCorner<3, 3>() = EulerRateJacobianWorld(rpy);
  return J;
}

Matrix6d ObjectRepresentationJacobianInverse(const Eigen::Vector3d& rpy) {
  Matrix6d J = Matrix6d::Identity();
  J.bottomRightCorner<3, 3>() = EulerRateJacobianWorldInverse(rpy);
  return J;
}

Matrix6d ObjectRepresentationJacobianDot(const Eigen::Vector3d& rpy,
                                         const Eigen::Vector3d& rpy_dot) {
  ThrowIfNearGimbalLock(rpy(1), "ObjectRepresentationJacobianDot");
  const double ct = std::cos(rpy(1)), tt = std::tan(rpy(1));
  const double cp = std::cos(rpy(2)), sp = std::sin(rpy(2));
  const double thd = rpy_dot(1), psd = rpy_dot(2);
  // d/dtheta tan(theta) = 1/c^2 and d/dtheta (1/cos(theta)) = tan(theta)/cos(theta).
  const double sec2 = 1.0 / (ct * ct);
  Matrix6d Jd = Matrix6d::Zero();
  Jd.bottomRightCorner<3, 3>() <<
      -sp / ct * psd + cp * tt / ct * thd, cp / ct * psd + sp * tt / ct * thd, 0.0,
      -cp * psd, -sp * psd, 0.0,
      -sp * tt * psd + cp * sec2 * thd, cp * tt * psd + sp * sec2 * thd, 0.0;
  return Jd;
}

Matrix6d ObjectRepresentationJacobianInverseDot(const Eigen::Vector3d& rpy,
                                                const Eigen::Vector3d& rpy_dot) {
  const double ct = std::cos(rpy(1)), st = std::sin(rpy(1));
  const double cp = std::cos(rpy(2)), sp = std::sin(rpy(2));
  const double thd = rpy_dot(1), psd = rpy_dot(2);
  Matrix6d Jd = Matrix6d::Zero();
  Jd.bottomRightCorner<3, 3>() <<
      -sp * ct * psd - cp * st * thd, -cp * psd, 0.0,
      cp * ct * psd - sp * st * thd, -sp * psd, 0.0,
      -ct * thd, 0.0, 0.0;
  return Jd;
}

}  // namespace math
}  // namespace uvms
