#pragma once
// Small dense Cholesky solvers for the grasp solve (fixed size 6) and the UVMS mass matrix
// (run-time size 6 + m, m the arm's joints, at most MaxN: BoundedCholesky). Internal to the plant (plant_sim/src).
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

namespace uvms::plant::internal {

// The loops both solvers share, for a size n known at compile time (SmallCholesky, where the
// compiler unrolls them) or at run time (BoundedCholesky); Mat, Vec and Rows are Eigen types
// of that size, the storage of L, 1/L_jj and C right-hand sides stored transposed (C x n).
namespace cholesky {
template <class Mat, class Vec>
void Factor(const Mat& A, int n, Mat* L, Vec* inv_diag) {
  // Column by column; the updates of a column by the earlier ones run down contiguous memory
  // (independent lanes) instead of one dot-product chain per entry.
  for (int j = 0; j < n; ++j) {
    Vec col = A.col(j);
    for (int k = 0; k < j; ++k) {
      const double ljk = (*L)(j, k);
      for (int i = j; i < n; ++i) col(i) -= (*L)(i, k) * ljk;
    }
    const double d = col(j);
    if (!(d > 0.0)) {
      throw std::runtime_error("plant: a mass or constraint matrix is not positive definite (a "
                               "degenerate body or grasp; check the masses and inertias in the config)");
    }
    (*L)(j, j) = std::sqrt(d);
    const double inv = 1.0 / (*L)(j, j);
    (*inv_diag)(j) = inv;
    for (int i = j + 1; i < n; ++i) (*L)(i, j) = col(i) * inv;
  }
}
// y = L^-1 b.
template <class Mat, class Vec>
void Forward(const Mat& L, const Vec& inv_diag, int n, const Vec& b, Vec* y) {
  for (int i = 0; i < n; ++i) {
    double v = b(i);
    for (int k = 0; k < i; ++k) v -= L(i, k) * (*y)(k);
    (*y)(i) = v * inv_diag(i);
  }
}
// x = L^-T y.
template <class Mat, class Vec>
void Back(const Mat& L, const Vec& inv_diag, int n, const Vec& y, Vec* x) {
  for (int i = n - 1; i >= 0; --i) {
    double v = y(i);
    for (int k = i + 1; k < n; ++k) v -= L(k, i) * (*x)(k);
    (*x)(i) = v * inv_diag(i);
  }
}
// (L^-1 B)^T from B^T, C right-hand sides at once (each step updates C independent lanes).
template <int C, class Mat, class Vec, class Rows>
void ForwardT(const Mat& L, const Vec& inv_diag, int n, const Rows& Bt, Rows* Yt) {
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, C, 1> v = Bt.col(i);
    for (int k = 0; k < i; ++k) v -= L(i, k) * Yt->col(k);
    Yt->col(i) = v * inv_diag(i);
  }
}
// (L^-T Y)^T from Y^T.
template <int C, class Mat, class Vec, class Rows>
void BackT(const Mat& L, const Vec& inv_diag, int n, const Rows& Yt, Rows* Xt) {
  for (int i = n - 1; i >= 0; --i) {
    Eigen::Matrix<double, C, 1> v = Yt.col(i);
    for (int k = i + 1; k < n; ++k) v -= L(k, i) * Xt->col(k);
    Xt->col(i) = v * inv_diag(i);
  }
}
}  // namespace cholesky

// Cholesky factorisation A = L L^T of a small symmetric positive definite matrix, with plain
// fixed-size loops that the compiler unrolls (Eigen's LLT calls out-of-line triangular solves
// per right-hand side, which dominated the grasp solve at these sizes).
template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  explicit SmallCholesky(const Matrix& A) { cholesky::Factor(A, N, &L_, &inv_diag_); }
  /// y = L^-1 b.
  Vector ForwardSolve(const Vector& b) const {
    Vector y;
    cholesky::Forward(L_, inv_diag_, N, b, &y);
    return y;
  }
  /// x = L^-T y.
  Vector BackSolve(const Vector& y) const {
    Vector x;
    cholesky::Back(L_, inv_diag_, N, y, &x);
    return x;
  }
  /// x = A^-1 b.
  Vector Solve(const Vector& b) const { return BackSolve(ForwardSolve(b)); }

  // Many right-hand sides at once, stored transposed (C x N, one right-hand side per row), so
  // that each substitution step updates C independent lanes (a column of C contiguous values)
  // instead of C serial dependency chains.
  template <int C>
  using Rows = Eigen::Matrix<double, C, N>;
  /// (L^-1 B)^T from B^T.
  template <int C>
  Rows<C> ForwardSolveT(const Rows<C>& Bt) const {
    Rows<C> Yt;
    cholesky::ForwardT<C>(L_, inv_diag_, N, Bt, &Yt);
    return Yt;
  }
  /// (L^-T Y)^T from Y^T.
  template <int C>
  Rows<C> BackSolveT(const Rows<C>& Yt) const {
    Rows<C> Xt;
    cholesky::BackT<C>(L_, inv_diag_, N, Yt, &Xt);
    return Xt;
  }
  /// A^-1 (symmetric, so its transpose).
  Matrix Inverse() const { return BackSolveT<N>(ForwardSolveT<N>(Matrix::Identity())); }

 private:
  Matrix L_ = Matrix::Zero();
  Vector inv_diag_ = Vector::Zero();
};

// The same factorisation and substitutions for a run-time size n <= MaxN (the UVMS mass matrix,
// 6 + m for an m-joint arm), in inline storage (no allocation).
template <int MaxN>
class BoundedCholesky {
 public:
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxN, MaxN>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1>;
  template <int C>
  using Rows = Eigen::Matrix<double, C, Eigen::Dynamic, 0, C, MaxN>;

  BoundedCholesky() = default;
  explicit BoundedCholesky(const Matrix& A) : n_(static_cast<int>(A.rows())) {
    L_ = Matrix::Zero(n_, n_);
    inv_diag_ = Vector::Zero(n_);
    cholesky::Factor(A, n_, &L_, &inv_diag_);
  }
  int size() const { return n_; }
  /// (A^-1)_jj = |L^-1 e_j|^2: one forward substitution that starts at row j (the rows above
  /// are zero).
  double InverseDiagonal(int j) const {
    std::array<double, MaxN> y{};
    double sum = 0.0;
    for (int i = j; i < n_; ++i) {
      double v = i == j ? 1.0 : 0.0;
      for (int k = j; k < i; ++k) v -= L_(i, k) * y[k];
      y[i] = v * inv_diag_(i);
      sum += y[i] * y[i];
    }
    return sum;
  }
  Vector ForwardSolve(const Vector& b) const {
    Vector y(n_);
    cholesky::Forward(L_, inv_diag_, n_, b, &y);
    return y;
  }
  Vector BackSolve(const Vector& y) const {
    Vector x(n_);
    cholesky::Back(L_, inv_diag_, n_, y, &x);
    return x;
  }
  Vector Solve(const Vector& b) const { return BackSolve(ForwardSolve(b)); }
  /// (L^-1 B)^T from B^T (C x n).
  template <int C>
  Rows<C> ForwardSolveT(const Rows<C>& Bt) const {
    Rows<C> Yt(C, n_);
    cholesky::ForwardT<C>(L_, inv_diag_, n_, Bt, &Yt);
    return Yt;
  }

 private:
  int n_ = 0;
  Matrix L_;
  Vector inv_diag_;
};

}  // namespace uvms::plant::internal
