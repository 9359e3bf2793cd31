#pragma once
// Spheres that cover a body, for the clearance queries against the world (Plant::Impl::
// Clearance): every point of the body lies in one of them, so the smallest clearance of the
// spheres is a lower bound of the body's. Internal to the plant (plant_sim/src).
#include <vector>

#include <Eigen/Core>

namespace uvms::plant::internal {

/// One sphere: centre in the body's (COM) frame [m], radius [m].
struct CoverSphere {
  Eigen::Vector3d c_B;
  double r;
};

/// A box of edge lengths `size` [m] centred at the origin, cut into near-cubic cells of the
/// smallest edge; one sphere around each cell.
std::vector<CoverSphere> CoverBox(const Eigen::Vector3d& size);

/// A capsule of radius `radius` [m] around the segment a-b [m]: spheres centred on the
/// segment, at most 2 radius apart.
std::vector<CoverSphere> CoverCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius);

}  // namespace uvms::plant::internal
