// PlaceOnGrasp puts the end effector exactly on the grasp point with a level vehicle.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "uvms/common/placement.h"
#include "uvms/common/rotation.h"

namespace uvms::math {
namespace {

TEST(PlacementTest, EndEffectorSitsOnTheGraspPointAndVehicleIsLevel) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ArmParams arm = ReachAlpha5Default();
  for (int i = 0; i < 200; ++i) {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.translation() = Eigen::Vector3d(10 * u(rng), 10 * u(rng), 5 + 3 * u(rng));
    X_WO.linear() = RotationFromRpy(Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 3 * u(rng)));
    const Eigen::Vector3d p_OG_O(0.6 * u(rng), 0.6 * u(rng), 0.15 * u(rng));
    const ArmVector q_m = Eigen::Vector4d(0.2 * u(rng), 2.5 + 0.3 * u(rng), 1.5 + 0.3 * u(rng), u(rng));
    const double yaw = DefaultGraspHeading(X_WO, p_OG_O);
    const GraspPlacement p = PlaceOnGrasp(arm, q_m, X_WO, p_OG_O, yaw);
    EXPECT_LT((p.X_WE.translation() - X_WO * p_OG_O).norm(), 1e-12);
    EXPECT_LT((p.X_OE.translation() - p_OG_O).norm(), 1e-12);
    EXPECT_EQ(p.q(3), 0.0);
    EXPECT_EQ(p.q(4), 0.0);
    EXPECT_NEAR(p.q(5), WrapAngle(yaw), 1e-15);
    // The vehicle faces the object's centre: its forward axis points towards it horizontally.
    const Eigen::Vector3d to_centre = X_WO.translation() - X_WO * p_OG_O;
    const Eigen::Vector2d fwd(std::cos(yaw), std::sin(yaw));
    EXPECT_NEAR(fwd.dot(to_centre.head<2>().normalized()), 1.0, 1e-12);
  }
}

TEST(PlacementTest, RefusesNonFiniteInput) {
  EXPECT_THROW(PlaceOnGrasp(ReachAlpha5Default(), ArmVector::Constant(4, NAN),
                            Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace uvms::math
