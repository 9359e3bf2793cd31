#include "cover_spheres.h"

#include <algorithm>
#include <cmath>

namespace uvms::plant::internal {

std::vector<CoverSphere> CoverBox(const Eigen::Vector3d& size) {
  const double cell = size.minCoeff();
  std::vector<CoverSphere> out;
  const Eigen::Vector3i n(static_cast<int>(std::ceil(size.x() / cell - 1e-9)),
                          static_cast<int>(std::ceil(size.y() / cell - 1e-9)),
                          static_cast<int>(std::ceil(size.z() / cell - 1e-9)));
  const Eigen::Vector3d step = size.cwiseQuotient(n.cast<double>());
  const double r = 0.5 * step.norm();
  for (int i = 0; i < n.x(); ++i) {
    for (int j = 0; j < n.y(); ++j) {
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d c = -0.5 * size + step.cwiseProduct(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
        out.push_back({c, r});
      }
    }
  }
  return out;
}

std::vector<CoverSphere> CoverCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (2.0 * radius))));
  const double half = 0.5 * len / n;
  std::vector<CoverSphere> out;
  for (int i = 0; i < n; ++i) {
    out.push_back({a + (b - a) * ((i + 0.5) / n), std::sqrt(radius * radius + half * half)});
  }
  return out;
}

}  // namespace uvms::plant::internal
