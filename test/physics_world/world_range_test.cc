/// World::RangeDown, the altimeter ray.

#include <cmath>
#include <optional>

#include <gtest/gtest.h>

#include "uvms/plant/world.h"
#include "world_test_util.h"

namespace uvms::plant {
namespace {

// Over a seabed at a known depth (off the voxel grid) the range equals the analytic depth
// difference within half a voxel (the voxelised seabed's top face is within res/2 of the
// plane), and so within one voxel.
TEST(WorldRangeDown, SeabedAtKnownDepth) {
  const WorldSpec spec = test::PaperWorldSpec();
  const World world = World::Rasterize(spec);
  const double res = world.resolution();
  const double depth = *spec.seabed_depth_m;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(-12.34, 15.67, 3.21),
                                   Eigen::Vector3d(0.05, 0.05, 21.5),
                                   Eigen::Vector3d(19.9, -19.9, 0.01)}) {
    const std::optional<double> range = world.RangeDown(p, 50.0);
    ASSERT_TRUE(range.has_value()) << "at " << p.transpose();
    EXPECT_NEAR(*range, depth - p.z(), 0.5 * res + 1e-9) << "at " << p.transpose();
    EXPECT_LE(std::abs(*range - (depth - p.z())), res);
  }
  // Beyond max_range: nothing.
  EXPECT_FALSE(world.RangeDown(Eigen::Vector3d(-12.34, 15.67, 3.21), 10.0).has_value());
  // Just within max_range of the top face: found (the ray runs half a voxel beyond).
  const Eigen::Vector3d p(-12.34, 15.67, 3.21);
  const double r = *world.RangeDown(p, 50.0);
  ASSERT_TRUE(world.RangeDown(p, r + 1e-6).has_value());
  EXPECT_EQ(*world.RangeDown(p, r + 1e-6), r);
  EXPECT_FALSE(world.RangeDown(p, r - 1e-6).has_value());
}

TEST(WorldRangeDown, SphereBelowAndInside) {
  const Eigen::Vector3d c(0.37, -0.21, 5.13);
  const World world = World::Rasterize(test::OneSphereSpec(c, 1.0));
  const double res = world.resolution();
  // From straight above the centre: the top of the ball, within a voxel.
  const std::optional<double> range = world.RangeDown(c - Eigen::Vector3d(0, 0, 3.0), 10.0);
  ASSERT_TRUE(range.has_value());
  EXPECT_NEAR(*range, 2.0, res);
  // Inside an occupied voxel: 0.
  EXPECT_EQ(world.RangeDown(c, 10.0), std::optional<double>(0.0));
  // Beside the ball: open water below (unknown counts as free): nothing.
  EXPECT_FALSE(world.RangeDown(c + Eigen::Vector3d(1.5, 0, -3.0), 10.0).has_value());
  // Below the ball, looking down: nothing.
  EXPECT_FALSE(world.RangeDown(c + Eigen::Vector3d(0, 0, 1.5), 10.0).has_value());
  // Outside the octree's addressable range: nothing (and no exception).
  EXPECT_FALSE(world.RangeDown(Eigen::Vector3d(0, 0, 1e5), 10.0).has_value());
  EXPECT_THROW(world.RangeDown(c, 0.0), std::invalid_argument);
  EXPECT_THROW(world.RangeDown(Eigen::Vector3d(0, 0, INFINITY), 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant
