#pragma once

/// @file
/// Thruster allocation: a body wrench request -> one thrust setpoint per fixed thruster, within
/// each thruster's asymmetric limits [-max_reverse_N, +max_forward_N].
///
/// Body frame B: x forward, y starboard, z down; wrenches [F_B (N); M_B (N m)] about the body
/// origin Bo. The allocation matrix B (6 x n) has column i = [d_i; r_i x d_i] (d_i the unit
/// thrust direction, r_i the thruster position, both in B), the same construction as the
/// plant's uvms::plant::ThrusterBank::AllocationMatrix(). The controller builds it from its
/// NOMINAL model (nominal.vehicle_model.thrusters.layout, docs/MODEL.md "Truth and belief"):
/// the plant's wrench is B * thrust only while the truth matches it (no weak or dead thruster
/// of truth_perturbation.faults).
///
/// Rank. B may have any rank r = rank(B) <= min(6, n) (n >= 1 thrusters; e.g. r = 5 for the
/// BlueROV2 standard frame, whose two vertical thrusters abeam the CoG give heave and roll but
/// no pitch). With the SVD B = U Sigma V^T and U_r, V_r its first r columns, B^+ =
/// V_r Sigma_r^-1 U_r^T. Only the part of a request in range(B) can be produced: Allocate
/// works on its ORTHOGONAL projection w_r = P w, P = U_r U_r^T (the achievable wrench closest
/// to w in the Euclidean norm of [N; N m]), and reports the rest, w - w_r (orthogonal to
/// range(B)), as ThrusterAllocationResult::unachievable_wrench_B. Everything below holds for
/// w_r in place of w; for r = 6, P = I. null(B) has dimension n - r.
///
/// Rule (ThrusterAllocationMethod::kExact, the default). Let t0 = B^+ w = B^+ w_r (minimum-norm
/// solution, B^+ precomputed) and let N be an orthonormal basis of null(B) (n x (n - r)).
///  1. If t0 is within the limits, return it: it is the minimum-norm exact allocation.
///  2. Otherwise find the largest s* in (0, 1] such that s* w is achievable within the limits
///     by ANY thrust vector (a linear program in (s, z), t = s t0 + N z; solved exactly by
///     enumerating its vertices). s* >= the scale of s B^+ w, since z = 0 is one choice.
///  3. Return the minimum-norm thrust among those achieving s* w exactly within the limits
///     (a projection of the origin onto a small polytope; solved exactly by enumerating active
///     sets). With s* = 1 the requested wrench is reproduced exactly (e.g. a surge beyond the
///     symmetric-limit capacity that needs the forward/reverse asymmetry); with s* < 1 the
///     achieved wrench is s* w: the DIRECTION is always preserved exactly, the magnitude is
///     the largest possible. Direction is never traded for magnitude.
/// Both enumerations are combinatorial in the redundancy n - r: for the BlueROV2 Heavy's 8
/// thrusters (r = 6), 816 3x3 vertex solves + 137 active sets, about 0.35 ms per request (-O3),
/// and only when t0 saturates. kExact is refused for n - r > kMaxExactRedundancy. Because s* is
/// the exact LP optimum, the achieved |wrench| never decreases when the limits grow.
///
/// ThrusterAllocationMethod::kRedistribution is the classic heuristic (kept for comparison and
/// for large n): fix the saturated thrusters at their limits (all violators of one pass, in
/// index order), re-solve the free ones for the residual wrench (minimum-norm least squares),
/// repeat at most n times; if the result does not reproduce w (|B t - w| > 1e-9 (1 + |w|)),
/// scale w uniformly by the largest s with s B^+ w within the limits (a clipped t would bend
/// the direction). It is cheaper (~6 us) but keeps less: for a 130 N surge on the BlueROV2
/// Heavy it delivers 113 N where 127 N is possible, and its achieved magnitude is not
/// guaranteed to grow with the limits.

#include <vector>

#include <Eigen/Core>

namespace uvms {
namespace ctrl {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Geometry and limits of one fixed thruster (the numbers of the plant's ThrusterConfig,
/// without its lag, so that vehicle_ctrl does not depend on plant_sim).
struct ThrusterGeometry {
  /// Point of application relative to the body origin Bo, in B [m].
  Eigen::Vector3d position_B{Eigen::Vector3d::Zero()};
  /// Unit vector in B along which a positive thrust pushes the vehicle [-]; |d| = 1 within
  /// ThrusterAllocation::kUnitTolerance (used as given, not renormalised).
  Eigen::Vector3d direction_B{Eigen::Vector3d::UnitX()};
  double max_forward_N{50.0};  ///< largest positive thrust [N], > 0 (T200 at 16 V)
  double max_reverse_N{40.0};  ///< largest reverse thrust magnitude [N], > 0
};

/// How Allocate resolves a request whose minimum-norm solution violates the limits.
enum class ThrusterAllocationMethod {
  kExact,          ///< LP for the largest scale s*, then min-norm thrust for s* w (default)
  kRedistribution  ///< fix saturated thrusters and re-solve, else scale B^+ w (heuristic)
};

/// One allocation.
struct ThrusterAllocationResult {
  /// Thrust setpoint of each thruster [N], in layout order; always within
  /// [-max_reverse_N, max_forward_N].
  Eigen::VectorXd thrust_N;
  /// B * thrust_N: the wrench the setpoints produce, [F_B (N); M_B (N m)] about Bo.
  Vector6d achieved_wrench_B{Vector6d::Zero()};
  /// True iff the minimum-norm solution B^+ w violated a limit (so the limits shaped the
  /// result; with scale == 1 the wrench is still reproduced exactly).
  bool saturated{false};
  /// achieved = scale * requested_wrench_B for kExact (and for kRedistribution when its
  /// re-solve failed), scale in (0, 1]; 1 when the projected request is reproduced exactly.
  double scale{1.0};
  /// P w: the request's orthogonal projection onto range(B), what the allocation works on
  /// (= the request for a rank-6 layout).
  Vector6d requested_wrench_B{Vector6d::Zero()};
  /// w - P w: the part of the request no thrust vector can produce (orthogonal to range(B);
  /// zero for a rank-6 layout). Dropped, not traded against the rest.
  Vector6d unachievable_wrench_B{Vector6d::Zero()};
  /// rank(B), the number of independent body-wrench directions the thrusters produce.
  int rank{6};
};

/// Maps a requested body wrench to thrust setpoints (see the file comment for the rule).
/// Stateless after construction; Allocate is const and deterministic.
class ThrusterAllocation {
 public:
  /// Tolerance on |direction_B| = 1 [-].
  static constexpr double kUnitTolerance = 1e-6;
  /// rank(B) counts the singular values above kRankTolerance * sigma_max(B) [-].
  static constexpr double kRankTolerance = 1e-9;
  /// Largest n - rank(B) accepted by kExact (n = 10, rank 6: 26334 5x5 solves per saturated
  /// request).
  static constexpr int kMaxExactRedundancy = 4;

  /// Builds B, its pseudo-inverse B^+ and an orthonormal null-space basis (one SVD).
  /// @param thrusters geometry in index order (the order of the setpoint vector).
  /// @throws std::invalid_argument naming the thruster index and field if no thruster is
  ///   given, a position or direction is not finite, |direction_B| differs from 1 by more than
  ///   kUnitTolerance, or a limit is not finite and > 0; if method is kExact and
  ///   n - rank(B) > kMaxExactRedundancy. A rank < 6 layout is accepted (see Rank above).
  explicit ThrusterAllocation(std::vector<ThrusterGeometry> thrusters,
                              ThrusterAllocationMethod method = ThrusterAllocationMethod::kExact);

  /// Thrust setpoints for the body wrench @p wrench_B = [F_B (N); M_B (N m)] about Bo.
  /// @throws std::invalid_argument if an entry of @p wrench_B is NaN or infinite.
  ThrusterAllocationResult Allocate(const Vector6d& wrench_B) const;

  int size() const { return static_cast<int>(thrusters_.size()); }
  const std::vector<ThrusterGeometry>& thrusters() const { return thrusters_; }
  ThrusterAllocationMethod method() const { return method_; }
  /// B (6 x n): column i = [d_i; r_i x d_i] [-; m].
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& allocation_matrix() const { return B_; }
  /// B^+ = B^T (B B^T)^-1 (n x 6).
  const Eigen::Matrix<double, Eigen::Dynamic, 6>& pseudo_inverse() const { return B_pinv_; }
  /// Orthonormal basis of null(B) (n x (n - rank)).
  const Eigen::MatrixXd& null_space() const { return null_; }
  /// rank(B) (singular values above kRankTolerance * sigma_max).
  int rank() const { return rank_; }
  /// P = U_r U_r^T, the orthogonal projector onto range(B) (6 x 6; I for rank 6).
  const Eigen::Matrix<double, 6, 6>& range_projector() const { return range_projector_; }
  /// Orthonormal basis of the wrench directions no thrust produces (6 x (6 - rank)).
  const Eigen::MatrixXd& unreachable_directions() const { return unreachable_; }
  /// Lower limits -max_reverse_N and upper limits max_forward_N [N] (n each).
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }

 private:
  bool WithinLimits(const Eigen::VectorXd& t) const;
  Eigen::VectorXd ClampToLimits(const Eigen::VectorXd& t) const;
  // Largest s in (0, 1] with s * t0 within the limits.
  double NaiveScale(const Eigen::VectorXd& t0) const;
  // Step 2 of kExact: returns s* and writes the maximising null-space coordinates to *z.
  double MaxScale(const Eigen::VectorXd& t0, Eigen::VectorXd* z) const;
  // Step 3 of kExact: min |z| with s t0 + N z within the limits; false if none was found.
  bool MinNormNullCoordinates(const Eigen::VectorXd& t0, double s, Eigen::VectorXd* z) const;
  ThrusterAllocationResult AllocateExact(const Eigen::VectorXd& t0) const;
  ThrusterAllocationResult AllocateRedistribution(const Vector6d& w,
                                                  const Eigen::VectorXd& t0) const;
  ThrusterAllocationResult MakeResult(const Eigen::VectorXd& t, bool saturated,
                                      double scale) const;

  std::vector<ThrusterGeometry> thrusters_;
  ThrusterAllocationMethod method_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> B_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> B_pinv_;
  Eigen::MatrixXd null_;
  int rank_ = 0;
  Eigen::Matrix<double, 6, 6> range_projector_ = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::MatrixXd unreachable_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
};

}  // namespace ctrl
}  // namespace uvms
