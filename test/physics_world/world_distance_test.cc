/// World::Distance, SphereClearance and Occupied: analytic distances, exactness of the
/// index against brute force, the cap, a cross-check with dynamicEDT3D, and timing.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "uvms/plant/world.h"
#include "world_test_util.h"

namespace uvms::plant {
namespace {

using test::HalfDiagonal;
using test::OneSphereSpec;
using test::PaperWorldSpec;

/// Unit directions: axes, face diagonals, body diagonals and a few irregular ones.
std::vector<Eigen::Vector3d> Directions() {
  std::vector<Eigen::Vector3d> d = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},
                                    {0, 0, -1}, {1, 1, 0}, {1, -1, 1}, {-1, -1, -1},
                                    {0.3, -0.7, 0.2}, {-0.9, 0.1, 0.45}};
  for (auto& v : d) v.normalize();
  return d;
}

/// min over leaves of the point-to-cube distance, capped: the reference for the index.
double BruteForceDistance(const World& world, const Eigen::Vector3d& p) {
  double best = world.max_distance();
  for (const OccupiedBox& b : world.OccupiedLeaves()) {
    const Eigen::Vector3d gap =
        ((p - b.center_W).cwiseAbs().array() - 0.5 * b.edge_m).max(0.0).matrix();
    best = std::min(best, gap.norm());
  }
  return best;
}

// Points at known analytic distances from a sphere's surface: the error is within half a
// voxel diagonal (the bound documented in world.h), and points inside report 0.
TEST(WorldDistance, SphereAnalyticWithinHalfDiagonal) {
  const Eigen::Vector3d c(0.37, -0.21, 5.13);
  const double r = 1.0;
  const World world = World::Rasterize(OneSphereSpec(c, r));
  const double bound = HalfDiagonal(world.resolution());
  double worst = 0.0;
  for (const Eigen::Vector3d& u : Directions()) {
    for (double d : {0.5, 1.0, 3.0}) {
      const Eigen::Vector3d p = c + (r + d) * u;
      const double got = world.Distance(p);
      EXPECT_NEAR(got, d, bound) << "at " << p.transpose();
      worst = std::max(worst, std::abs(got - d));
    }
    EXPECT_EQ(world.Distance(c + 0.9 * r * u), 0.0);  // inside
  }
  EXPECT_EQ(world.Distance(c), 0.0);
  RecordProperty("worst_error_m", std::to_string(worst));
  std::printf("[ sphere ] worst |Distance - analytic| = %.4f m (bound %.4f m)\n", worst, bound);
}

TEST(WorldDistance, SphereClearance) {
  const Eigen::Vector3d c(0.37, -0.21, 5.13);
  const World world = World::Rasterize(OneSphereSpec(c, 1.0));
  const double bound = HalfDiagonal(world.resolution());
  const Eigen::Vector3d p = c + Eigen::Vector3d(0.0, 3.0, 0.0);  // 2 m from the surface
  EXPECT_NEAR(world.SphereClearance(p, 0.5), 1.5, bound);
  EXPECT_DOUBLE_EQ(world.SphereClearance(p, 0.5), world.Distance(p) - 0.5);
  EXPECT_NEAR(world.SphereClearance(c + Eigen::Vector3d(1.2, 0, 0), 0.5), -0.3, bound);
  EXPECT_THROW(world.SphereClearance(p, -0.1), std::invalid_argument);
  EXPECT_THROW(world.Distance(Eigen::Vector3d(std::nan(""), 0, 0)), std::invalid_argument);
}

// The index is exact: it agrees with a brute-force scan of every occupied leaf.
TEST(WorldDistance, IndexMatchesBruteForce) {
  const World world = World::Rasterize(PaperWorldSpec());
  std::mt19937 rng(20240611);  // fixed seed: the same points every run
  std::uniform_real_distribution<double> x(-22.0, 22.0), z(-2.0, 26.0);
  int n_capped = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p(x(rng), x(rng), z(rng));
    const double expected = BruteForceDistance(world, p);
    ASSERT_NEAR(world.Distance(p), expected, 1e-12) << "at " << p.transpose();
    n_capped += expected == world.max_distance() ? 1 : 0;
  }
  EXPECT_GT(n_capped, 0);     // the cap is exercised ...
  EXPECT_LT(n_capped, 300);   // ... and so are real distances
  // Points close to obstacles, where many leaves compete.
  const WorldSpec spec = PaperWorldSpec();
  std::normal_distribution<double> jitter(0.0, 0.6);
  for (int i = 0; i < 300; ++i) {
    const Sphere& s = spec.spheres[static_cast<std::size_t>(i) % spec.spheres.size()];
    const Eigen::Vector3d p =
        s.center_W + 2.0 * Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    ASSERT_NEAR(world.Distance(p), BruteForceDistance(world, p), 1e-12) << "at " << p.transpose();
  }
}

TEST(WorldDistance, CappedAtMaxDistance) {
  WorldSpec spec = OneSphereSpec(Eigen::Vector3d(0, 0, 10), 1.0);
  spec.max_W += Eigen::Vector3d::Constant(20.0);
  spec.max_distance_m = 4.0;
  const World world = World::Rasterize(spec);
  EXPECT_EQ(world.max_distance(), 4.0);
  EXPECT_EQ(world.Distance(Eigen::Vector3d(0, 0, 20)), 4.0);  // 9 m from the surface
  EXPECT_NEAR(world.Distance(Eigen::Vector3d(0, 0, 13)), 2.0, HalfDiagonal(0.1));
  EXPECT_EQ(World::Rasterize(PaperWorldSpec()).Distance(Eigen::Vector3d(-15, -15, 3)),
            kDefaultMaxDistanceM);
}

// Cross-check against dynamicEDT3D's Euclidean distance transform, which gives the distance
// d_edt from the centre q of the query's voxel to the nearest occupied voxel centre. With
// h = sqrt(3)/2 res, |p - q| <= h and cube-vs-centre geometry give
//   d_edt - 2h <= Distance(p) <= d_edt - res/2 + h.
TEST(WorldDistance, AgreesWithDynamicEdt3d) {
  const Eigen::Vector3d c(0.37, -0.21, 5.13);
  WorldSpec spec = OneSphereSpec(c, 1.0);
  spec.min_W = c - Eigen::Vector3d::Constant(3.0);
  spec.max_W = c + Eigen::Vector3d::Constant(3.0);
  const World world = World::Rasterize(spec);
  const double res = world.resolution();
  const double h = HalfDiagonal(res);
  octomap::OcTree tree(world.tree());  // DynamicEDTOctomap wants a mutable tree
  const float max_dist = 3.0f;
  const octomap::point3d lo(static_cast<float>(spec.min_W.x()), static_cast<float>(spec.min_W.y()),
                            static_cast<float>(spec.min_W.z()));
  const octomap::point3d hi(static_cast<float>(spec.max_W.x()), static_cast<float>(spec.max_W.y()),
                            static_cast<float>(spec.max_W.z()));
  const auto t0 = std::chrono::steady_clock::now();
  DynamicEDTOctomap edt(max_dist, &tree, lo, hi, /*treatUnknownAsOccupied=*/false);
  edt.update();
  const auto t1 = std::chrono::steady_clock::now();
  const double cells = std::pow(6.0 / res, 3);
  const double build_s = std::chrono::duration<double>(t1 - t0).count();
  std::printf("[ edt ] dynamicEDT3D over %.0f cells: build %.3f s = %.2f us/cell\n", cells,
              build_s, 1e6 * build_s / cells);
  RecordProperty("edt_build_us_per_cell", std::to_string(1e6 * build_s / cells));

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = c + Eigen::Vector3d(u(rng), u(rng), u(rng));
    const float d_edt =
        edt.getDistance(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                         static_cast<float>(p.z())));
    if (d_edt == DynamicEDTOctomap::distanceValue_Error || d_edt >= 0.9f * max_dist) continue;
    const double mine = world.Distance(p);
    EXPECT_GE(mine, d_edt - 2.0 * h - 1e-6) << "at " << p.transpose();
    EXPECT_LE(mine, std::max(0.0, d_edt - 0.5 * res + h) + 1e-6) << "at " << p.transpose();
    ++n;
  }
  EXPECT_GT(n, 1000);
}

// Cost of a query on the paper-like world; and its size. The budget is ~100 queries per 1 ms
// physics step, i.e. 10 us per query; in an optimised build we fail only at 10x that
// (machines vary), and always print the figures.
TEST(WorldDistance, TimingAndSizeOfPaperWorld) {
  const auto t0 = std::chrono::steady_clock::now();
  const World world = World::Rasterize(PaperWorldSpec());
  const auto t1 = std::chrono::steady_clock::now();
  const WorldSpec spec = PaperWorldSpec();

  std::mt19937 rng(42);
  std::uniform_real_distribution<double> x(-20.0, 20.0), z(0.0, 22.0);
  std::normal_distribution<double> jitter(0.0, 1.5);
  std::vector<Eigen::Vector3d> uniform, near;
  for (int i = 0; i < 20000; ++i) uniform.emplace_back(x(rng), x(rng), z(rng));
  for (int i = 0; i < 20000; ++i) {
    const Sphere& s = spec.spheres[static_cast<std::size_t>(i) % spec.spheres.size()];
    near.push_back(s.center_W + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)));
  }
  auto time_us = [&world](const std::vector<Eigen::Vector3d>& points) {
    volatile double sink = 0.0;
    const auto a = std::chrono::steady_clock::now();
    for (const auto& p : points) sink = sink + world.Distance(p);
    const auto b = std::chrono::steady_clock::now();
    return 1e6 * std::chrono::duration<double>(b - a).count() / static_cast<double>(points.size());
  };
  const double us_uniform = time_us(uniform);
  const double us_near = time_us(near);
  const Eigen::Vector3d above_seabed(1.0, 2.0, 21.0);
  std::vector<Eigen::Vector3d> seabed(20000, above_seabed);
  for (auto& p : seabed) p += Eigen::Vector3d(jitter(rng), jitter(rng), 0.3 * jitter(rng));
  const double us_seabed = time_us(seabed);

  std::size_t n_box_sizes = 0;
  {
    std::vector<double> edges;
    for (const auto& b : world.OccupiedLeaves()) edges.push_back(b.edge_m);
    std::sort(edges.begin(), edges.end());
    n_box_sizes = static_cast<std::size_t>(std::unique(edges.begin(), edges.end()) - edges.begin());
  }
  std::printf(
      "[ paper world ] rasterise %.3f s; %zu occupied leaves (%zu sizes), %zu tree nodes, "
      "octree %.2f MB, world total %.2f MB\n"
      "[ paper world ] Distance: %.2f us/query uniform in the water, %.2f us near spheres, "
      "%.2f us near the seabed\n",
      std::chrono::duration<double>(t1 - t0).count(), world.OccupiedLeaves().size(), n_box_sizes,
      world.tree().size(), world.tree().memoryUsage() / 1e6, world.MemoryUsageBytes() / 1e6,
      us_uniform, us_near, us_seabed);
  RecordProperty("occupied_leaves", std::to_string(world.OccupiedLeaves().size()));
  RecordProperty("us_per_query_uniform", std::to_string(us_uniform));
  RecordProperty("us_per_query_near", std::to_string(us_near));
  RecordProperty("us_per_query_seabed", std::to_string(us_seabed));
#ifdef NDEBUG
  EXPECT_LT(us_uniform, 100.0);
  EXPECT_LT(us_near, 100.0);
  EXPECT_LT(us_seabed, 100.0);
#endif
}

}  // namespace
}  // namespace uvms::plant
