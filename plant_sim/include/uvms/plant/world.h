#pragma once

/// @file
/// The static obstacle world of the plant: spheres (the paper's obstacles, sec. III), boxes
/// and a seabed, rasterised into an OctoMap OcTree (or loaded from a .bt file), with the
/// queries the plant needs every physics step: clearance to the nearest obstacle, occupancy,
/// and an altimeter ray.
///
/// Frame W is NED: x north, y east, z down (z is depth) [m]. No clock, no globals, no LCM.
///
/// Geometry of the voxelisation. The world is a set of cubic voxels of edge `resolution_m` on
/// OctoMap's fixed key grid (voxel centres at (k + 1/2) res, k integer). A voxel is occupied
/// iff its centre lies inside (or on) a solid and inside the bounds [min_W, max_W]. The
/// occupied set S_v then satisfies, with h = (sqrt(3)/2) res the half diagonal of a voxel:
///   S eroded by h  subset of  S_v  subset of  S dilated by h       (within the bounds),
/// which bounds every geometric error quoted below.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace octomap {
class OcTree;
}  // namespace octomap

namespace uvms::plant {

/// Default cap of World::Distance [m]: clearances beyond it are reported as the cap.
inline constexpr double kDefaultMaxDistanceM = 10.0;

/// Occupancy probability given to every occupied voxel when rasterising [-]: OctoMap's hit
/// probability, also used as the upper clamping threshold, so every occupied leaf carries the
/// same (clamped) log-odds and pruning can merge them. Well above the 0.5 occupancy threshold.
inline constexpr double kOccupiedProbability = 0.97;

/// A solid ball (closed): the paper's obstacle pi_m = B(p_pi_m, r_pi_m).
struct Sphere {
  /// Centre in W [m].
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  /// Radius [m], finite and > 0.
  double radius_m = 0.0;
};

/// A solid rectangular box (closed), rotated about the vertical only.
struct Box {
  /// Centre in W [m].
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  /// Full edge lengths along the box's own x, y, z axes [m], each finite and > 0.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  /// Yaw of the box's x axis from x_W about +z_W (down; positive turns north toward east)
  /// [rad], finite. The box's z axis is z_W.
  double yaw_rad = 0.0;
};

/// What to rasterise. Validated by ValidateWorldSpec (World::Rasterize calls it).
struct WorldSpec {
  /// Voxel edge length [m], finite and > 0 (e.g. 0.1). OctoMap addresses 2^16 voxels per axis,
  /// i.e. +/- 32768 res about the origin; the bounds must lie within that.
  double resolution_m = 0.1;
  /// Corners of the rasterised region in W [m], min_W < max_W componentwise. Only voxels whose
  /// centres lie inside [min_W, max_W] are ever occupied.
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_W = Eigen::Vector3d::Zero();
  /// Depth of the seabed plane z_W = seabed_depth_m [m], within [min_W.z, max_W.z]; unset =
  /// no seabed. The seabed is solid below the plane: a slab from seabed_depth_m down to
  /// seabed_depth_m + seabed_thickness_m over the whole x/y extent of the bounds (the slab is
  /// not clipped in z by max_W.z). Being a large aligned block, OctoMap pruning merges it into
  /// big cubes.
  std::optional<double> seabed_depth_m;
  /// Thickness of the seabed slab [m], finite and > 0.
  double seabed_thickness_m = 2.0;
  /// Sphere obstacles.
  std::vector<Sphere> spheres;
  /// Box obstacles.
  std::vector<Box> boxes;
  /// Cap of World::Distance [m], finite and > 0.
  double max_distance_m = kDefaultMaxDistanceM;
};

/// Checks every field of `spec`.
/// @throws std::invalid_argument whose message names the item, what is required and what was
///         given, e.g. "world.spheres[2].radius_m: must be > 0 m, got -1". Besides the ranges
///         documented on WorldSpec, every obstacle (and the seabed) must contain at least one
///         voxel centre inside the bounds, or it would silently vanish from the world.
void ValidateWorldSpec(const WorldSpec& spec);

/// One occupied leaf of the (pruned) OcTree: an axis-aligned cube.
struct OccupiedBox {
  /// Centre of the cube in W [m].
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  /// Edge length [m]: resolution * 2^k for a leaf pruned k levels up.
  double edge_m = 0.0;
};

/// An occupancy world with fast geometric queries. Immutable after construction; all queries
/// are const and safe to call from several threads at once. Move-only.
class World {
 public:
  /// Rasterises `spec` (see the file comment for the voxel rule), then calls OctoMap's
  /// updateInnerOccupancy() and prune(). Whole octree cells that lie inside one solid are
  /// inserted as single coarse leaves, so the cost grows with the solids' surface, not their
  /// volume.
  /// @throws std::invalid_argument from ValidateWorldSpec.
  static World Rasterize(const WorldSpec& spec);

  /// Loads an OctoMap binary OcTree (.bt, as written by Save or octomap's tools). Unknown cells
  /// count as free.
  /// @param max_distance_m cap of Distance [m], finite and > 0.
  /// @throws std::runtime_error naming the file and the problem if it is missing, unreadable,
  ///         empty or not a binary OcTree; std::invalid_argument if max_distance_m is bad.
  static World Load(const std::string& bt_path, double max_distance_m = kDefaultMaxDistanceM);

  /// Writes the tree as an OctoMap binary OcTree (.bt).
  /// @throws std::runtime_error naming the file if it cannot be written.
  void Save(const std::string& bt_path) const;

  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World();

  /// The underlying OcTree (pruned; occupied leaves have log-odds at the clamping maximum).
  const octomap::OcTree& tree() const { return *tree_; }

  /// Voxel edge length [m].
  double resolution() const;

  /// Cap of Distance [m].
  double max_distance() const { return max_distance_m_; }

  /// Heap memory held by the world [bytes], an estimate without allocator overhead: the
  /// OcTree (OctoMap's memoryUsage()), the leaf list and the distance index.
  std::size_t MemoryUsageBytes() const;

  /// Every occupied leaf of the pruned tree, in OctoMap's leaf-iterator order. The boxes are
  /// exactly the plant's collision geometry (their faces, MakeCollisionChunks in
  /// world_bullet.h) and the geometry Distance measures.
  const std::vector<OccupiedBox>& OccupiedLeaves() const { return leaves_; }

  /// Euclidean distance from p_W to the surface of the nearest occupied voxel [m]; 0 if p_W is
  /// inside (or on) an occupied voxel; max_distance() if no occupied voxel is nearer.
  ///
  /// Exact (to rounding) with respect to the voxelised world: a branch-and-bound query over a
  /// bounding-volume hierarchy of OccupiedLeaves(). With respect to the solids of a WorldSpec,
  /// |Distance(p) - max(0, d_true(p))| <= (sqrt(3)/2) resolution for spheres of radius >= that
  /// bound, the seabed, and unyawed boxes; <= 1.5 resolution near the edges of yawed boxes.
  /// Cost: a few microseconds (see the timing test in test/physics_world).
  /// @throws std::invalid_argument if p_W is not finite.
  double Distance(const Eigen::Vector3d& p_W) const;
  /// min(cap_m, Distance(p_W)) [m]: the same value where it is below cap_m, found faster
  /// (branch and bound from the cap), e.g. when only a minimum over several points matters.
  /// @throws std::invalid_argument if p_W is not finite.
  double Distance(const Eigen::Vector3d& p_W, double cap_m) const;

  /// Clearance of a sphere (centre c_W [m], radius r_m [m] >= 0): Distance(c_W) - r_m [m].
  /// Negative means the sphere overlaps an obstacle (by at most r_m).
  /// @throws std::invalid_argument if c_W is not finite or r_m is not finite and >= 0.
  double SphereClearance(const Eigen::Vector3d& c_W, double r_m) const;

  /// Altimeter: range [m] along +z_W (down) from p_W to the top face of the first occupied
  /// voxel below (OcTree::castRay, unknown cells treated as free); 0 if p_W is inside an
  /// occupied voxel; nullopt if there is none within max_range_m or p_W is outside the octree.
  /// Within resolution/2 of the true range to a horizontal surface (the voxelised surface of
  /// the seabed lies within resolution/2 of the plane).
  /// @throws std::invalid_argument if p_W is not finite or max_range_m is not finite and > 0.
  std::optional<double> RangeDown(const Eigen::Vector3d& p_W, double max_range_m) const;

  /// Range [m] along the ray origin_W + s dir_W (s >= 0, dir_W normalised internally) to the
  /// first occupied voxel (OcTree::castRay, unknown cells treated as free): the distance at
  /// which the ray enters that voxel's cube; 0 if origin_W is inside an occupied voxel; nullopt
  /// if there is none within max_range_m or origin_W is outside the octree. With respect to the
  /// solids of a WorldSpec the range is within about one voxel diagonal (sqrt(3) resolution)
  /// of the true range, less at steep incidence on the seabed (see the CastRay tests).
  /// The DVL beams use it (plant/sensors/world_ray_cast.h).
  /// @throws std::invalid_argument if origin_W is not finite, dir_W is not finite and nonzero,
  ///         or max_range_m is not finite and > 0.
  std::optional<double> CastRay(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W,
                                double max_range_m) const;

  /// True iff p_W lies in an occupied voxel (false outside the octree or in unknown space).
  /// @throws std::invalid_argument if p_W is not finite.
  bool Occupied(const Eigen::Vector3d& p_W) const;

 private:
  class DistanceIndex;

  World(std::unique_ptr<octomap::OcTree> tree, double max_distance_m);

  std::unique_ptr<octomap::OcTree> tree_;
  double max_distance_m_ = kDefaultMaxDistanceM;
  std::vector<OccupiedBox> leaves_;
  std::unique_ptr<const DistanceIndex> index_;
};

}  // namespace uvms::plant
