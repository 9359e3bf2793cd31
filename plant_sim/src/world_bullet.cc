#include "uvms/plant/world_bullet.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace uvms::plant {
namespace {

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

// The 6 faces of a cube as corner indices (corner i at centre + a (+-1, +-1, +-1), bit 0 of i
// for x, bit 1 for y, bit 2 for z), each listed counter-clockwise seen from outside.
constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                              {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};

void AddCube(const OccupiedBox& leaf, btTriangleMesh* mesh) {
  const double a = 0.5 * leaf.edge_m;
  Eigen::Vector3d v[8];
  for (int i = 0; i < 8; ++i) {
    v[i] = leaf.center_W + a * Eigen::Vector3d((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
  }
  for (const auto& f : kFaces) {
    mesh->addTriangle(ToBt(v[f[0]]), ToBt(v[f[1]]), ToBt(v[f[2]]), false);
    mesh->addTriangle(ToBt(v[f[0]]), ToBt(v[f[2]]), ToBt(v[f[3]]), false);
  }
}

}  // namespace

std::vector<WorldCollisionChunk> MakeCollisionChunks(const World& world, double chunk_m) {
  if (!(chunk_m > 0.0) || !std::isfinite(chunk_m)) {
    throw std::invalid_argument("MakeCollisionChunks: chunk_m = " + std::to_string(chunk_m) +
                                " m must be finite and > 0");
  }
  std::map<std::array<int64_t, 3>, std::unique_ptr<btTriangleMesh>> meshes;  // ordered by key
  for (const auto& leaf : world.OccupiedLeaves()) {
    std::array<int64_t, 3> key;
    for (int i = 0; i < 3; ++i) key[i] = static_cast<int64_t>(std::floor(leaf.center_W(i) / chunk_m));
    auto& mesh = meshes[key];
    if (!mesh) mesh = std::make_unique<btTriangleMesh>(true, false);
    AddCube(leaf, mesh.get());
  }
  std::vector<WorldCollisionChunk> chunks;
  chunks.reserve(meshes.size());
  for (auto& [key, mesh] : meshes) {
    WorldCollisionChunk c;
    c.key = key;
    c.shape = std::make_unique<btBvhTriangleMeshShape>(mesh.get(), true, true);
    c.mesh = std::move(mesh);
    chunks.push_back(std::move(c));
  }
  return chunks;
}

}  // namespace uvms::plant
