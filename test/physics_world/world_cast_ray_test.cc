/// World::CastRay, the ray of any direction (the DVL's beams): against the seabed plane and a
/// sphere, within about the voxel size of the analytic range.

#include <cmath>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>

#include "uvms/plant/world.h"
#include "world_test_util.h"

namespace uvms::plant {
namespace {

// Slanted rays onto the seabed: range = (depth - z) / cos(angle from vertical), within a voxel
// (the voxelised plane's top face lies within res/2 of the plane, i.e. res/(2 cos) along the
// ray for the first cube the ray enters).
TEST(WorldCastRay, SeabedPlaneAtAngles) {
  WorldSpec spec = test::PaperWorldSpec();
  spec.spheres.clear();  // the seabed alone (40 x 40 m, off-grid depth)
  const World world = World::Rasterize(spec);
  const double res = world.resolution();
  const double depth = *spec.seabed_depth_m;
  double worst = 0.0;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(-2.34, 1.67, 3.21),
                                   Eigen::Vector3d(-5.05, -2.05, 18.5),
                                   Eigen::Vector3d(0.9, -0.9, 0.51)}) {
    for (double tilt : {0.0, 0.2, 0.3927, 0.7}) {
      for (double az : {0.3, 1.9, 4.0}) {
        const Eigen::Vector3d d(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az),
                                std::cos(tilt));
        const double expected = (depth - p.z()) / std::cos(tilt);
        ASSERT_LT((p + expected * d).head<2>().cwiseAbs().maxCoeff(), 19.0);  // on the seabed
        const std::optional<double> r = world.CastRay(p, d, 60.0);
        ASSERT_TRUE(r.has_value()) << p.transpose() << " tilt " << tilt;
        EXPECT_NEAR(*r, expected, 0.5 * res / std::cos(tilt) + 1e-6)
            << p.transpose() << " tilt " << tilt << " az " << az;
        worst = std::max(worst, std::abs(*r - expected));
      }
    }
  }
  std::printf("[ figures  ] CastRay onto the seabed (res %.2f m, tilts up to 40 deg): worst "
              "range error %.4f m\n", res, worst);
  // Straight down agrees with RangeDown.
  const Eigen::Vector3d p(-12.34, 15.67, 3.21);
  EXPECT_NEAR(*world.CastRay(p, Eigen::Vector3d(0, 0, 2.0), 50.0), *world.RangeDown(p, 50.0), 1e-9);
  // Up or horizontal in open water: nothing. Beyond max range: nothing.
  EXPECT_FALSE(world.CastRay(p, Eigen::Vector3d(0, 0, -1), 50.0).has_value());
  EXPECT_FALSE(world.CastRay(Eigen::Vector3d(-12.0, -15.0, 3.0), Eigen::Vector3d(0, 1, 0), 3.0).has_value());
  EXPECT_FALSE(world.CastRay(p, Eigen::Vector3d(0, 0, 1), 10.0).has_value());
}

// Rays at a sphere from several directions: the range to the ball's surface within the
// voxel half-diagonal (plus the slab entry error), misses beside it.
TEST(WorldCastRay, Sphere) {
  const Eigen::Vector3d c(0.37, -0.21, 5.13);
  const double radius = 1.0;
  const World world = World::Rasterize(test::OneSphereSpec(c, radius));
  const double res = world.resolution();
  double worst = 0.0;
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0),
                                     Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 1),
                                     Eigen::Vector3d(-0.3, 0.8, -0.5)}) {
    const Eigen::Vector3d u = dir.normalized();
    const Eigen::Vector3d origin = c - 3.5 * u;
    const std::optional<double> r = world.CastRay(origin, dir, 10.0);
    ASSERT_TRUE(r.has_value()) << dir.transpose();
    EXPECT_NEAR(*r, 3.5 - radius, std::sqrt(3.0) * res) << dir.transpose();
    worst = std::max(worst, std::abs(*r - (3.5 - radius)));
  }
  std::printf("[ figures  ] CastRay onto a 1 m sphere (res %.2f m): worst range error %.4f m\n",
              res, worst);
  // Aimed beside the ball: miss. From inside: 0. Outside the octree: nothing.
  EXPECT_FALSE(world.CastRay(c + Eigen::Vector3d(-3.5, 1.5, 0), Eigen::Vector3d(1, 0, 0), 10.0).has_value());
  EXPECT_EQ(world.CastRay(c, Eigen::Vector3d(1, 0, 0), 10.0), std::optional<double>(0.0));
  EXPECT_FALSE(world.CastRay(Eigen::Vector3d(0, 0, 1e5), Eigen::Vector3d(0, 0, -1), 10.0).has_value());
  EXPECT_THROW(world.CastRay(c, Eigen::Vector3d::Zero(), 1.0), std::invalid_argument);
  EXPECT_THROW(world.CastRay(c, Eigen::Vector3d(1, 0, 0), 0.0), std::invalid_argument);
  EXPECT_THROW(world.CastRay(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(1, 0, 0), 1.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace uvms::plant
