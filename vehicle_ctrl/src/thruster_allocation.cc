#include "uvms/ctrl/thruster_allocation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "error_text.h"

namespace uvms {
namespace ctrl {
namespace {

using detail::Num;

// A thrust or constraint value counts as within a limit L if it exceeds it by at most
// kFeasibilityTolerance * (1 + |L|) [N]; results are clamped to the exact limits afterwards.
constexpr double kFeasibilityTolerance = 1e-9;
// Pivot threshold (relative to the largest pivot) below which an active-set or vertex
// subsystem counts as singular and is skipped [-].
constexpr double kPivotThreshold = 1e-10;
// Two LP objective values (scales) closer than this are a tie [-].
constexpr double kScaleTie = 1e-12;
// An LP optimum s* >= 1 - kScaleSnap is taken as s* = 1 (the request is feasible) [-].
constexpr double kScaleSnap = 1e-9;
// A heuristic re-solve "reproduces" w if |B t - w| <= kExactTolerance * (1 + |w|).
constexpr double kExactTolerance = 1e-9;

[[noreturn]] void ThrowThruster(int i, const std::string& field, const std::string& what) {
  throw std::invalid_argument("ThrusterAllocation: thruster " + std::to_string(i) + " " +
                              field + " " + what + "; fix thrusters.layout[" +
                              std::to_string(i) + "] in the vehicle config.");
}

// Calls f(idx) for every k-subset idx (ascending) of {0..n-1}, in lexicographic order
// (deterministic). k = 0 calls f once with an empty subset.
template <typename F>
void ForEachCombination(int n, int k, F&& f) {
  if (k < 0 || k > n) return;
  std::vector<int> idx(static_cast<size_t>(k));
  for (int i = 0; i < k; ++i) idx[static_cast<size_t>(i)] = i;
  while (true) {
    f(idx);
    int i = k - 1;
    while (i >= 0 && idx[static_cast<size_t>(i)] == n - k + i) --i;
    if (i < 0) return;
    ++idx[static_cast<size_t>(i)];
    for (int j = i + 1; j < k; ++j) {
      idx[static_cast<size_t>(j)] = idx[static_cast<size_t>(j - 1)] + 1;
    }
  }
}

// True iff A y <= b_tol (row-wise; b_tol = b + tol), with `Ay` as the product's storage (the
// vertex enumerations below call it hundreds of times per step: no allocation inside).
bool Satisfies(const Eigen::MatrixXd& A, const Eigen::VectorXd& b_tol, const Eigen::VectorXd& y,
               Eigen::VectorXd* Ay) {
  Ay->noalias() = A * y;
  return (b_tol - *Ay).minCoeff() >= 0.0;
}

}  // namespace

ThrusterAllocation::ThrusterAllocation(std::vector<ThrusterGeometry> thrusters,
                                       ThrusterAllocationMethod method)
    : thrusters_(std::move(thrusters)), method_(method) {
  const int n = size();
  if (n < 1) {
    throw std::invalid_argument(
        "ThrusterAllocation: no thrusters given; check thrusters.layout in the vehicle config.");
  }
  B_.resize(6, n);
  lower_.resize(n);
  upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    const ThrusterGeometry& g = thrusters_[static_cast<size_t>(i)];
    if (!g.position_B.allFinite()) ThrowThruster(i, "position_B", "is not finite");
    if (!g.direction_B.allFinite()) ThrowThruster(i, "direction_B", "is not finite");
    const double norm = g.direction_B.norm();
    if (std::abs(norm - 1.0) > kUnitTolerance) {
      ThrowThruster(i, "direction_B",
                    "has norm " + Num(norm) + " (must be a unit vector within " +
                        Num(kUnitTolerance) + ")");
    }
    if (!std::isfinite(g.max_forward_N) || g.max_forward_N <= 0.0) {
      ThrowThruster(i, "max_forward_N", "is " + Num(g.max_forward_N) + " (must be finite, > 0)");
    }
    if (!std::isfinite(g.max_reverse_N) || g.max_reverse_N <= 0.0) {
      ThrowThruster(i, "max_reverse_N", "is " + Num(g.max_reverse_N) + " (must be finite, > 0)");
    }
    B_.col(i).head<3>() = g.direction_B;
    B_.col(i).tail<3>() = g.position_B.cross(g.direction_B);
    lower_(i) = -g.max_reverse_N;
    upper_(i) = g.max_forward_N;
  }

  const Eigen::MatrixXd B = B_;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sigma = svd.singularValues();  // min(6, n), descending
  rank_ = 0;
  for (Eigen::Index j = 0; j < sigma.size(); ++j) {
    if (sigma(j) > kRankTolerance * sigma(0)) ++rank_;
  }
  const int r = rank_;
  const int m = n - r;  // dim null(B)
  if (method_ == ThrusterAllocationMethod::kExact && m > kMaxExactRedundancy) {
    throw std::invalid_argument(
        "ThrusterAllocation: method kExact enumerates vertices combinatorially in n - rank(B) "
        "and accepts at most " +
        std::to_string(kMaxExactRedundancy) + " redundant thrusters; this layout has n = " +
        std::to_string(n) + ", rank " + std::to_string(r) +
        ". Use ThrusterAllocationMethod::kRedistribution.");
  }
  const Eigen::MatrixXd V = svd.matrixV();
  const Eigen::MatrixXd U_r = svd.matrixU().leftCols(r);
  // B^+ = V_r Sigma_r^-1 U_r^T (the Moore-Penrose pseudo-inverse for any rank); P = U_r U_r^T
  // the orthogonal projector onto range(B).
  B_pinv_ = V.leftCols(r) * sigma.head(r).cwiseInverse().asDiagonal() * U_r.transpose();
  range_projector_ = U_r * U_r.transpose();
  null_ = V.rightCols(m);
  // The wrench directions no thruster combination produces: an orthonormal basis of range(B)'s
  // complement (6 - r columns).
  unreachable_ = svd.matrixU().rightCols(6 - r);
}

bool ThrusterAllocation::WithinLimits(const Eigen::VectorXd& t) const {
  return (t.array() >= lower_.array()).all() && (t.array() <= upper_.array()).all();
}

Eigen::VectorXd ThrusterAllocation::ClampToLimits(const Eigen::VectorXd& t) const {
  return t.cwiseMax(lower_).cwiseMin(upper_);
}

double ThrusterAllocation::NaiveScale(const Eigen::VectorXd& t0) const {
  double s = 1.0;
  for (int i = 0; i < size(); ++i) {
    if (t0(i) > upper_(i)) s = std::min(s, upper_(i) / t0(i));
    if (t0(i) < lower_(i)) s = std::min(s, lower_(i) / t0(i));
  }
  return s;  // > 0: the limits bracket 0 strictly
}

double ThrusterAllocation::MaxScale(const Eigen::VectorXd& t0, Eigen::VectorXd* z) const {
  // LP in y = (s, z) in R^(m+1): maximise s subject to
  //   lower <= s t0 + N z <= upper,  0 <= s <= 1.
  // The feasible set is a bounded polytope (N has orthonormal columns, so |z| <= |t - s t0|),
  // containing (0, 0) strictly inside the thrust box; the maximum is attained at a vertex,
  // where m + 1 linearly independent constraints are active. Enumerate them all.
  const int n = size();
  const int m = n - rank_;
  const int d = m + 1;
  const int rows = 2 * n + 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, d);
  Eigen::VectorXd b(rows);
  for (int i = 0; i < n; ++i) {
    A(i, 0) = t0(i);
    A.row(i).tail(m) = null_.row(i);
    b(i) = upper_(i);
    A(n + i, 0) = -t0(i);
    A.row(n + i).tail(m) = -null_.row(i);
    b(n + i) = -lower_(i);
  }
  A(2 * n, 0) = 1.0;
  b(2 * n) = 1.0;
  A(2 * n + 1, 0) = -1.0;
  b(2 * n + 1) = 0.0;
  const Eigen::VectorXd tol = kFeasibilityTolerance * (1.0 + b.array().abs()).matrix();
  const Eigen::VectorXd b_tol = b + tol;

  // Start from the feasible point (s_naive, 0): the scaled minimum-norm solution.
  double best_s = NaiveScale(t0);
  Eigen::VectorXd best_z = Eigen::VectorXd::Zero(m);
  double best_norm = 0.0;
  // Storage for the enumeration, allocated once (C(2n + 2, m + 1) vertices: 816 for 8 thrusters).
  Eigen::MatrixXd As(d, d);
  Eigen::VectorXd bs(d), y(d), Ay(rows);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(d, d);
  lu.setThreshold(kPivotThreshold);
  ForEachCombination(rows, d, [&](const std::vector<int>& idx) {
    for (int r = 0; r < d; ++r) {
      As.row(r) = A.row(idx[static_cast<size_t>(r)]);
      bs(r) = b(idx[static_cast<size_t>(r)]);
    }
    lu.compute(As);
    if (!lu.isInvertible()) return;
    y = lu.solve(bs);
    if (!y.allFinite() || !Satisfies(A, b_tol, y, &Ay)) return;
    const double s = std::min(y(0), 1.0);
    const double norm = y.tail(m).norm();
    if (s > best_s + kScaleTie || (s >= best_s - kScaleTie && norm < best_norm)) {
      best_s = std::max(s, best_s);
      best_z = y.tail(m);
      best_norm = norm;
    }
  });
  *z = best_z;
  // A vertex on s = 1 comes out of the solve as 1 - O(1e-16): call it exact.
  return best_s >= 1.0 - kScaleSnap ? 1.0 : best_s;
}

bool ThrusterAllocation::MinNormNullCoordinates(const Eigen::VectorXd& t0, double s,
                                                Eigen::VectorXd* z) const {
  // min |z|^2 (equivalently min |t|^2 = s^2 |t0|^2 + |z|^2, since t0 = B^+ w is orthogonal to
  // null(B)) subject to Az z <= c, with Az = [N; -N], c = [upper - s t0; -lower + s t0]:
  // the projection of the origin onto a polytope. At the optimum z* some constraints S are
  // active and z* is the minimum-norm solution of Az_S z = c_S (KKT: z* is in the row space
  // of the active rows). Every feasible candidate z_S = Az_S^T (Az_S Az_S^T)^-1 c_S over all
  // independent subsets S of size <= m is a feasible point, so the one of least norm is z*.
  const int n = size();
  const int m = n - rank_;
  const int rows = 2 * n;
  Eigen::MatrixXd Az(rows, m);
  Az.topRows(n) = null_;
  Az.bottomRows(n) = -null_;
  Eigen::VectorXd c(rows);
  c.head(n) = upper_ - s * t0;
  c.tail(n) = -lower_ + s * t0;
  Eigen::VectorXd limit(rows);
  limit.head(n) = upper_;
  limit.tail(n) = -lower_;
  const Eigen::VectorXd tol = kFeasibilityTolerance * (1.0 + limit.array().abs()).matrix();

  bool found = false;
  double best_norm = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_z = Eigen::VectorXd::Zero(m);
  const Eigen::VectorXd c_tol = c + tol;
  for (int k = 0; k <= m; ++k) {
    // Storage for the subsets of size k, allocated once (137 subsets for 8 thrusters).
    Eigen::MatrixXd As(k, m), G(k, k);
    Eigen::VectorXd cs(k), g(k), zc(m), Azc(rows);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(k, k);
    lu.setThreshold(kPivotThreshold);
    ForEachCombination(rows, k, [&](const std::vector<int>& idx) {
      zc.setZero();
      if (k > 0) {
        for (int r = 0; r < k; ++r) {
          As.row(r) = Az.row(idx[static_cast<size_t>(r)]);
          cs(r) = c(idx[static_cast<size_t>(r)]);
        }
        G.noalias() = As * As.transpose();
        lu.compute(G);
        if (!lu.isInvertible()) return;
        g = lu.solve(cs);
        zc.noalias() = As.transpose() * g;
        if (!zc.allFinite()) return;
      }
      // Feasibility: (c + tol - Az zc) >= 0. For m = 0 this is c + tol >= 0.
      if (m > 0) Azc.noalias() = Az * zc;
      const double min_slack = (m > 0) ? (c_tol - Azc).minCoeff() : c_tol.minCoeff();
      if (min_slack < 0.0) return;
      const double norm = zc.norm();
      if (norm < best_norm) {
        best_norm = norm;
        best_z = zc;
        found = true;
      }
    });
  }
  if (found) *z = best_z;
  return found;
}

ThrusterAllocationResult ThrusterAllocation::MakeResult(const Eigen::VectorXd& t, bool saturated,
                                                        double scale) const {
  ThrusterAllocationResult result;
  result.rank = rank_;
  result.thrust_N = ClampToLimits(t);
  result.achieved_wrench_B = B_ * result.thrust_N;
  result.saturated = saturated;
  result.scale = scale;
  return result;
}

ThrusterAllocationResult ThrusterAllocation::AllocateExact(const Eigen::VectorXd& t0) const {
  Eigen::VectorXd z_vertex;
  const double s = MaxScale(t0, &z_vertex);
  Eigen::VectorXd z = z_vertex;
  // The min-norm thrust for s* w; if the tolerance-thin polytope at s* yields no candidate
  // (not expected), keep the LP vertex, which is feasible within tolerance.
  MinNormNullCoordinates(t0, s, &z);
  return MakeResult(s * t0 + null_ * z, true, s);
}

ThrusterAllocationResult ThrusterAllocation::AllocateRedistribution(
    const Vector6d& w, const Eigen::VectorXd& t0) const {
  const int n = size();
  Eigen::VectorXd t = t0;
  std::vector<bool> fixed(static_cast<size_t>(n), false);
  for (int iter = 0; iter < n; ++iter) {
    // Fix every free thruster that violates a limit at that limit (index order).
    bool any = false;
    for (int i = 0; i < n; ++i) {
      if (fixed[static_cast<size_t>(i)]) continue;
      if (t(i) > upper_(i) || t(i) < lower_(i)) {
        t(i) = std::min(std::max(t(i), lower_(i)), upper_(i));
        fixed[static_cast<size_t>(i)] = true;
        any = true;
      }
    }
    if (!any) break;
    std::vector<int> free_idx;
    Vector6d residual = w;
    for (int i = 0; i < n; ++i) {
      if (fixed[static_cast<size_t>(i)]) {
        residual -= B_.col(i) * t(i);
      } else {
        free_idx.push_back(i);
      }
    }
    if (free_idx.empty()) break;
    Eigen::MatrixXd Bf(6, static_cast<Eigen::Index>(free_idx.size()));
    for (size_t k = 0; k < free_idx.size(); ++k) {
      Bf.col(static_cast<Eigen::Index>(k)) = B_.col(free_idx[k]);
    }
    // Minimum-norm least-squares re-solve of the free thrusters for the residual.
    const Eigen::VectorXd tf =
        Bf.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(residual);
    for (size_t k = 0; k < free_idx.size(); ++k) {
      t(free_idx[k]) = tf(static_cast<Eigen::Index>(k));
    }
  }
  t = ClampToLimits(t);
  if ((B_ * t - w).norm() <= kExactTolerance * (1.0 + w.norm())) {
    return MakeResult(t, true, 1.0);
  }
  // The re-solve cannot reproduce w: a clipped t would bend the wrench direction, so scale
  // the minimum-norm solution instead (direction exact, magnitude reduced).
  const double s = NaiveScale(t0);
  return MakeResult(s * t0, true, s);
}

ThrusterAllocationResult ThrusterAllocation::Allocate(const Vector6d& wrench_B) const {
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(wrench_B(j))) {
      throw std::invalid_argument(
          "ThrusterAllocation::Allocate: wrench_B(" + std::to_string(j) + ") is " +
          Num(wrench_B(j)) +
          "; the requested body wrench [F_B (N); M_B (N m)] must be finite (check the "
          "control law that produced it).");
    }
  }
  // Only the part of the request in range(B) can be produced: its orthogonal projection
  // w_r = P w (P = U_r U_r^T). B^+ w = B^+ w_r (B^+ vanishes on range(B)'s complement), so t0
  // is the minimum-norm thrust for w_r, and everything below works on w_r. The rest,
  // w - w_r, is reported as unachievable. For a rank-6 layout P = I and w_r = w.
  const Vector6d w_r = rank_ == 6 ? wrench_B : Vector6d(range_projector_ * wrench_B);
  const Vector6d unachievable = wrench_B - w_r;
  const Eigen::VectorXd t0 = B_pinv_ * wrench_B;
  ThrusterAllocationResult result;
  if (WithinLimits(t0)) {
    result = MakeResult(t0, false, 1.0);
  } else if (method_ == ThrusterAllocationMethod::kExact) {
    result = AllocateExact(t0);
  } else {
    result = AllocateRedistribution(w_r, t0);
  }
  result.requested_wrench_B = w_r;
  result.unachievable_wrench_B = unachievable;
  return result;
}

}  // namespace ctrl
}  // namespace uvms
