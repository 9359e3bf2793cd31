/// MakeCollisionChunks: the plant's collision geometry of the world (the occupied leaves'
/// faces as triangle meshes with a BVH, one per cube), and collisions against it in a
/// btCollisionWorld.

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include <btBulletCollisionCommon.h>
#include <gtest/gtest.h>

#include "uvms/plant/world.h"
#include "uvms/plant/world_bullet.h"
#include "world_test_util.h"

static_assert(sizeof(btScalar) == sizeof(double), "Bullet must be the double-precision build");

namespace uvms::plant {
namespace {

using test::PaperWorldSpec;

constexpr double kChunkM = 4.0;  // the plant's (plant_build.cc)

std::array<int64_t, 3> KeyOf(const Eigen::Vector3d& p, double chunk_m) {
  std::array<int64_t, 3> key;
  for (int i = 0; i < 3; ++i) key[i] = static_cast<int64_t>(std::floor(p(i) / chunk_m));
  return key;
}

/// Counts penetrating contact points reported by contactPairTest.
struct PenetrationCounter : btCollisionWorld::ContactResultCallback {
  int n = 0;
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    if (cp.getDistance() < 0.0) ++n;
    return 0.0;
  }
};

/// A collision world holding every chunk as a static object (identity transform: frame W).
class CollisionFixture {
 public:
  explicit CollisionFixture(const std::vector<WorldCollisionChunk>& chunks)
      : dispatcher_(&config_), world_(&dispatcher_, &broadphase_, &config_) {
    for (const auto& c : chunks) {
      obstacles_.push_back(std::make_unique<btCollisionObject>());
      obstacles_.back()->setCollisionShape(c.shape.get());
      obstacles_.back()->setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT);
      world_.addCollisionObject(obstacles_.back().get());
    }
  }
  ~CollisionFixture() {
    if (probe_) world_.removeCollisionObject(probe_.get());
    for (auto& o : obstacles_) world_.removeCollisionObject(o.get());
  }
  /// Penetrating contacts of a sphere of radius r at p_W with any chunk.
  int Contacts(const Eigen::Vector3d& p_W, double r) {
    if (probe_) world_.removeCollisionObject(probe_.get());
    sphere_ = std::make_unique<btSphereShape>(r);
    probe_ = std::make_unique<btCollisionObject>();
    probe_->setCollisionShape(sphere_.get());
    btTransform X;
    X.setIdentity();
    X.setOrigin(btVector3(p_W.x(), p_W.y(), p_W.z()));
    probe_->setWorldTransform(X);
    world_.addCollisionObject(probe_.get());
    world_.updateAabbs();
    int n = 0;
    for (auto& o : obstacles_) {
      PenetrationCounter counter;
      world_.contactPairTest(probe_.get(), o.get(), counter);
      n += counter.n;
    }
    return n;
  }

 private:
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btCollisionWorld world_;
  std::vector<std::unique_ptr<btCollisionObject>> obstacles_;
  std::unique_ptr<btSphereShape> sphere_;
  std::unique_ptr<btCollisionObject> probe_;
};

TEST(WorldBullet, TwelveTrianglesPerLeafInTheChunkOfItsCentre) {
  const World world = World::Rasterize(PaperWorldSpec());
  const std::vector<WorldCollisionChunk> chunks = MakeCollisionChunks(world, kChunkM);
  ASSERT_FALSE(chunks.empty());
  std::map<std::array<int64_t, 3>, int> leaves_per_key;
  for (const OccupiedBox& b : world.OccupiedLeaves()) ++leaves_per_key[KeyOf(b.center_W, kChunkM)];
  ASSERT_EQ(chunks.size(), leaves_per_key.size());
  for (size_t i = 0; i < chunks.size(); ++i) {
    const WorldCollisionChunk& c = chunks[i];
    if (i > 0) {
      EXPECT_LT(chunks[i - 1].key, c.key);  // ordered by key
    }
    ASSERT_NE(c.mesh, nullptr);
    ASSERT_NE(c.shape, nullptr);
    EXPECT_EQ(c.shape->getMeshInterface(), c.mesh.get());
    EXPECT_EQ(c.mesh->getNumTriangles(), 12 * leaves_per_key.at(c.key));
  }
  // Every leaf lies inside its chunk's AABB.
  std::map<std::array<int64_t, 3>, const WorldCollisionChunk*> by_key;
  for (const auto& c : chunks) by_key[c.key] = &c;
  btTransform identity;
  identity.setIdentity();
  for (size_t i = 0; i < world.OccupiedLeaves().size(); i += 53) {
    const OccupiedBox& b = world.OccupiedLeaves()[i];
    btVector3 lo, hi;
    by_key.at(KeyOf(b.center_W, kChunkM))->shape->getAabb(identity, lo, hi);
    for (int a = 0; a < 3; ++a) {
      ASSERT_LE(lo[a], b.center_W(a) - 0.5 * b.edge_m + 1e-9);
      ASSERT_GE(hi[a], b.center_W(a) + 0.5 * b.edge_m - 1e-9);
    }
  }
}

TEST(WorldBullet, SphereTouchingAnObstacleCollidesOneInOpenWaterDoesNot) {
  const World world = World::Rasterize(test::OneSphereSpec(Eigen::Vector3d(0.0, 0.0, 5.0), 1.0));
  const std::vector<WorldCollisionChunk> chunks = MakeCollisionChunks(world, kChunkM);
  CollisionFixture fixture(chunks);
  // A probe overlapping the obstacle's surface, one 0.5 m clear of it, one far away.
  EXPECT_GT(fixture.Contacts(Eigen::Vector3d(1.0, 0.0, 5.0), 0.2), 0);
  EXPECT_EQ(fixture.Contacts(Eigen::Vector3d(1.8, 0.0, 5.0), 0.2), 0);
  EXPECT_EQ(fixture.Contacts(Eigen::Vector3d(-4.0, 3.0, 2.0), 0.2), 0);
}

TEST(WorldBullet, ChunkEdgeIsValidatedAndALargeChunkHoldsEveryLeaf) {
  // All of the world in the positive octant, so that one cube of 1 km holds it.
  const World world = World::Rasterize(test::OneSphereSpec(Eigen::Vector3d(10.0, 10.0, 10.0), 1.0));
  EXPECT_THROW(MakeCollisionChunks(world, 0.0), std::invalid_argument);
  EXPECT_THROW(MakeCollisionChunks(world, -1.0), std::invalid_argument);
  EXPECT_THROW(MakeCollisionChunks(world, std::nan("")), std::invalid_argument);
  const auto one = MakeCollisionChunks(world, 1000.0);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].mesh->getNumTriangles(), static_cast<int>(12 * world.OccupiedLeaves().size()));
}

}  // namespace
}  // namespace uvms::plant
