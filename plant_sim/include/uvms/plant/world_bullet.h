#pragma once

/// @file
/// The OctoMap world as Bullet collision geometry, as the plant uses it: the faces of the
/// occupied leaves (World::OccupiedLeaves()) as static triangle meshes with a BVH, one mesh per
/// cube of `chunk_m` (a leaf belongs to the cube of its centre). The broadphase then pairs a
/// body only with the chunks its AABB overlaps (usually none), and within a chunk the BVH finds
/// the triangles near it. (A compound of 10^4 boxes costs O(children) per body and step in
/// btCompoundCollisionAlgorithm; one mesh spanning the whole world overlaps every body's AABB:
/// a narrow-phase query per body and step.) Bullet must be the double-precision build
/// (pkg-config bullet-float64).

#ifndef BT_USE_DOUBLE_PRECISION
#error "world_bullet.h needs Bullet's double-precision build (pkg-config bullet-float64)"
#endif

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>

#include "uvms/plant/world.h"

namespace uvms::plant {

/// One cube of the world's collision geometry. The shape points into the mesh: keep both
/// alive (and the chunk in one piece) as long as a btCollisionObject uses `shape`; moving the
/// chunk keeps the pointers valid.
struct WorldCollisionChunk {
  /// floor(leaf centre / chunk_m) per axis, the same for every leaf of the chunk.
  std::array<int64_t, 3> key{};
  /// Two triangles per face of each leaf (12 per leaf), in W. Declared before `shape` so that
  /// the shape is destroyed first.
  std::unique_ptr<btTriangleMesh> mesh;
  /// The mesh with its BVH (quantized AABB compression); its frame is W: give its collision
  /// object the identity transform.
  std::unique_ptr<btBvhTriangleMeshShape> shape;
};

/// The world's collision chunks, ordered by key (deterministic: the order in which the plant
/// adds them to Bullet's world). No chunk for a world without occupied leaves.
/// @param chunk_m edge of the cubes [m], finite and > 0 (a broadphase granularity only).
/// @throws std::invalid_argument if chunk_m is out of range.
std::vector<WorldCollisionChunk> MakeCollisionChunks(const World& world, double chunk_m);

}  // namespace uvms::plant
