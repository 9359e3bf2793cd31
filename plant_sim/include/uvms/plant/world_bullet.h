#pragma once

/// @file
/// The OctoMap world as Bullet collision geometry: boxes in one compound shape. Bullet must be
/// the double-precision build (pkg-config bullet-float64).

#ifndef BT_USE_DOUBLE_PRECISION
#error "world_bullet.h needs Bullet's double-precision build (pkg-config bullet-float64)"
#endif

#include <memory>
#include <vector>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>

#include "uvms/plant/world.h"

namespace uvms::plant {

/// Default collision margin of each box [m]. Bullet rounds a box's edges and corners with
/// this radius (its outer extent is unchanged); Bullet's own default, 0.04 m, would round a
/// 0.1 m voxel almost into a sphere.
inline constexpr double kDefaultWorldCollisionMarginM = 0.01;

/// How the occupied leaves become children of the compound.
enum class WorldCollisionLayout {
  /// One box per occupied leaf: children correspond one to one to World::OccupiedLeaves().
  kOneBoxPerLeaf,
  /// Face-adjacent leaves of equal size merged greedily into larger boxes (runs along x, then
  /// y, then z). The same solid with far fewer children. Worth it because Bullet's
  /// btCompoundCollisionAlgorithm walks an array of *all* children for every body whose AABB
  /// overlaps the compound's (two loops per pair per step), even with the AABB tree: on the
  /// paper's world (1.1e4 to 2.5e5 leaves, depending on how the seabed falls on the voxel
  /// grid) that costs 0.6 to 14 ms per collision pass for 21 bodies, against ~0.01 ms merged.
  kMergedBoxes,
};

/// A compound collision shape of the world and the child shapes it points to. The compound
/// does not own its children, so keep this object alive (and in one piece) as long as any
/// btCollisionObject uses `compound`. Moving it keeps every pointer valid.
struct WorldCollisionShape {
  /// One shared box per distinct child size (for kOneBoxPerLeaf: per leaf edge length
  /// resolution * 2^k). Declared before `compound` so that the compound is destroyed first.
  std::vector<std::unique_ptr<btBoxShape>> boxes;
  /// The children, each an axis-aligned box at its centre in W with identity rotation (the
  /// compound's frame is W: give its collision object the identity transform); for
  /// kOneBoxPerLeaf child i is World::OccupiedLeaves()[i]. The dynamic AABB tree is enabled
  /// (and optimised top-down), so a body's contacts are sought only among the children near it.
  std::unique_ptr<btCompoundShape> compound;
};

/// Builds the collision shape of `world`.
/// @param margin_m collision margin of every box [m], finite, > 0 and < resolution / 2.
/// @param layout one child per leaf (default) or merged boxes.
/// @throws std::invalid_argument if margin_m is out of range.
WorldCollisionShape MakeCollisionShape(
    const World& world, double margin_m = kDefaultWorldCollisionMarginM,
    WorldCollisionLayout layout = WorldCollisionLayout::kOneBoxPerLeaf);

}  // namespace uvms::plant
