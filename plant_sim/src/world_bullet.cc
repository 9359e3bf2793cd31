#include "uvms/plant/world_bullet.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include <BulletCollision/BroadphaseCollision/btDbvt.h>

namespace uvms::plant {
namespace {

/// A box made of n[0] x n[1] x n[2] cubes of edge res * 2^level, whose minimum corner is at
/// lo * (res * 2^level) in W. OctoMap's leaves of one level tile such a grid exactly.
struct GridBox {
  int level;
  std::array<long, 3> lo;
  std::array<long, 3> n;
};

/// Centre of a grid box in W [m].
btVector3 Center(const GridBox& b, double res) {
  const double edge = std::ldexp(res, b.level);
  btVector3 p_W;
  for (int a = 0; a < 3; ++a) {
    p_W[a] = edge * (static_cast<double>(b.lo[a]) + 0.5 * static_cast<double>(b.n[a]));
  }
  return p_W;
}

int LeafLevel(const OccupiedBox& leaf, double res) {
  return static_cast<int>(std::lround(std::log2(leaf.edge_m / res)));
}

GridBox ToGridBox(const OccupiedBox& leaf, double res) {
  const int level = LeafLevel(leaf, res);
  const double edge = std::ldexp(res, level);
  GridBox b{level, {0, 0, 0}, {1, 1, 1}};
  for (int a = 0; a < 3; ++a) b.lo[a] = std::lround((leaf.center_W[a] - 0.5 * edge) / edge);
  return b;
}

/// Greedy merge of one level's unit cubes: runs along x, then equal runs along y, then equal
/// rectangles along z. Every cube ends in exactly one box.
std::vector<GridBox> MergeLevel(int level, std::vector<std::array<long, 3>> cells) {
  using Cell = std::array<long, 3>;
  // Runs along x: sort by (z, y, x).
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
    return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
  });
  std::vector<GridBox> runs;
  for (const Cell& c : cells) {
    if (!runs.empty()) {
      GridBox& r = runs.back();
      if (r.lo[1] == c[1] && r.lo[2] == c[2] && r.lo[0] + r.n[0] == c[0]) {
        ++r.n[0];
        continue;
      }
    }
    runs.push_back(GridBox{level, c, {1, 1, 1}});
  }
  // Equal runs stacked along y: sort by (z, x0, nx, y).
  std::sort(runs.begin(), runs.end(), [](const GridBox& a, const GridBox& b) {
    return std::tie(a.lo[2], a.lo[0], a.n[0], a.lo[1]) <
           std::tie(b.lo[2], b.lo[0], b.n[0], b.lo[1]);
  });
  std::vector<GridBox> rects;
  for (const GridBox& r : runs) {
    if (!rects.empty()) {
      GridBox& q = rects.back();
      if (q.lo[2] == r.lo[2] && q.lo[0] == r.lo[0] && q.n[0] == r.n[0] &&
          q.lo[1] + q.n[1] == r.lo[1]) {
        ++q.n[1];
        continue;
      }
    }
    rects.push_back(r);
  }
  // Equal rectangles stacked along z: sort by (x0, nx, y0, ny, z).
  std::sort(rects.begin(), rects.end(), [](const GridBox& a, const GridBox& b) {
    return std::tie(a.lo[0], a.n[0], a.lo[1], a.n[1], a.lo[2]) <
           std::tie(b.lo[0], b.n[0], b.lo[1], b.n[1], b.lo[2]);
  });
  std::vector<GridBox> boxes;
  for (const GridBox& r : rects) {
    if (!boxes.empty()) {
      GridBox& q = boxes.back();
      if (q.lo[0] == r.lo[0] && q.n[0] == r.n[0] && q.lo[1] == r.lo[1] && q.n[1] == r.n[1] &&
          q.lo[2] + q.n[2] == r.lo[2]) {
        ++q.n[2];
        continue;
      }
    }
    boxes.push_back(r);
  }
  return boxes;
}

std::vector<GridBox> MergeLeaves(const std::vector<OccupiedBox>& leaves, double res) {
  std::map<int, std::vector<std::array<long, 3>>> cells_of_level;
  for (const OccupiedBox& leaf : leaves) {
    const GridBox b = ToGridBox(leaf, res);
    cells_of_level[b.level].push_back(b.lo);
  }
  std::vector<GridBox> merged;
  for (auto& [level, cells] : cells_of_level) {
    const std::vector<GridBox> boxes = MergeLevel(level, std::move(cells));
    merged.insert(merged.end(), boxes.begin(), boxes.end());
  }
  return merged;
}

}  // namespace

WorldCollisionShape MakeCollisionShape(const World& world, double margin_m,
                                       WorldCollisionLayout layout) {
  const double res = world.resolution();
  if (!std::isfinite(margin_m) || !(margin_m > 0.0) || !(margin_m < 0.5 * res)) {
    std::ostringstream os;
    os << "MakeCollisionShape margin_m: must be > 0 m and < resolution / 2 = " << 0.5 * res
       << " m, got " << margin_m;
    throw std::invalid_argument(os.str());
  }
  const std::vector<OccupiedBox>& leaves = world.OccupiedLeaves();
  std::vector<GridBox> grid_boxes;
  std::vector<btVector3> centers_W;  // child centres in W [m]
  if (layout == WorldCollisionLayout::kMergedBoxes) {
    grid_boxes = MergeLeaves(leaves, res);
    for (const GridBox& b : grid_boxes) centers_W.push_back(Center(b, res));
  } else {  // the leaves themselves, at their exact centres
    for (const OccupiedBox& leaf : leaves) {
      grid_boxes.push_back(ToGridBox(leaf, res));
      centers_W.emplace_back(leaf.center_W.x(), leaf.center_W.y(), leaf.center_W.z());
    }
  }

  WorldCollisionShape shape;
  // One shared btBoxShape per distinct (level, nx, ny, nz).
  std::map<std::tuple<int, long, long, long>, btBoxShape*> shape_of_size;
  for (const GridBox& b : grid_boxes) shape_of_size[{b.level, b.n[0], b.n[1], b.n[2]}] = nullptr;
  for (auto& [size, box] : shape_of_size) {
    const double half_edge = 0.5 * std::ldexp(res, std::get<0>(size));
    shape.boxes.push_back(std::make_unique<btBoxShape>(
        btVector3(half_edge * static_cast<double>(std::get<1>(size)),
                  half_edge * static_cast<double>(std::get<2>(size)),
                  half_edge * static_cast<double>(std::get<3>(size)))));
    shape.boxes.back()->setMargin(margin_m);  // keeps the outer half extents
    box = shape.boxes.back().get();
  }

  shape.compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/true,
                                                     static_cast<int>(grid_boxes.size()));
  btTransform X_WC;  // child frame C in W: a translation
  X_WC.setIdentity();
  for (std::size_t i = 0; i < grid_boxes.size(); ++i) {
    const GridBox& b = grid_boxes[i];
    X_WC.setOrigin(centers_W[i]);
    shape.compound->addChildShape(X_WC, shape_of_size.at({b.level, b.n[0], b.n[1], b.n[2]}));
  }
  // The world never changes: rebuild the incrementally grown tree top-down once.
  if (btDbvt* tree = shape.compound->getDynamicAabbTree()) tree->optimizeTopDown();
  return shape;
}

}  // namespace uvms::plant
