#include "uvms/plant/world.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <octomap/OcTree.h>

namespace uvms::plant {
namespace {

// ---- messages ----------------------------------------------------------------------------

std::string Fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string Fmt(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

[[noreturn]] void Invalid(const std::string& item, const std::string& requirement,
                          const std::string& got) {
  throw std::invalid_argument(item + ": " + requirement + ", got " + got);
}

void RequireFinite(const std::string& item, double v) {
  if (!std::isfinite(v)) Invalid(item, "must be finite", Fmt(v));
}

void RequireFinite(const std::string& item, const Eigen::Vector3d& v) {
  if (!v.allFinite()) Invalid(item, "must be finite", Fmt(v));
}

void RequirePositive(const std::string& item, double v) {
  RequireFinite(item, v);
  if (!(v > 0.0)) Invalid(item, "must be > 0 m", Fmt(v));
}

constexpr const char* kAxisName[3] = {"x", "y", "z"};

// ---- geometry of the rasterisation -------------------------------------------------------

/// Closed axis-aligned box [lo, hi] in W [m].
struct Aabb {
  Eigen::Vector3d lo;
  Eigen::Vector3d hi;
};

/// How a set of points relates to a solid.
enum class Relation { kOutside, kPartial, kInside };

/// Relation of the closed box `b` to the closed box `region`: kInside iff b is contained in
/// region, kOutside iff they are disjoint.
Relation RelateToAabb(const Aabb& b, const Aabb& region) {
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    if (b.hi[i] < region.lo[i] || b.lo[i] > region.hi[i]) return Relation::kOutside;
    if (b.lo[i] < region.lo[i] || b.hi[i] > region.hi[i]) inside = false;
  }
  return inside ? Relation::kInside : Relation::kPartial;
}

/// Intersection of two relations of one set to two solids (the set vs the solids' common
/// part).
Relation Intersect(Relation a, Relation b) {
  if (a == Relation::kOutside || b == Relation::kOutside) return Relation::kOutside;
  if (a == Relation::kInside && b == Relation::kInside) return Relation::kInside;
  return Relation::kPartial;
}

/// One solid of the WorldSpec, intersected with the region it may occupy (the bounds; for
/// the seabed the slab is its own region). Closed sets.
class Solid {
 public:
  enum class Kind { kSphere, kBox, kSlab };

  static Solid MakeSphere(const Sphere& s, const Aabb& region, std::string name) {
    Solid solid(Kind::kSphere, region, std::move(name));
    solid.center_ = s.center_W;
    solid.radius_ = s.radius_m;
    return solid;
  }

  static Solid MakeBox(const Box& b, const Aabb& region, std::string name) {
    Solid solid(Kind::kBox, region, std::move(name));
    solid.center_ = b.center_W;
    solid.half_ = 0.5 * b.size_m;
    solid.cos_ = std::cos(b.yaw_rad);
    solid.sin_ = std::sin(b.yaw_rad);
    return solid;
  }

  /// The slab is exactly its region.
  static Solid MakeSlab(const Aabb& slab, std::string name) {
    return Solid(Kind::kSlab, slab, std::move(name));
  }

  const std::string& name() const { return name_; }

  /// Relation of the closed box b (the hull of some voxel centres) to this solid. kInside
  /// and kOutside are exact (every point of b is inside / none is); kPartial may be returned
  /// conservatively.
  Relation Classify(const Aabb& b) const {
    const Relation in_region = RelateToAabb(b, region_);
    if (in_region == Relation::kOutside || kind_ == Kind::kSlab) return in_region;
    return Intersect(in_region, kind_ == Kind::kSphere ? ClassifySphere(b) : ClassifyBox(b));
  }

  /// True iff the point p is in the solid.
  bool Contains(const Eigen::Vector3d& p) const {
    for (int i = 0; i < 3; ++i) {
      if (p[i] < region_.lo[i] || p[i] > region_.hi[i]) return false;
    }
    switch (kind_) {
      case Kind::kSlab:
        return true;
      case Kind::kSphere:
        return (p - center_).squaredNorm() <= radius_ * radius_;
      case Kind::kBox: {
        const Eigen::Vector3d p_B = ToBox(p);
        return std::abs(p_B.x()) <= half_.x() && std::abs(p_B.y()) <= half_.y() &&
               std::abs(p_B.z()) <= half_.z();
      }
    }
    return false;
  }

 private:
  Solid(Kind kind, const Aabb& region, std::string name)
      : kind_(kind), region_(region), name_(std::move(name)) {}

  Relation ClassifySphere(const Aabb& b) const {
    double near2 = 0.0;
    double far2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double below = b.lo[i] - center_[i];  // > 0: centre below the box on axis i
      const double above = center_[i] - b.hi[i];  // > 0: centre above the box on axis i
      const double gap = std::max({below, above, 0.0});
      near2 += gap * gap;
      const double reach = std::max(std::abs(b.lo[i] - center_[i]), std::abs(b.hi[i] - center_[i]));
      far2 += reach * reach;
    }
    const double r2 = radius_ * radius_;
    if (near2 > r2) return Relation::kOutside;
    if (far2 <= r2) return Relation::kInside;
    return Relation::kPartial;
  }

  /// Position relative to the centre, in the box's axes.
  Eigen::Vector3d ToBox(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - center_;
    return Eigen::Vector3d(cos_ * d.x() + sin_ * d.y(), -sin_ * d.x() + cos_ * d.y(), d.z());
  }

  Relation ClassifyBox(const Aabb& b) const {
    // Inside: the solid is convex, so b is inside iff its 8 corners are.
    bool all_in = true;
    for (int c = 0; c < 8 && all_in; ++c) {
      const Eigen::Vector3d corner((c & 1) ? b.hi.x() : b.lo.x(), (c & 2) ? b.hi.y() : b.lo.y(),
                                   (c & 4) ? b.hi.z() : b.lo.z());
      const Eigen::Vector3d p_B = ToBox(corner);
      all_in = std::abs(p_B.x()) <= half_.x() && std::abs(p_B.y()) <= half_.y() &&
               std::abs(p_B.z()) <= half_.z();
    }
    if (all_in) return Relation::kInside;
    // Outside: separating axis test. Both boxes have z_W as an axis, so the candidate axes are
    // x_W, y_W, z_W and the box's own x and y axes (edge cross products add no new ones).
    const Eigen::Vector3d mid = 0.5 * (b.lo + b.hi);
    const Eigen::Vector3d half_b = 0.5 * (b.hi - b.lo);
    const double ex = std::abs(cos_) * half_.x() + std::abs(sin_) * half_.y();
    const double ey = std::abs(sin_) * half_.x() + std::abs(cos_) * half_.y();
    const Eigen::Vector3d e(ex, ey, half_.z());
    for (int i = 0; i < 3; ++i) {
      if (std::abs(mid[i] - center_[i]) > e[i] + half_b[i]) return Relation::kOutside;
    }
    const Eigen::Vector3d d_B = ToBox(mid);
    const double rx = std::abs(cos_) * half_b.x() + std::abs(sin_) * half_b.y();
    const double ry = std::abs(sin_) * half_b.x() + std::abs(cos_) * half_b.y();
    if (std::abs(d_B.x()) > half_.x() + rx || std::abs(d_B.y()) > half_.y() + ry) {
      return Relation::kOutside;
    }
    return Relation::kPartial;
  }

  Kind kind_;
  Aabb region_;
  std::string name_;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
  Eigen::Vector3d half_ = Eigen::Vector3d::Zero();
  double cos_ = 1.0;
  double sin_ = 0.0;
};

/// An octree cell all of whose voxel centres are inside one solid: keys [origin, origin +
/// 2^(depth - level)) per axis.
struct FullCell {
  std::array<octomap::key_type, 3> origin;
  unsigned level;  // 0 = root, tree depth = one voxel
};

/// Walks OctoMap's key grid top-down, cell by cell, and lists the maximal cells that are
/// inside a solid. Cost: proportional to the number of cells cut by a solid's surface.
class Rasterizer {
 public:
  Rasterizer(const octomap::OcTree& tree, const std::vector<Solid>& solids)
      : tree_(tree), solids_(solids), depth_(tree.getTreeDepth()) {}

  /// Calls emit(cell) for every maximal full cell of the union of `active` solids (indices
  /// into solids), in depth-first order; stops early when emit returns false. Returns false
  /// iff stopped.
  template <class Emit>
  bool Visit(const std::vector<std::size_t>& active, Emit&& emit) const {
    return VisitCell(active, 0, {0, 0, 0}, emit);
  }

 private:
  /// Hull of the voxel centres of the cell.
  Aabb CentreHull(unsigned level, const std::array<unsigned, 3>& origin) const {
    const unsigned span = (1u << (depth_ - level)) - 1u;
    Aabb b;
    for (int i = 0; i < 3; ++i) {
      b.lo[i] = tree_.keyToCoord(static_cast<octomap::key_type>(origin[i]));
      b.hi[i] = tree_.keyToCoord(static_cast<octomap::key_type>(origin[i] + span));
    }
    return b;
  }

  template <class Emit>
  bool VisitCell(const std::vector<std::size_t>& active, unsigned level,
                 const std::array<unsigned, 3>& origin, Emit& emit) const {
    const FullCell cell{{static_cast<octomap::key_type>(origin[0]),
                         static_cast<octomap::key_type>(origin[1]),
                         static_cast<octomap::key_type>(origin[2])},
                        level};
    const Aabb hull = CentreHull(level, origin);
    if (level == depth_) {  // one voxel: decide on its centre
      for (std::size_t s : active) {
        if (solids_[s].Contains(hull.lo)) return emit(cell);
      }
      return true;
    }
    std::vector<std::size_t> partial;
    for (std::size_t s : active) {
      const Relation r = solids_[s].Classify(hull);
      if (r == Relation::kInside) return emit(cell);
      if (r == Relation::kPartial) partial.push_back(s);
    }
    if (partial.empty()) return true;
    const unsigned half = 1u << (depth_ - level - 1);
    for (unsigned child = 0; child < 8; ++child) {  // OctoMap's child order: bit i <-> axis i
      const std::array<unsigned, 3> o{origin[0] + ((child & 1u) ? half : 0u),
                                      origin[1] + ((child & 2u) ? half : 0u),
                                      origin[2] + ((child & 4u) ? half : 0u)};
      if (!VisitCell(partial, level + 1, o, emit)) return false;
    }
    return true;
  }

  const octomap::OcTree& tree_;
  const std::vector<Solid>& solids_;
  unsigned depth_;
};

/// The node at `level` (0 = root) on the path to `key`; every node on the way must exist.
octomap::OcTreeNode* NodeOnPath(octomap::OcTree& tree, const octomap::OcTreeKey& key,
                                unsigned level) {
  octomap::OcTreeNode* node = tree.getRoot();
  const unsigned depth = tree.getTreeDepth();
  for (unsigned l = 0; l < level; ++l) {
    node = tree.getNodeChild(node, octomap::computeChildIdx(key, static_cast<int>(depth - 1 - l)));
  }
  return node;
}

/// Inserts a full cell as one leaf (a coarse leaf for level < tree depth: exactly what
/// prune() would make of its voxels). Cells must be disjoint. Public OcTree API only, so the
/// tree's node count stays right.
void InsertFullCell(octomap::OcTree& tree, const FullCell& cell, float log_odds) {
  const octomap::OcTreeKey key(cell.origin[0], cell.origin[1], cell.origin[2]);
  const unsigned depth = tree.getTreeDepth();
  if (tree.getRoot() == nullptr) {
    // OctoMap makes its root only through an update. Set the cell's first voxel (which builds
    // the path root -> voxel), then collapse that path up to the cell's level: give each
    // node's parent its seven missing children, all equal, and prune it.
    tree.setNodeValue(key, log_odds, /*lazy_eval=*/true);
    for (unsigned level = depth; level > cell.level; --level) {
      octomap::OcTreeNode* parent = NodeOnPath(tree, key, level - 1);
      for (unsigned i = 0; i < 8; ++i) {
        if (!tree.nodeChildExists(parent, i)) tree.createNodeChild(parent, i)->setLogOdds(log_odds);
      }
      tree.pruneNode(parent);
    }
    return;
  }
  octomap::OcTreeNode* node = tree.getRoot();
  for (unsigned level = 0; level < cell.level; ++level) {
    const unsigned idx = octomap::computeChildIdx(key, static_cast<int>(depth - 1 - level));
    node = tree.nodeChildExists(node, idx) ? tree.getNodeChild(node, idx)
                                           : tree.createNodeChild(node, idx);
  }
  node->setLogOdds(log_odds);
}

/// Everything Rasterize needs, validated.
struct RasterPlan {
  std::unique_ptr<octomap::OcTree> tree;
  std::vector<Solid> solids;
};

std::unique_ptr<octomap::OcTree> MakeTree(double resolution_m) {
  auto tree = std::make_unique<octomap::OcTree>(resolution_m);
  tree->setProbHit(kOccupiedProbability);
  tree->setClampingThresMax(kOccupiedProbability);
  return tree;
}

/// Checks that coordinate v of `item` is addressable by the tree.
void RequireAddressable(const octomap::OcTree& tree, const std::string& item, double v) {
  octomap::key_type key;
  if (!tree.coordToKeyChecked(v, key)) {
    // OctoMap's keys span 2^depth voxels, half on either side of the origin.
    const int half_span_log2 = static_cast<int>(tree.getTreeDepth()) - 1;
    const double extent = std::ldexp(tree.getResolution(), half_span_log2);
    Invalid(item,
            "must lie within OctoMap's addressable range [" + Fmt(-extent) + ", " + Fmt(extent) +
                ") m at resolution " + Fmt(tree.getResolution()) +
                " m (coarsen world.resolution_m or shrink the bounds)",
            Fmt(v));
  }
}

RasterPlan MakePlan(const WorldSpec& spec) {
  RequirePositive("world.resolution_m", spec.resolution_m);
  RequireFinite("world.min_W", spec.min_W);
  RequireFinite("world.max_W", spec.max_W);
  RequirePositive("world.max_distance_m", spec.max_distance_m);
  RequirePositive("world.seabed_thickness_m", spec.seabed_thickness_m);

  RasterPlan plan;
  plan.tree = MakeTree(spec.resolution_m);
  const octomap::OcTree& tree = *plan.tree;
  for (int i = 0; i < 3; ++i) {
    const std::string axis = kAxisName[i];
    if (!(spec.max_W[i] > spec.min_W[i])) {
      Invalid("world.max_W." + axis,
              "must be > world.min_W." + axis + " = " + Fmt(spec.min_W[i]) + " m",
              Fmt(spec.max_W[i]));
    }
    RequireAddressable(tree, "world.min_W." + axis, spec.min_W[i]);
    RequireAddressable(tree, "world.max_W." + axis, spec.max_W[i]);
  }
  const Aabb bounds{spec.min_W, spec.max_W};

  if (spec.seabed_depth_m) {
    const double depth = *spec.seabed_depth_m;
    RequireFinite("world.seabed_depth_m", depth);
    if (depth < spec.min_W.z() || depth > spec.max_W.z()) {
      Invalid("world.seabed_depth_m",
              "must lie within [world.min_W.z, world.max_W.z] = [" + Fmt(spec.min_W.z()) + ", " +
                  Fmt(spec.max_W.z()) + "] m",
              Fmt(depth));
    }
    const double bottom = depth + spec.seabed_thickness_m;
    RequireAddressable(tree, "world.seabed_depth_m + world.seabed_thickness_m", bottom);
    Aabb slab = bounds;
    slab.lo.z() = depth;
    slab.hi.z() = bottom;
    plan.solids.push_back(Solid::MakeSlab(slab, "world.seabed_depth_m"));
  }
  for (std::size_t k = 0; k < spec.spheres.size(); ++k) {
    const std::string item = "world.spheres[" + std::to_string(k) + "]";
    RequireFinite(item + ".center_W", spec.spheres[k].center_W);
    RequirePositive(item + ".radius_m", spec.spheres[k].radius_m);
    plan.solids.push_back(Solid::MakeSphere(spec.spheres[k], bounds, item));
  }
  for (std::size_t k = 0; k < spec.boxes.size(); ++k) {
    const std::string item = "world.boxes[" + std::to_string(k) + "]";
    const Box& b = spec.boxes[k];
    RequireFinite(item + ".center_W", b.center_W);
    RequireFinite(item + ".size_m", b.size_m);
    if (!(b.size_m.minCoeff() > 0.0)) {
      Invalid(item + ".size_m", "every edge must be > 0 m", Fmt(b.size_m));
    }
    RequireFinite(item + ".yaw_rad", b.yaw_rad);
    plan.solids.push_back(Solid::MakeBox(b, bounds, item));
  }

  // Every solid must own at least one voxel centre, or it silently vanishes.
  const Rasterizer rasterizer(tree, plan.solids);
  for (std::size_t s = 0; s < plan.solids.size(); ++s) {
    bool found = false;
    rasterizer.Visit({s}, [&found](const FullCell&) {
      found = true;
      return false;
    });
    if (!found) {
      throw std::invalid_argument(
          plan.solids[s].name() + ": contains no voxel centre inside the bounds " +
          Fmt(spec.min_W) + " .. " + Fmt(spec.max_W) + " m at resolution " +
          Fmt(spec.resolution_m) +
          " m, so it would vanish from the world: enlarge it, refine world.resolution_m or move "
          "it inside the bounds");
    }
  }
  return plan;
}

}  // namespace

void ValidateWorldSpec(const WorldSpec& spec) { (void)MakePlan(spec); }

// ---- distance index ----------------------------------------------------------------------

/// A bounding-volume hierarchy over the occupied leaves (axis-aligned cubes), for exact
/// nearest-box distance queries by branch and bound: median splits on the longest axis, at
/// most 4 boxes per leaf node, nearer child first, subtrees pruned when their box is farther
/// than the best distance so far (initially the cap).
///
/// Choice. The alternative, DynamicEDTOctomap (dynamicEDT3D), keeps a dense grid of 24-byte
/// cells (plus a bool grid) over the whole bounding box: 40 x 40 x 25 m at 0.1 m is 4e7 cells,
/// about 1 GB, and ~12 s to build (measured 0.3 us per cell); and it gives the distance
/// between the centre of the query's voxel and the nearest occupied voxel centre, so after
/// subtracting half a voxel its error still spans [-h, +(sqrt(3) - 1/2) res] (h = half
/// diagonal; see the cross-check test). This index holds ~100 bytes per occupied *leaf*
/// (1e4 - 2.5e5 leaves for the paper's world, depending on how the seabed falls on the grid),
/// builds in milliseconds, answers in 1 - 3 us, and is exact (to rounding) with respect to the
/// voxels, which are the very boxes Bullet collides with. Its only error is the voxelisation
/// itself (<= h for spheres and the seabed; world.h).
class World::DistanceIndex {
 public:
  explicit DistanceIndex(const std::vector<OccupiedBox>& leaves) {
    if (leaves.empty()) return;
    std::vector<std::uint32_t> order(leaves.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    nodes_.reserve(2 * leaves.size() / kLeafSize + 2);
    Build(leaves, order, 0, static_cast<std::uint32_t>(order.size()));
    prims_.reserve(leaves.size());
    for (std::uint32_t i : order) {
      const double h = 0.5 * leaves[i].edge_m;
      Box3 b;
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = leaves[i].center_W[a] - h;
        b.hi[a] = leaves[i].center_W[a] + h;
      }
      prims_.push_back(b);
    }
  }

  /// min(cap2, squared distance from p to the nearest box) [m^2].
  double SquaredDistance(const Eigen::Vector3d& p, double cap2) const {
    if (nodes_.empty()) return cap2;
    const double q[3] = {p.x(), p.y(), p.z()};
    double best2 = cap2;
    struct Entry {
      std::uint32_t node;
      double d2;
    };
    // Balanced median splits: depth <= log2(#leaves) + 1 < 40; one pending entry per level.
    std::array<Entry, 64> stack;
    std::size_t top = 0;
    std::uint32_t current = 0;
    double current_d2 = BoxD2(nodes_[0].box, q);
    while (true) {
      if (current_d2 < best2) {
        const Node& n = nodes_[current];
        if (n.count > 0) {
          for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
            best2 = std::min(best2, BoxD2(prims_[i], q));
          }
          if (best2 == 0.0) return 0.0;
        } else {
          std::uint32_t near = current + 1;
          std::uint32_t far = n.first;
          double near_d2 = BoxD2(nodes_[near].box, q);
          double far_d2 = BoxD2(nodes_[far].box, q);
          if (far_d2 < near_d2) {
            std::swap(near, far);
            std::swap(near_d2, far_d2);
          }
          if (far_d2 < best2) stack[top++] = {far, far_d2};
          current = near;
          current_d2 = near_d2;
          continue;
        }
      }
      if (top == 0) break;
      --top;
      current = stack[top].node;
      current_d2 = stack[top].d2;
    }
    return best2;
  }

  std::size_t MemoryUsageBytes() const {
    return nodes_.capacity() * sizeof(Node) + prims_.capacity() * sizeof(Box3);
  }

 private:
  static constexpr std::uint32_t kLeafSize = 4;

  struct Box3 {
    double lo[3];
    double hi[3];
  };
  /// count > 0: leaf holding prims_[first, first + count). count == 0: inner node whose
  /// children are nodes_[this + 1] and nodes_[first].
  struct Node {
    Box3 box;
    std::uint32_t first;
    std::uint32_t count;
  };

  static double BoxD2(const Box3& b, const double q[3]) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = std::max({b.lo[a] - q[a], q[a] - b.hi[a], 0.0});
      d2 += d * d;
    }
    return d2;
  }

  /// Builds the subtree over order[begin, end) and returns its node index.
  std::uint32_t Build(const std::vector<OccupiedBox>& leaves, std::vector<std::uint32_t>& order,
                      std::uint32_t begin, std::uint32_t end) {
    const std::uint32_t index = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back(Node{});
    Box3 box;
    Eigen::Vector3d c_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d c_hi = -c_lo;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::numeric_limits<double>::infinity();
      box.hi[a] = -std::numeric_limits<double>::infinity();
    }
    for (std::uint32_t i = begin; i < end; ++i) {
      const OccupiedBox& leaf = leaves[order[i]];
      const double h = 0.5 * leaf.edge_m;
      for (int a = 0; a < 3; ++a) {
        box.lo[a] = std::min(box.lo[a], leaf.center_W[a] - h);
        box.hi[a] = std::max(box.hi[a], leaf.center_W[a] + h);
      }
      c_lo = c_lo.cwiseMin(leaf.center_W);
      c_hi = c_hi.cwiseMax(leaf.center_W);
    }
    nodes_[index].box = box;
    if (end - begin <= kLeafSize) {
      nodes_[index].first = begin;
      nodes_[index].count = end - begin;
      return index;
    }
    int axis = 0;
    (c_hi - c_lo).maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&leaves, axis](std::uint32_t a, std::uint32_t b) {
                       return leaves[a].center_W[axis] < leaves[b].center_W[axis];
                     });
    Build(leaves, order, begin, mid);  // lands at index + 1
    const std::uint32_t right = Build(leaves, order, mid, end);
    nodes_[index].first = right;
    nodes_[index].count = 0;
    return index;
  }

  std::vector<Node> nodes_;
  std::vector<Box3> prims_;
};

// ---- World -------------------------------------------------------------------------------

World::World(std::unique_ptr<octomap::OcTree> tree, double max_distance_m)
    : tree_(std::move(tree)), max_distance_m_(max_distance_m) {
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey key = it.getKey();
    const unsigned depth = it.getDepth();
    leaves_.push_back(OccupiedBox{Eigen::Vector3d(tree_->keyToCoord(key[0], depth),
                                                  tree_->keyToCoord(key[1], depth),
                                                  tree_->keyToCoord(key[2], depth)),
                                  it.getSize()});
  }
  index_ = std::make_unique<const DistanceIndex>(leaves_);
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

World World::Rasterize(const WorldSpec& spec) {
  RasterPlan plan = MakePlan(spec);
  octomap::OcTree& tree = *plan.tree;
  const float occupied = tree.getClampingThresMaxLog();
  std::vector<std::size_t> all(plan.solids.size());
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = s;
  const Rasterizer rasterizer(tree, plan.solids);
  rasterizer.Visit(all, [&tree, occupied](const FullCell& cell) {
    InsertFullCell(tree, cell, occupied);
    return true;
  });
  tree.updateInnerOccupancy();
  tree.prune();
  return World(std::move(plan.tree), spec.max_distance_m);
}

World World::Load(const std::string& bt_path, double max_distance_m) {
  RequirePositive("World::Load max_distance_m", max_distance_m);
  const std::string where = "world file '" + bt_path + "'";
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(bt_path, ec);
  if (!std::filesystem::exists(status)) {
    throw std::runtime_error(where + ": does not exist" + (ec ? " (" + ec.message() + ")" : ""));
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw std::runtime_error(where + ": is not a regular file");
  }
  const auto size = std::filesystem::file_size(bt_path, ec);
  if (ec) throw std::runtime_error(where + ": cannot read its size (" + ec.message() + ")");
  if (size == 0) throw std::runtime_error(where + ": is empty (0 bytes), expected an OctoMap .bt");
  std::ifstream in(bt_path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(where + ": cannot be opened for reading (" +
                             std::strerror(errno) + ")");
  }
  auto tree = MakeTree(0.1);  // readBinary replaces the resolution with the file's
  if (!tree->readBinary(in)) {
    throw std::runtime_error(where +
                             ": is not a valid OctoMap binary OcTree (.bt) file (header or node "
                             "count wrong; octomap's own message is on stderr)");
  }
  if (!(tree->getResolution() > 0.0) || !std::isfinite(tree->getResolution())) {
    throw std::runtime_error(where + ": has an invalid resolution " + Fmt(tree->getResolution()));
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return World(std::move(tree), max_distance_m);
}

void World::Save(const std::string& bt_path) const {
  const std::string where = "world file '" + bt_path + "'";
  std::ofstream out(bt_path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw std::runtime_error(where + ": cannot be opened for writing (" +
                             std::strerror(errno) + ")");
  }
  if (!tree_->writeBinaryConst(out)) {
    throw std::runtime_error(where + ": octomap writeBinary failed");
  }
  out.close();
  if (out.fail()) throw std::runtime_error(where + ": write failed (disk full?)");
}

double World::resolution() const { return tree_->getResolution(); }

std::size_t World::MemoryUsageBytes() const {
  return tree_->memoryUsage() + leaves_.capacity() * sizeof(OccupiedBox) +
         index_->MemoryUsageBytes();
}

double World::Distance(const Eigen::Vector3d& p_W) const { return Distance(p_W, max_distance_m_); }

double World::Distance(const Eigen::Vector3d& p_W, double cap_m) const {
  if (!p_W.allFinite()) Invalid("World::Distance p_W", "must be finite", Fmt(p_W));
  const double cap = std::max(0.0, std::min(cap_m, max_distance_m_));
  return std::min(cap, std::sqrt(index_->SquaredDistance(p_W, cap * cap)));
}

double World::SphereClearance(const Eigen::Vector3d& c_W, double r_m) const {
  RequireFinite("World::SphereClearance r_m", r_m);
  if (!(r_m >= 0.0)) Invalid("World::SphereClearance r_m", "must be >= 0 m", Fmt(r_m));
  return Distance(c_W) - r_m;
}

std::optional<double> World::RangeDown(const Eigen::Vector3d& p_W, double max_range_m) const {
  if (!p_W.allFinite()) Invalid("World::RangeDown p_W", "must be finite", Fmt(p_W));
  RequirePositive("World::RangeDown max_range_m", max_range_m);
  octomap::OcTreeKey start;
  if (!tree_->coordToKeyChecked(p_W.x(), p_W.y(), p_W.z(), start)) return std::nullopt;
  const double res = tree_->getResolution();
  // castRay stops when a voxel *centre* passes its range; ask for half a voxel more so a top
  // face within max_range_m is not missed, but stay inside the octree (castRay warns on the
  // border).
  const double last_centre_z = tree_->keyToCoord(std::numeric_limits<octomap::key_type>::max());
  const double ray_range = std::min(max_range_m + res, last_centre_z - p_W.z());
  if (!(ray_range > 0.0)) {
    if (Occupied(p_W)) return 0.0;
    return std::nullopt;
  }
  const octomap::point3d origin(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                                static_cast<float>(p_W.z()));
  octomap::point3d end;
  if (!tree_->castRay(origin, octomap::point3d(0.0f, 0.0f, 1.0f), end,
                      /*ignoreUnknownCells=*/true, ray_range)) {
    return std::nullopt;
  }
  const octomap::key_type end_key = tree_->coordToKey(static_cast<double>(end.z()));
  const double top_z = tree_->keyToCoord(end_key) - 0.5 * res;
  const double range = std::max(0.0, top_z - p_W.z());
  if (range > max_range_m) return std::nullopt;
  return range;
}

std::optional<double> World::CastRay(const Eigen::Vector3d& origin_W,
                                     const Eigen::Vector3d& dir_W, double max_range_m) const {
  if (!origin_W.allFinite()) Invalid("World::CastRay origin_W", "must be finite", Fmt(origin_W));
  if (!dir_W.allFinite() || !(dir_W.norm() > 0.0)) {
    Invalid("World::CastRay dir_W", "must be finite and nonzero", Fmt(dir_W));
  }
  RequirePositive("World::CastRay max_range_m", max_range_m);
  octomap::OcTreeKey start;
  if (!tree_->coordToKeyChecked(origin_W.x(), origin_W.y(), origin_W.z(), start)) {
    return std::nullopt;
  }
  if (Occupied(origin_W)) return 0.0;
  const Eigen::Vector3d d = dir_W.normalized();
  const double res = tree_->getResolution();
  // castRay stops when a voxel *centre* is farther than its range: ask for a voxel diagonal
  // more so that a cube entered within max_range_m is not missed, but keep the ray's voxel
  // centres inside the octree (the keys would wrap around at its border).
  const double first_centre = tree_->keyToCoord(static_cast<octomap::key_type>(0));
  const double last_centre = tree_->keyToCoord(std::numeric_limits<octomap::key_type>::max());
  double ray_range = max_range_m + std::sqrt(3.0) * res;
  for (int i = 0; i < 3; ++i) {
    if (d(i) > 0.0) ray_range = std::min(ray_range, (last_centre - origin_W(i)) / d(i));
    if (d(i) < 0.0) ray_range = std::min(ray_range, (first_centre - origin_W(i)) / d(i));
  }
  if (!(ray_range > 0.0)) return std::nullopt;
  const octomap::point3d origin(static_cast<float>(origin_W.x()), static_cast<float>(origin_W.y()),
                                static_cast<float>(origin_W.z()));
  const octomap::point3d direction(static_cast<float>(d.x()), static_cast<float>(d.y()),
                                   static_cast<float>(d.z()));
  octomap::point3d end;
  if (!tree_->castRay(origin, direction, end, /*ignoreUnknownCells=*/true, ray_range)) {
    return std::nullopt;
  }
  // Entry distance into the hit voxel's cube (slab method on the finest-resolution voxel).
  const octomap::OcTreeKey end_key = tree_->coordToKey(end);
  double s_enter = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (d(i) == 0.0) continue;
    const double c = tree_->keyToCoord(end_key[static_cast<unsigned>(i)]);
    const double s1 = (c - 0.5 * res - origin_W(i)) / d(i);
    const double s2 = (c + 0.5 * res - origin_W(i)) / d(i);
    s_enter = std::max(s_enter, std::min(s1, s2));
  }
  if (s_enter > max_range_m) return std::nullopt;
  return s_enter;
}

bool World::Occupied(const Eigen::Vector3d& p_W) const {
  if (!p_W.allFinite()) Invalid("World::Occupied p_W", "must be finite", Fmt(p_W));
  octomap::OcTreeKey key;
  if (!tree_->coordToKeyChecked(p_W.x(), p_W.y(), p_W.z(), key)) return false;
  const octomap::OcTreeNode* node = tree_->search(key);
  return node != nullptr && tree_->isNodeOccupied(node);
}

}  // namespace uvms::plant
