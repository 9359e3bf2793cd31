#pragma once
/// Where a UVMS sits when its end effector holds a grasp point: the start configuration of the
/// plant, and the fixed grasp geometry X_EO that every controller derives from the same config.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/common/eigen_types.h"
#include "uvms/common/uvms_kinematics.h"

namespace uvms::math {

/// A level vehicle (roll = pitch = 0) with heading yaw and arm joints q_m, placed so that its
/// end effector E sits exactly on the grasp point.
struct GraspPlacement {
  UvmsVector q;  ///< [p_WB; rpy_WB; q_m], 6 + m entries
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();  ///< end effector in W
  Eigen::Isometry3d X_OE = Eigen::Isometry3d::Identity();  ///< end effector in the object frame
};

/// Solves the placement in closed form: R_WB = Rz(yaw_W), p_WB = p_WG - R_WB p_BE(q_m), where
/// p_WG = X_WO * p_OG_O is the grasp point in W and p_BE(q_m) the end effector in B.
/// @param arm arm geometry; @param q_m arm joint angles [rad] (m of them, the arm's DH rows);
/// @param X_WO object pose; @param p_OG_O grasp point in the object frame [m];
/// @param yaw_W vehicle heading [rad].
/// @throws std::invalid_argument on non-finite input or q_m not of size m.
GraspPlacement PlaceOnGrasp(const ArmParams& arm, const ArmVector& q_m,
                            const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_OG_O,
                            double yaw_W);

/// The default heading: the vehicle faces the object's centre horizontally from the grasp point,
/// yaw = atan2(p_WO.y - p_WG.y, p_WO.x - p_WG.x). When the grasp point is (horizontally) at the
/// centre, the object's own yaw is used.
double DefaultGraspHeading(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_OG_O);

}  // namespace uvms::math
