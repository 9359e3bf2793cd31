#pragma once

/// @file
/// Matrix comparison for the control tests, after Drake's CompareMatrices: the assertion
/// prints both sides and the worst entry when it fails.

#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace uvms {
namespace ctrl {
namespace test {

/// Passes if every |a_ij - b_ij| <= abs_tol + rel_tol * max|b|.
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<DerivedA>& a,
                                           const Eigen::MatrixBase<DerivedB>& b, double abs_tol,
                                           double rel_tol = 0.0) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  const double scale = b.cwiseAbs().maxCoeff();
  const double tol = abs_tol + rel_tol * scale;
  double worst = 0.0;
  Eigen::Index wi = 0, wj = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double d = std::abs(a(i, j) - b(i, j));
      if (!(d <= worst)) {  // also catches NaN
        worst = d;
        wi = i;
        wj = j;
      }
    }
  }
  if (worst <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(12);
  os << "worst |a - b| = " << worst << " at (" << wi << "," << wj << ") exceeds tolerance "
     << tol << "\na =\n" << a << "\nb =\n" << b;
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace test
}  // namespace ctrl
}  // namespace uvms
