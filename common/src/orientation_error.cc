#include "uvms/common/orientation_error.h"

#include <Eigen/Geometry>

namespace uvms {
namespace math {

Eigen::Vector3d OrientationErrorOuterProduct(const Eigen::Matrix3d& R_WB,
                                             const Eigen::Matrix3d& R_WBd) {
  // eq. (err_4): eps = 1/2 (n x n_d + o x o_d + a x a_d)
  Eigen::Vector3d eps = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    eps += Eigen::Vector3d(R_WB.col(i)).cross(Eigen::Vector3d(R_WBd.col(i)));
  }
  return 0.5 * eps;
}

Vector6d PoseErrorCurrentMinusDesired(const Eigen::Vector3d& p_WB, const Eigen::Matrix3d& R_WB,
                                      const Eigen::Vector3d& p_WBd,
                                      const Eigen::Matrix3d& R_WBd) {
  Vector6d e;
  e.head<3>() = p_WB - p_WBd;
  e.tail<3>() = -OrientationErrorOuterProduct(R_WB, R_WBd);
  return e;
}

}  // namespace math
}  // namespace uvms
