#pragma once

/// @file
/// gtest helper: compares two Eigen matrices element-wise within an absolute tolerance and,
/// on failure, prints both sides and the largest difference (after Drake's
/// common/test_utilities/eigen_matrix_compare.h).

#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace uvms::plant::test {

template <typename DerivedA, typename DerivedB>
::testing::AssertionResult MatricesNear(const Eigen::MatrixBase<DerivedA>& a,
                                        const Eigen::MatrixBase<DerivedB>& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  double worst = 0.0;
  Eigen::Index worst_r = 0;
  Eigen::Index worst_c = 0;
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      const double d = std::abs(static_cast<double>(a(r, c)) - static_cast<double>(b(r, c)));
      if (!(d <= worst)) {  // also catches NaN
        worst = std::isnan(d) ? INFINITY : d;
        worst_r = r;
        worst_c = c;
      }
    }
  }
  if (worst <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  std::ostringstream out;
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "[", "]");
  out << "max |a - b| = " << worst << " at (" << worst_r << ", " << worst_c
      << ") exceeds tolerance " << tolerance << "\na =\n"
      << a.format(fmt) << "\nb =\n"
      << b.format(fmt);
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace uvms::plant::test
