#include "uvms/common/placement.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uvms/common/rotation.h"

namespace uvms::math {

GraspPlacement PlaceOnGrasp(const ArmParams& arm, const ArmVector& q_m,
                            const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_OG_O,
                            double yaw_W) {
  if (!q_m.allFinite() || !p_OG_O.allFinite() || !std::isfinite(yaw_W) ||
      !X_WO.matrix().allFinite()) {
    throw std::invalid_argument("PlaceOnGrasp: non-finite input (joints, grasp point, heading or "
                                "object pose)");
  }
  if (q_m.size() != arm.num_joints()) {
    throw std::invalid_argument("PlaceOnGrasp: " + std::to_string(q_m.size()) +
                                " joint angles, expected " + std::to_string(arm.num_joints()) +
                                " (the arm's DH rows)");
  }
  const int m = arm.num_joints();
  UvmsVector q_body = UvmsVector::Zero(6 + m);
  q_body.tail(m) = q_m;
  const Eigen::Isometry3d X_BE = ForwardKinematics(arm, q_body);  // vehicle at the origin
  const Eigen::Matrix3d R_WB = RotationFromRpy(Eigen::Vector3d(0.0, 0.0, yaw_W));
  const Eigen::Vector3d p_WG = X_WO * p_OG_O;
  GraspPlacement out;
  out.q = UvmsVector::Zero(6 + m);
  out.q.head<3>() = p_WG - R_WB * X_BE.translation();
  out.q.segment<3>(3) = Eigen::Vector3d(0.0, 0.0, WrapAngle(yaw_W));
  out.q.tail(m) = q_m;
  out.X_WE = ForwardKinematics(arm, out.q);
  out.X_OE = X_WO.inverse() * out.X_WE;
  return out;
}

double DefaultGraspHeading(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_OG_O) {
  const Eigen::Vector3d d = X_WO.translation() - X_WO * p_OG_O;
  if (std::hypot(d.x(), d.y()) < 1e-9) {
    const Eigen::Matrix3d& R = X_WO.linear();
    return std::atan2(R(1, 0), R(0, 0));
  }
  return std::atan2(d.y(), d.x());
}

}  // namespace uvms::math
