#include "uvms/common/grasp.h"

#include <stdexcept>

#include <Eigen/Geometry>

#include "uvms/common/rotation.h"

namespace uvms {
namespace math {

Matrix6d GraspJacobian(const Eigen::Vector3d& p_OE_W) {
  Matrix6d J = Matrix6d::Identity();
  J.topRightCorner<3, 3>() = -Skew(p_OE_W);
  return J;
}

Matrix6d GraspJacobianDot(const Eigen::Vector3d& p_OE_W, const Eigen::Vector3d& w_WO_W) {
  Matrix6d Jd = Matrix6d::Zero();
  Jd.topRightCorner<3, 3>() = -Skew(w_WO_W.cross(p_OE_W));
  return Jd;
}

Matrix6d GraspJacobianInverse(const Eigen::Vector3d& p_OE_W) {
  Matrix6d Ji = Matrix6d::Identity();
  Ji.topRightCorner<3, 3>() = Skew(p_OE_W);
  return Ji;
}

Matrix6d GraspJacobianInverseTranspose(const Eigen::Vector3d& p_OE_W) {
  Matrix6d Jit = Matrix6d::Identity();
  Jit.bottomLeftCorner<3, 3>() = -Skew(p_OE_W);  // S^T = -S
  return Jit;
}

Eigen::MatrixXd GraspMatrix(const std::vector<Eigen::Vector3d>& p_OEi_W) {
  if (p_OEi_W.empty()) {
    throw std::invalid_argument(
        "GraspMatrix: no grasp points given; pass one position p_OEi_W per UVMS (leader "
        "first, then followers) of the grasp point relative to the object CoM, in W.");
  }
  const Eigen::Index n = static_cast<Eigen::Index>(p_OEi_W.size());
  Eigen::MatrixXd G(6 * n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    G.middleRows<6>(6 * i) = GraspJacobian(p_OEi_W[static_cast<std::size_t>(i)]);
  }
  return G;
}

}  // namespace math
}  // namespace uvms
