#pragma once

/// @file
/// Worlds and helpers shared by the physics_world tests.

#include <cmath>
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <unistd.h>

#include "uvms/plant/world.h"

namespace uvms::plant::test {

/// Half the diagonal of a voxel [m]: the bound of the voxelisation error for spheres and the
/// seabed (see world.h).
inline double HalfDiagonal(double resolution_m) { return 0.5 * std::sqrt(3.0) * resolution_m; }

/// A world like the paper's simulation (sec. IV): three spheres of 1 m radius between the
/// start and the goal, a seabed, 40 x 40 x 25 m of water at 0.1 m. The seabed depth and the
/// sphere centres are deliberately off OctoMap's voxel grid.
inline WorldSpec PaperWorldSpec() {
  WorldSpec spec;
  spec.resolution_m = 0.1;
  spec.min_W = Eigen::Vector3d(-20.0, -20.0, 0.0);
  spec.max_W = Eigen::Vector3d(20.0, 20.0, 25.0);
  spec.seabed_depth_m = 22.03;
  spec.spheres = {Sphere{Eigen::Vector3d(3.02, 0.51, 10.07), 1.0},
                  Sphere{Eigen::Vector3d(6.13, -2.46, 11.0), 1.0},
                  Sphere{Eigen::Vector3d(9.0, 2.0, 9.55), 1.0}};
  return spec;
}

/// A single sphere in a small box of water, no seabed.
inline WorldSpec OneSphereSpec(const Eigen::Vector3d& center_W, double radius_m,
                               double resolution_m = 0.1) {
  WorldSpec spec;
  spec.resolution_m = resolution_m;
  spec.min_W = center_W - Eigen::Vector3d::Constant(radius_m + 5.0);
  spec.max_W = center_W + Eigen::Vector3d::Constant(radius_m + 5.0);
  spec.spheres = {Sphere{center_W, radius_m}};
  return spec;
}

/// A fresh path in the test's temporary directory (unique per process and name).
inline std::string TempPath(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("uvms_world_test_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::filesystem::remove(p);
  return p.string();
}

/// Occupied volume of a world [m^3].
inline double OccupiedVolume(const World& world) {
  double v = 0.0;
  for (const OccupiedBox& b : world.OccupiedLeaves()) v += b.edge_m * b.edge_m * b.edge_m;
  return v;
}

/// Number of finest-resolution voxels in the occupied leaves.
inline long OccupiedVoxelCount(const World& world) {
  long n = 0;
  for (const OccupiedBox& b : world.OccupiedLeaves()) {
    const long k = std::lround(b.edge_m / world.resolution());
    n += k * k * k;
  }
  return n;
}

}  // namespace uvms::plant::test
