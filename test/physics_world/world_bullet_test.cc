/// MakeCollisionShape: the Bullet compound of the occupied leaves, and collisions against it
/// in a btCollisionWorld.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <btBulletCollisionCommon.h>
#include <gtest/gtest.h>

#include "uvms/plant/world.h"
#include "uvms/plant/world_bullet.h"
#include "world_test_util.h"

static_assert(sizeof(btScalar) == sizeof(double), "Bullet must be the double-precision build");

namespace uvms::plant {
namespace {

using test::HalfDiagonal;
using test::PaperWorldSpec;

/// Counts penetrating contact points reported by contactPairTest.
struct PenetrationCounter : btCollisionWorld::ContactResultCallback {
  int n = 0;
  double deepest = 0.0;  // most negative distance [m]
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    if (cp.getDistance() < 0.0) {
      ++n;
      deepest = std::min(deepest, static_cast<double>(cp.getDistance()));
    }
    return 0.0;
  }
};

/// A collision world holding the static world shape (identity transform: its frame is W).
class CollisionFixture {
 public:
  explicit CollisionFixture(const WorldCollisionShape& shape)
      : dispatcher_(&config_), world_(&dispatcher_, &broadphase_, &config_) {
    obstacles_.setCollisionShape(shape.compound.get());
    obstacles_.setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT);
    world_.addCollisionObject(&obstacles_);
  }
  ~CollisionFixture() {
    for (auto& o : probes_) world_.removeCollisionObject(o.get());
    world_.removeCollisionObject(&obstacles_);
  }

  btCollisionObject* AddProbe(btCollisionShape* shape, const Eigen::Vector3d& p_W) {
    probes_.push_back(std::make_unique<btCollisionObject>());
    btCollisionObject* o = probes_.back().get();
    o->setCollisionShape(shape);
    Move(o, p_W);
    world_.addCollisionObject(o);
    return o;
  }
  static void Move(btCollisionObject* o, const Eigen::Vector3d& p_W) {
    btTransform X;
    X.setIdentity();
    X.setOrigin(btVector3(p_W.x(), p_W.y(), p_W.z()));
    o->setWorldTransform(X);
  }
  PenetrationCounter Contacts(btCollisionObject* probe) {
    world_.updateAabbs();
    PenetrationCounter counter;
    world_.contactPairTest(probe, &obstacles_, counter);
    return counter;
  }
  btCollisionWorld& world() { return world_; }

 private:
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btCollisionWorld world_;
  btCollisionObject obstacles_;
  std::vector<std::unique_ptr<btCollisionObject>> probes_;
};

TEST(WorldBullet, OneChildPerLeafSharedBoxesAabbCoversObstacles) {
  const WorldSpec spec = PaperWorldSpec();
  const World world = World::Rasterize(spec);
  const WorldCollisionShape shape = MakeCollisionShape(world);
  ASSERT_NE(shape.compound, nullptr);
  EXPECT_EQ(static_cast<std::size_t>(shape.compound->getNumChildShapes()),
            world.OccupiedLeaves().size());
  ASSERT_NE(shape.compound->getDynamicAabbTree(), nullptr);

  std::set<double> edges;
  for (const OccupiedBox& b : world.OccupiedLeaves()) edges.insert(b.edge_m);
  EXPECT_EQ(shape.boxes.size(), edges.size());  // one shared box per distinct size
  std::set<const btCollisionShape*> used;
  for (int i = 0; i < shape.compound->getNumChildShapes(); ++i) {
    used.insert(shape.compound->getChildShape(i));
  }
  EXPECT_EQ(used.size(), shape.boxes.size());
  // Child i sits at leaf i.
  for (int i = 0; i < shape.compound->getNumChildShapes(); i += 97) {
    const btVector3& o = shape.compound->getChildTransform(i).getOrigin();
    const Eigen::Vector3d& c = world.OccupiedLeaves()[static_cast<std::size_t>(i)].center_W;
    ASSERT_EQ(Eigen::Vector3d(o.x(), o.y(), o.z()), c);
  }

  btTransform identity;
  identity.setIdentity();
  btVector3 lo, hi;
  shape.compound->getAabb(identity, lo, hi);
  // Every sphere, less the voxelisation error (half a diagonal), lies inside the AABB.
  const double h = HalfDiagonal(world.resolution());
  for (const Sphere& s : spec.spheres) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(lo[a], s.center_W[a] - s.radius_m + h);
      EXPECT_GE(hi[a], s.center_W[a] + s.radius_m - h);
    }
  }
  // And the seabed spans the x/y bounds.
  EXPECT_LE(lo.x(), spec.min_W.x() + 1e-9);
  EXPECT_GE(hi.x(), spec.max_W.x() - 1e-9);
  EXPECT_GE(hi.z(), *spec.seabed_depth_m + spec.seabed_thickness_m - h);
}

TEST(WorldBullet, MarginValidated) {
  const World world = World::Rasterize(test::OneSphereSpec(Eigen::Vector3d(0, 0, 5), 1.0));
  EXPECT_THROW(MakeCollisionShape(world, 0.0), std::invalid_argument);
  EXPECT_THROW(MakeCollisionShape(world, 0.05), std::invalid_argument);  // = resolution / 2
  EXPECT_NO_THROW(MakeCollisionShape(world, 0.04));
}

// A small sphere inside an obstacle overlaps it; the same sphere in open water does not; and
// along a ray out of the obstacle Bullet agrees with SphereClearance away from the surface.
// Both layouts.
TEST(WorldBullet, ContactInsideNoneOutsideAgreesWithClearance) {
  const WorldSpec spec = PaperWorldSpec();
  const World world = World::Rasterize(spec);
  for (WorldCollisionLayout layout :
       {WorldCollisionLayout::kOneBoxPerLeaf, WorldCollisionLayout::kMergedBoxes}) {
    SCOPED_TRACE(layout == WorldCollisionLayout::kMergedBoxes ? "merged" : "one box per leaf");
    const WorldCollisionShape shape =
        MakeCollisionShape(world, kDefaultWorldCollisionMarginM, layout);
    CollisionFixture fixture(shape);
    btSphereShape probe_shape(0.2);
    const Sphere& obstacle = spec.spheres[0];
    btCollisionObject* probe = fixture.AddProbe(&probe_shape, obstacle.center_W);

    EXPECT_GT(fixture.Contacts(probe).n, 0) << "inside the obstacle";
    CollisionFixture::Move(probe, obstacle.center_W + Eigen::Vector3d(0.0, 2.5, 0.0));
    EXPECT_EQ(fixture.Contacts(probe).n, 0) << "1.5 m outside the obstacle";
    CollisionFixture::Move(probe, Eigen::Vector3d(-10.0, -10.0, 5.0));
    EXPECT_EQ(fixture.Contacts(probe).n, 0) << "open water";
    CollisionFixture::Move(probe, Eigen::Vector3d(-10.0, -10.0, *spec.seabed_depth_m - 0.1));
    EXPECT_GT(fixture.Contacts(probe).n, 0) << "resting in the seabed";

    // Sweep outward: contact iff clearance < 0, except within a band at the surface where the
    // margin's rounded box corners differ from the sharp voxels (margin (sqrt(3) - 1) < 1 cm).
    const double band = 0.01;
    const Eigen::Vector3d u = Eigen::Vector3d(1.0, 0.4, -0.3).normalized();
    int n_checked = 0;
    for (double s = 0.0; s <= 2.0; s += 0.01) {
      const Eigen::Vector3d p = obstacle.center_W + s * u;
      const double clearance = world.SphereClearance(p, 0.2);
      if (std::abs(clearance) < band) continue;
      CollisionFixture::Move(probe, p);
      const PenetrationCounter c = fixture.Contacts(probe);
      ASSERT_EQ(c.n > 0, clearance < 0.0) << "at s = " << s << " clearance " << clearance;
      if (clearance < 0.0 && clearance > -0.2) {
        EXPECT_NEAR(c.deepest, clearance, 0.02) << "at s = " << s;  // depth, near the surface
      }
      ++n_checked;
    }
    EXPECT_GT(n_checked, 150);
  }
}

// Merged boxes cover exactly the occupied leaves, with far fewer children.
TEST(WorldBullet, MergedBoxesCoverTheLeavesExactly) {
  for (double seabed : {22.03, 23.05}) {  // 23.05: a thin, badly aligned layer of small leaves
    WorldSpec spec = PaperWorldSpec();
    spec.seabed_depth_m = seabed;
    const World world = World::Rasterize(spec);
    const WorldCollisionShape merged = MakeCollisionShape(
        world, kDefaultWorldCollisionMarginM, WorldCollisionLayout::kMergedBoxes);
    const int n = merged.compound->getNumChildShapes();
    std::printf("[ bullet ] seabed %.2f m: %zu leaves -> %d merged boxes (%zu shapes)\n", seabed,
                world.OccupiedLeaves().size(), n, merged.boxes.size());
    EXPECT_LT(static_cast<std::size_t>(n) * 10, world.OccupiedLeaves().size());
    struct Child {
      Eigen::Vector3d lo, hi;
    };
    std::vector<Child> children;
    double volume = 0.0;
    for (int i = 0; i < n; ++i) {
      const btVector3& o = merged.compound->getChildTransform(i).getOrigin();
      const auto* box = static_cast<const btBoxShape*>(merged.compound->getChildShape(i));
      const btVector3 half = box->getHalfExtentsWithMargin();
      const Eigen::Vector3d c(o.x(), o.y(), o.z()), h(half.x(), half.y(), half.z());
      children.push_back({c - h, c + h});
      volume += 8.0 * h.prod();
    }
    EXPECT_NEAR(volume, test::OccupiedVolume(world), 1e-9 * volume);
    for (const OccupiedBox& leaf : world.OccupiedLeaves()) {
      const Eigen::Vector3d h = Eigen::Vector3d::Constant(0.5 * leaf.edge_m - 1e-9);
      const bool covered = std::any_of(children.begin(), children.end(), [&](const Child& c) {
        return ((leaf.center_W - h).array() >= c.lo.array()).all() &&
               ((leaf.center_W + h).array() <= c.hi.array()).all();
      });
      ASSERT_TRUE(covered) << "leaf at " << leaf.center_W.transpose();
    }
  }
}

// A Bullet ray test down onto the seabed agrees with RangeDown.
TEST(WorldBullet, RayTestAgreesWithRangeDown) {
  const World world = World::Rasterize(PaperWorldSpec());
  const WorldCollisionShape shape = MakeCollisionShape(world);
  CollisionFixture fixture(shape);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(-12.34, 15.67, 3.21),
                                   Eigen::Vector3d(3.02, 0.51, 5.0)}) {  // above sphere 0
    const btVector3 from(p.x(), p.y(), p.z());
    const btVector3 to(p.x(), p.y(), p.z() + 40.0);
    btCollisionWorld::ClosestRayResultCallback ray(from, to);
    fixture.world().rayTest(from, to, ray);
    ASSERT_TRUE(ray.hasHit());
    const double bullet_range = ray.m_hitPointWorld.z() - p.z();
    const std::optional<double> range = world.RangeDown(p, 40.0);
    ASSERT_TRUE(range.has_value());
    EXPECT_NEAR(bullet_range, *range, 1e-6) << "at " << p.transpose();
  }
}

/// Milliseconds per discrete collision pass of 21 small bodies (4 vehicles x (hull + 4
/// links) + the object) against `shape`, some touching obstacles, moving a little each step.
double MsPerCollisionPass(const WorldCollisionShape& shape, int* n_manifolds) {
  CollisionFixture fixture(shape);
  btBoxShape hull(btVector3(0.23, 0.29, 0.13));
  btSphereShape link(0.05);
  std::vector<btCollisionObject*> bodies;
  for (int v = 0; v < 4; ++v) {
    const Eigen::Vector3d base(1.0 + 1.2 * v, 0.5, 8.9);  // just above sphere 0
    bodies.push_back(fixture.AddProbe(&hull, base));
    for (int l = 0; l < 4; ++l) {
      bodies.push_back(fixture.AddProbe(&link, base + Eigen::Vector3d(0.3 + 0.1 * l, 0, 0.2)));
    }
  }
  bodies.push_back(fixture.AddProbe(&hull, Eigen::Vector3d(0.0, 0.0, 21.9)));  // on the seabed
  const int steps = 50;
  const auto a = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    for (btCollisionObject* body : bodies) {
      btTransform X = body->getWorldTransform();
      X.getOrigin() += btVector3(0.0, 0.0, (i % 2 == 0) ? 1e-3 : -1e-3);
      body->setWorldTransform(X);
    }
    fixture.world().performDiscreteCollisionDetection();
  }
  const auto b = std::chrono::steady_clock::now();
  *n_manifolds = fixture.world().getDispatcher()->getNumManifolds();
  return 1e3 * std::chrono::duration<double>(b - a).count() / steps;
}

// Cost of collision detection against the world, per layout, for a well and a badly aligned
// seabed. Printed for the record; in an optimised build, fails only when absurd.
TEST(WorldBullet, TimingOfCollisionPass) {
  for (double seabed : {22.03, 23.05}) {
    WorldSpec spec = PaperWorldSpec();
    spec.seabed_depth_m = seabed;
    const World world = World::Rasterize(spec);
    for (WorldCollisionLayout layout :
         {WorldCollisionLayout::kOneBoxPerLeaf, WorldCollisionLayout::kMergedBoxes}) {
      const bool merged = layout == WorldCollisionLayout::kMergedBoxes;
      const auto t0 = std::chrono::steady_clock::now();
      const WorldCollisionShape shape =
          MakeCollisionShape(world, kDefaultWorldCollisionMarginM, layout);
      const auto t1 = std::chrono::steady_clock::now();
      int n_manifolds = 0;
      const double ms = MsPerCollisionPass(shape, &n_manifolds);
      std::printf("[ bullet ] seabed %.2f m, %s: %d children built in %.3f s; collision pass "
                  "with 21 bodies %.3f ms (%d manifolds)\n",
                  seabed, merged ? "merged" : "one box per leaf",
                  shape.compound->getNumChildShapes(),
                  std::chrono::duration<double>(t1 - t0).count(), ms, n_manifolds);
      RecordProperty(std::string("ms_per_pass_") + (merged ? "merged_" : "leaves_") +
                         std::to_string(static_cast<int>(seabed * 100)),
                     std::to_string(ms));
#ifdef NDEBUG
      EXPECT_LT(ms, merged ? 5.0 : 200.0);
#endif
    }
  }
}

}  // namespace
}  // namespace uvms::plant
