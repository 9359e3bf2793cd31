/// Rasterisation of a WorldSpec into the OcTree: volumes, the voxel rule, pruning, and the
/// validation messages.

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "uvms/plant/world.h"
#include "world_test_util.h"

namespace uvms::plant {
namespace {

using test::HalfDiagonal;
using test::OccupiedVolume;
using test::OccupiedVoxelCount;
using test::OneSphereSpec;
using test::PaperWorldSpec;

/// Voxel centres (on OctoMap's grid) within a distance h of the sphere surface, in the
/// sphere's bounding box: the only voxels that can be misclassified (every other voxel lies
/// wholly inside or wholly outside the sphere).
int CountSurfaceVoxels(const octomap::OcTree& tree, const Sphere& s, double h) {
  const double r = s.radius_m;
  octomap::OcTreeKey lo = tree.coordToKey(s.center_W.x() - r - h, s.center_W.y() - r - h,
                                          s.center_W.z() - r - h);
  octomap::OcTreeKey hi = tree.coordToKey(s.center_W.x() + r + h, s.center_W.y() + r + h,
                                          s.center_W.z() + r + h);
  int n = 0;
  for (int i = lo[0]; i <= hi[0]; ++i) {
    for (int j = lo[1]; j <= hi[1]; ++j) {
      for (int k = lo[2]; k <= hi[2]; ++k) {
        const Eigen::Vector3d c(tree.keyToCoord(static_cast<octomap::key_type>(i)),
                                tree.keyToCoord(static_cast<octomap::key_type>(j)),
                                tree.keyToCoord(static_cast<octomap::key_type>(k)));
        if (std::abs((c - s.center_W).norm() - r) <= h) ++n;
      }
    }
  }
  return n;
}

// The occupied volume (voxel count x res^3) of a sphere matches 4/3 pi r^3.
// Tolerance, from the N_s voxels whose centres lie within half a diagonal h of the surface:
// only they can be misclassified (any other voxel lies wholly inside or outside), each by at
// most res^3, so |error| <= N_s res^3 rigorously. The misclassifications have both signs
// (on a locally flat surface a voxel's error is odd in the signed distance of its centre),
// so they nearly cancel; a rule biased by a fraction f of a voxel would instead shift the
// count by about f N_s / sqrt(3). We therefore also require |error| <= 0.05 N_s res^3, which
// catches any bias above ~10% of a voxel (measured here: 0.1% to 2.1% of N_s, the most for
// a centre on a voxel corner, where the octants' errors add up by symmetry).
TEST(WorldRasterize, SphereVolumeMatchesAnalytic) {
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.0, 0.0, 5.0),       // on the voxel grid
                                   Eigen::Vector3d(0.37, -0.21, 5.13)}) {  // off the grid
    for (double r : {1.0, 2.5}) {
      SCOPED_TRACE("centre " + std::to_string(c.x()) + " radius " + std::to_string(r));
      const WorldSpec spec = OneSphereSpec(c, r);
      const World world = World::Rasterize(spec);
      const double res = world.resolution();
      const double voxel = res * res * res;
      const double exact = 4.0 / 3.0 * M_PI * r * r * r;
      const double got = OccupiedVolume(world);
      const int n_surface =
          CountSurfaceVoxels(world.tree(), spec.spheres[0], HalfDiagonal(res));
      EXPECT_LE(std::abs(got - exact), n_surface * voxel);
      EXPECT_LE(std::abs(got - exact), 0.05 * n_surface * voxel);
      std::printf("exact %.5f m^3, voxelised %.5f m^3, error %.1f voxels, %d surface voxels\n",
                  exact, got, (got - exact) / voxel, n_surface);
    }
  }
}

// The voxel rule: occupied iff the voxel centre is inside the solid. Checked voxel by voxel
// over the sphere's bounding box.
TEST(WorldRasterize, VoxelOccupiedIffCentreInside) {
  const Sphere s{Eigen::Vector3d(0.37, -0.21, 5.13), 1.0};
  const WorldSpec spec = OneSphereSpec(s.center_W, s.radius_m);
  const World world = World::Rasterize(spec);
  const octomap::OcTree& tree = world.tree();
  const octomap::OcTreeKey lo = tree.coordToKey(-1.0, -1.5, 4.0);
  const octomap::OcTreeKey hi = tree.coordToKey(1.5, 1.0, 6.5);
  int n_occupied = 0;
  for (int i = lo[0]; i <= hi[0]; ++i) {
    for (int j = lo[1]; j <= hi[1]; ++j) {
      for (int k = lo[2]; k <= hi[2]; ++k) {
        const Eigen::Vector3d c(tree.keyToCoord(static_cast<octomap::key_type>(i)),
                                tree.keyToCoord(static_cast<octomap::key_type>(j)),
                                tree.keyToCoord(static_cast<octomap::key_type>(k)));
        const bool inside = (c - s.center_W).squaredNorm() <= s.radius_m * s.radius_m;
        ASSERT_EQ(world.Occupied(c), inside) << "voxel centre " << c.transpose();
        n_occupied += inside ? 1 : 0;
      }
    }
  }
  // ... and the leaves hold exactly those voxels.
  EXPECT_EQ(OccupiedVoxelCount(world), n_occupied);
}

// Yawed boxes follow the same rule.
TEST(WorldRasterize, YawedBoxVoxelRule) {
  WorldSpec spec;
  spec.min_W = Eigen::Vector3d(-5, -5, 0);
  spec.max_W = Eigen::Vector3d(5, 5, 10);
  const Box box{Eigen::Vector3d(0.42, -0.33, 4.96), Eigen::Vector3d(3.0, 1.2, 0.8), 0.6};
  spec.boxes = {box};
  const World world = World::Rasterize(spec);
  const octomap::OcTree& tree = world.tree();
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const octomap::OcTreeKey lo = tree.coordToKey(-2.5, -2.5, 4.0);
  const octomap::OcTreeKey hi = tree.coordToKey(2.5, 2.5, 6.0);
  int n_occupied = 0;
  for (int i = lo[0]; i <= hi[0]; ++i) {
    for (int j = lo[1]; j <= hi[1]; ++j) {
      for (int k = lo[2]; k <= hi[2]; ++k) {
        const Eigen::Vector3d p(tree.keyToCoord(static_cast<octomap::key_type>(i)),
                                tree.keyToCoord(static_cast<octomap::key_type>(j)),
                                tree.keyToCoord(static_cast<octomap::key_type>(k)));
        const Eigen::Vector3d d = p - box.center_W;
        const bool inside = std::abs(c * d.x() + s * d.y()) <= 0.5 * box.size_m.x() &&
                            std::abs(-s * d.x() + c * d.y()) <= 0.5 * box.size_m.y() &&
                            std::abs(d.z()) <= 0.5 * box.size_m.z();
        ASSERT_EQ(world.Occupied(p), inside) << "voxel centre " << p.transpose();
        n_occupied += inside ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(OccupiedVoxelCount(world), n_occupied);
  EXPECT_NEAR(OccupiedVolume(world), box.size_m.prod(), 0.05 * box.size_m.prod());
}

// The seabed slab fills [depth, depth + thickness] over the x/y bounds, prunes into big
// cubes, and obstacles are clipped to the bounds.
TEST(WorldRasterize, SeabedSlabAndPruning) {
  WorldSpec spec;
  spec.min_W = Eigen::Vector3d(-3.2, -3.2, 0.0);
  spec.max_W = Eigen::Vector3d(3.2, 3.2, 10.0);
  spec.seabed_depth_m = 6.4;       // on a 64-voxel boundary of the key grid
  spec.seabed_thickness_m = 3.2;
  const World world = World::Rasterize(spec);
  EXPECT_NEAR(OccupiedVolume(world), 6.4 * 6.4 * 3.2, 1e-9);
  // 64 x 64 x 32 voxels, aligned with the key grid in blocks of 32: four 3.2 m cubes.
  EXPECT_EQ(world.OccupiedLeaves().size(), 4u);
  for (const OccupiedBox& b : world.OccupiedLeaves()) EXPECT_NEAR(b.edge_m, 3.2, 1e-12);
  EXPECT_TRUE(world.Occupied(Eigen::Vector3d(0.0, 0.0, 6.45)));
  EXPECT_TRUE(world.Occupied(Eigen::Vector3d(3.15, -3.15, 9.55)));
  EXPECT_FALSE(world.Occupied(Eigen::Vector3d(0.0, 0.0, 6.35)));
  EXPECT_FALSE(world.Occupied(Eigen::Vector3d(0.0, 0.0, 9.65)));
  EXPECT_FALSE(world.Occupied(Eigen::Vector3d(3.25, 0.0, 7.0)));  // outside the x/y bounds

  // A sphere poking out of the bounds is clipped to them.
  spec.seabed_depth_m.reset();
  spec.spheres = {Sphere{Eigen::Vector3d(3.0, 0.0, 5.0), 1.0}};
  const World clipped = World::Rasterize(spec);
  EXPECT_TRUE(clipped.Occupied(Eigen::Vector3d(3.15, 0.05, 5.05)));
  EXPECT_FALSE(clipped.Occupied(Eigen::Vector3d(3.25, 0.05, 5.05)));
}

// Occupied leaves are clearly occupied (log-odds at the clamping maximum) and pruned.
TEST(WorldRasterize, LeavesClearlyOccupiedAndPruned) {
  const World world = World::Rasterize(PaperWorldSpec());
  const octomap::OcTree& tree = world.tree();
  std::size_t n = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    ASSERT_TRUE(tree.isNodeOccupied(*it));
    ASSERT_NEAR(it->getOccupancy(), kOccupiedProbability, 1e-6);
    ++n;
  }
  EXPECT_EQ(n, world.OccupiedLeaves().size());
  EXPECT_EQ(tree.size(), tree.calcNumNodes());  // node count kept right by the rasteriser
  octomap::OcTree copy(tree);
  copy.prune();
  EXPECT_EQ(copy.getNumLeafNodes(), tree.getNumLeafNodes());  // already fully pruned
  // Sum of leaf volumes: 3 spheres + a 40 x 40 x 2 m slab.
  const double expected = 3 * 4.0 / 3.0 * M_PI + 40.0 * 40.0 * 2.0;
  EXPECT_NEAR(test::OccupiedVolume(world), expected, 0.01 * expected);
}

TEST(WorldRasterize, EmptySpecGivesEmptyWorld) {
  WorldSpec spec;
  spec.min_W = Eigen::Vector3d(-1, -1, 0);
  spec.max_W = Eigen::Vector3d(1, 1, 2);
  const World world = World::Rasterize(spec);
  EXPECT_TRUE(world.OccupiedLeaves().empty());
  EXPECT_EQ(world.Distance(Eigen::Vector3d(0, 0, 1)), world.max_distance());
  EXPECT_FALSE(world.Occupied(Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(world.RangeDown(Eigen::Vector3d(0, 0, 1), 5.0).has_value());
}

// ---- validation ----------------------------------------------------------------------------

void ExpectInvalid(const WorldSpec& spec, const std::string& expected_substring) {
  try {
    ValidateWorldSpec(spec);
    ADD_FAILURE() << "no exception; expected \"" << expected_substring << "\"";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected_substring), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << expected_substring;
  }
  EXPECT_THROW(World::Rasterize(spec), std::invalid_argument);
}

TEST(WorldValidation, MessagesNameTheItem) {
  const WorldSpec good = PaperWorldSpec();
  EXPECT_NO_THROW(ValidateWorldSpec(good));

  WorldSpec s = good;
  s.spheres[2].radius_m = -1.0;
  ExpectInvalid(s, "world.spheres[2].radius_m: must be > 0 m, got -1");

  s = good;
  s.spheres[1].center_W.y() = std::nan("");
  ExpectInvalid(s, "world.spheres[1].center_W: must be finite, got [6.13, nan, 11]");

  s = good;
  s.resolution_m = 0.0;
  ExpectInvalid(s, "world.resolution_m: must be > 0 m, got 0");

  s = good;
  s.max_W.z() = -1.0;
  ExpectInvalid(s, "world.max_W.z: must be > world.min_W.z = 0 m, got -1");

  s = good;
  s.seabed_depth_m = 30.0;
  ExpectInvalid(s,
                "world.seabed_depth_m: must lie within [world.min_W.z, world.max_W.z] = [0, 25] m, "
                "got 30");

  s = good;
  s.seabed_thickness_m = -2.0;
  ExpectInvalid(s, "world.seabed_thickness_m: must be > 0 m, got -2");

  s = good;
  s.max_distance_m = std::numeric_limits<double>::infinity();
  ExpectInvalid(s, "world.max_distance_m: must be finite, got inf");

  s = good;
  s.boxes = {Box{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 2), 0.0}};
  ExpectInvalid(s, "world.boxes[0].size_m: every edge must be > 0 m, got [1, 0, 2]");

  s = good;
  s.boxes = {Box{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 1, 2), std::nan("")}};
  ExpectInvalid(s, "world.boxes[0].yaw_rad: must be finite, got nan");

  s = good;
  s.min_W.x() = -4000.0;  // beyond +/- 3276.8 m at 0.1 m
  ExpectInvalid(s, "world.min_W.x: must lie within OctoMap's addressable range");

  // Obstacles that would vanish: outside the bounds, or too small to hold a voxel centre.
  s = good;
  s.spheres[1].center_W = Eigen::Vector3d(50.0, 0.0, 10.0);
  ExpectInvalid(s, "world.spheres[1]: contains no voxel centre inside the bounds");
  s = good;
  s.spheres[0] = Sphere{Eigen::Vector3d(0.0, 0.0, 10.0), 0.04};  // voxel centres at 0.05 + k 0.1
  ExpectInvalid(s, "world.spheres[0]: contains no voxel centre");
}

}  // namespace
}  // namespace uvms::plant
