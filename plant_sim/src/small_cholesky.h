#pragma once
// Small dense Cholesky solvers for the grasp solve (fixed size 6) and the UVMS mass matrix
// (run-time size 6 + m, m the arm's joints, at most MaxN: BoundedCholesky). Internal to the plant (plant_sim/src).
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

namespace uvms::plant::internal {

// Cholesky factorisation A = L L^T of a small symmetric positive definite matrix, with plain
// fixed-size loops that the compiler unrolls (Eigen's LLT calls out-of-line triangular solves
// per right-hand side, which dominated the grasp solve at these sizes).
template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  explicit SmallCholesky(const Matrix& A) {
    // Column by column; the updates of a column by the earlier ones run down contiguous memory
    // (independent lanes) instead of one dot-product chain per entry.
    for (int j = 0; j < N; ++j) {
      Vector col = A.col(j);
      for (int k = 0; k < j; ++k) {
        const double ljk = L_(j, k);
        for (int i = j; i < N; ++i) col(i) -= L_(i, k) * ljk;
      }
      const double d = col(j);
      if (!(d > 0.0)) {
        throw std::runtime_error("plant: a mass or constraint matrix is not positive definite (a "
                                 "degenerate body or grasp; check the masses and inertias in the config)");
      }
      L_(j, j) = std::sqrt(d);
      const double inv = 1.0 / L_(j, j);
      inv_diag_(j) = inv;
      for (int i = j + 1; i < N; ++i) L_(i, j) = col(i) * inv;
    }
  }
  /// y = L^-1 b.
  Vector ForwardSolve(const Vector& b) const {
    Vector y;
    for (int i = 0; i < N; ++i) {
      double v = b(i);
      for (int k = 0; k < i; ++k) v -= L_(i, k) * y(k);
      y(i) = v * inv_diag_(i);
    }
    return y;
  }
  /// x = L^-T y.
  Vector BackSolve(const Vector& y) const {
    Vector x;
    for (int i = N - 1; i >= 0; --i) {
      double v = y(i);
      for (int k = i + 1; k < N; ++k) v -= L_(k, i) * x(k);
      x(i) = v * inv_diag_(i);
    }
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
    for (int i = 0; i < N; ++i) {
      Eigen::Matrix<double, C, 1> v = Bt.col(i);
      for (int k = 0; k < i; ++k) v -= L_(i, k) * Yt.col(k);
      Yt.col(i) = v * inv_diag_(i);
    }
    return Yt;
  }
  /// (L^-T Y)^T from Y^T.
  template <int C>
  Rows<C> BackSolveT(const Rows<C>& Yt) const {
    Rows<C> Xt;
    for (int i = N - 1; i >= 0; --i) {
      Eigen::Matrix<double, C, 1> v = Yt.col(i);
      for (int k = i + 1; k < N; ++k) v -= L_(k, i) * Xt.col(k);
      Xt.col(i) = v * inv_diag_(i);
    }
    return Xt;
  }
  /// A^-1 (symmetric, so its transpose).
  Matrix Inverse() const { return BackSolveT<N>(ForwardSolveT<N>(Matrix::Identity())); }

 private:
  Matrix L_ = Matrix::Zero();
  Vector inv_diag_ = Vector::Zero();
};

// The same factorisation and substitutions for a run-time size n <= MaxN (the UVMS mass matrix,
// 6 + m for an m-joint arm), in inline storage (no allocation). Same loops, same order of
// operations as SmallCholesky.
template <int MaxN>
class BoundedCholesky {
 public:
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxN, MaxN>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1>;
  template <int C>
  using Rows = Eigen::Matrix<double, C, Eigen::Dynamic, 0, C, MaxN>;

  BoundedCholesky() = default;
  explicit BoundedCholesky(const Matrix& A) : n_(static_cast<int>(A.rows())) {
    const int N = n_;
    L_ = Matrix::Zero(N, N);
    inv_diag_ = Vector::Zero(N);
    for (int j = 0; j < N; ++j) {
      Vector col = A.col(j);
      for (int k = 0; k < j; ++k) {
        const double ljk = L_(j, k);
        for (int i = j; i < N; ++i) col(i) -= L_(i, k) * ljk;
      }
      const double d = col(j);
      if (!(d > 0.0)) {
        throw std::runtime_error("plant: a mass or constraint matrix is not positive definite (a "
                                 "degenerate body or grasp; check the masses and inertias in the config)");
      }
      L_(j, j) = std::sqrt(d);
      const double inv = 1.0 / L_(j, j);
      inv_diag_(j) = inv;
      for (int i = j + 1; i < N; ++i) L_(i, j) = col(i) * inv;
    }
  }
  int size() const { return n_; }
  Vector ForwardSolve(const Vector& b) const {
    Vector y(n_);
    for (int i = 0; i < n_; ++i) {
      double v = b(i);
      for (int k = 0; k < i; ++k) v -= L_(i, k) * y(k);
      y(i) = v * inv_diag_(i);
    }
    return y;
  }
  Vector BackSolve(const Vector& y) const {
    Vector x(n_);
    for (int i = n_ - 1; i >= 0; --i) {
      double v = y(i);
      for (int k = i + 1; k < n_; ++k) v -= L_(k, i) * x(k);
      x(i) = v * inv_diag_(i);
    }
    return x;
  }
  Vector Solve(const Vector& b) const { return BackSolve(ForwardSolve(b)); }
  /// (L^-1 B)^T from B^T (C x n).
  template <int C>
  Rows<C> ForwardSolveT(const Rows<C>& Bt) const {
    Rows<C> Yt(C, n_);
    for (int i = 0; i < n_; ++i) {
      Eigen::Matrix<double, C, 1> v = Bt.col(i);
      for (int k = 0; k < i; ++k) v -= L_(i, k) * Yt.col(k);
      Yt.col(i) = v * inv_diag_(i);
    }
    return Yt;
  }

 private:
  int n_ = 0;
  Matrix L_;
  Vector inv_diag_;
};

}  // namespace uvms::plant::internal
