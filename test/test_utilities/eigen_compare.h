#pragma once

/// @file
/// CompareMatrices: a gtest predicate for Eigen matrices that prints both sides and the worst
/// entry on failure. Use as EXPECT_TRUE(CompareMatrices(a, b, 1e-9, MatrixCompareType::absolute)).

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace uvms {
namespace test {

enum class MatrixCompareType {
  /// Pass if max_ij |a_ij - b_ij| <= tol.
  absolute,
  /// Pass if max_ij |a_ij - b_ij| <= tol * max(max_ij |a_ij|, max_ij |b_ij|), i.e. relative to
  /// the max-abs-entry norm of the larger matrix (so near-zero entries are not held to a
  /// relative bound of their own). Two all-zero matrices compare equal.
  relative,
};

template <typename DerivedA, typename DerivedB>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<DerivedA>& a,
                                           const Eigen::MatrixBase<DerivedB>& b, double tol,
                                           MatrixCompareType type = MatrixCompareType::absolute) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "size mismatch: " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x"
           << b.cols();
  }
  if (!a.allFinite() || !b.allFinite()) {
    return ::testing::AssertionFailure() << "non-finite entries:\n a =\n"
                                         << a << "\n b =\n"
                                         << b;
  }
  double worst = 0.0;
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      const double d = std::abs(static_cast<double>(a(r, c)) - static_cast<double>(b(r, c)));
      if (d > worst) {
        worst = d;
        wr = r;
        wc = c;
      }
    }
  }
  double bound = tol;
  if (type == MatrixCompareType::relative) {
    const double scale = a.size() == 0 ? 0.0
                                       : std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
    bound = tol * scale;
  }
  if (worst <= bound) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(12);
  os << "matrices differ: worst entry (" << wr << ", " << wc << "): a = " << a(wr, wc)
     << ", b = " << b(wr, wc) << ", |a - b| = " << worst << " > "
     << (type == MatrixCompareType::relative ? "relative bound " : "tolerance ") << bound
     << " (tol = " << tol << ")\n a =\n"
     << a << "\n b =\n"
     << b << "\n a - b =\n"
     << (a - b);
  return ::testing::AssertionFailure() << os.str();
}

/// Passes if every |a_ij - b_ij| <= abs_tol + rel_tol * max_ij |b_ij| (a mixed bound: absolute
/// near zero, relative to the reference's size otherwise). Prints both sides on failure.
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<DerivedA>& a,
                                           const Eigen::MatrixBase<DerivedB>& b, double abs_tol,
                                           double rel_tol) {
  return CompareMatrices(a, b, abs_tol + rel_tol * b.cwiseAbs().maxCoeff(),
                         MatrixCompareType::absolute);
}

}  // namespace test
}  // namespace uvms
