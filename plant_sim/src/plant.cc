// The Bullet plant. See plant.h and docs/MODEL.md ("Bullet multibody and constraints").
//
// One physics step h (StepPhysics):
//  1. hydrodynamics (FoldedHydroWrench) on every body from the state at t (kinematics cache),
//     thrusters (lag + saturation), joint drives and end stops: all applied as Bullet forces;
//  2. Bullet's step (GraspWorld::stepSimulation): articulated-body forward dynamics of every
//     multibody (velocities at t + h without constraints), contacts with the world, then the
//     grasp constraints (GraspSolver, an exact solve; or Bullet's btMultiBodyFixedConstraint
//     with sim.grasp_solver: bullet), then the positions (semi-implicit Euler);
//  3. the kinematics cache at t + h, the finite-difference accelerations for the lagged
//     residual added mass, the F/T accumulators and the contact bookkeeping.
#include "uvms/plant/plant.h"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>


#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "uvms/common/placement.h"
#include "uvms/common/rotation.h"

namespace uvms::plant {
namespace {

constexpr int kWorldGroup = 1;  // collision filter: the static world
constexpr int kTeamGroup = 2;   // hulls, links, object: collide with the world only
constexpr double kPi = 3.14159265358979323846;
// Joint end stops [N m/rad], [N m s/rad]: a 0.01 rad overshoot meets 2 N m; with the arm's
// smallest folded link inertia the stop's period is > 20 physics steps (stable).
constexpr double kEndStopStiffness = 200.0;
constexpr double kEndStopDamping = 5.0;
// Baumgarte factor of the grasp constraints [-]: the fraction of the position/orientation
// error removed per physics step (Bullet's m_erp2 for the Bullet path). 0.2 removes a drift in
// about 5 steps, well inside one control period, without stiffening the velocity solve.
constexpr double kGraspErp = 0.2;
// Edge of the cubes the world's collision mesh is split into [m] (a broadphase granularity,
// no physics): small enough that bodies in open water overlap no chunk, large enough that a
// 0.1 m world stays at a few hundred collision objects.
constexpr double kWorldChunkM = 4.0;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

btVector3 ToBtVec(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion ToBtQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
Eigen::Matrix3d ToEigen(const btMatrix3x3& m) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = m[r][c];
  }
  return R;
}
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// rpy for logging and navigation, also at gimbal lock (math::RpyFromRotation throws there; a
// plant must not stop because a vehicle pitched through 90 deg): roll is then set to 0.
Eigen::Vector3d SafeRpy(const Eigen::Matrix3d& R) {
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  if (cos_pitch >= math::kGimbalLockCos) return math::RpyFromRotation(R);
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  return Eigen::Vector3d(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
}

// Portable standard normal (Box-Muller on raw 64-bit draws): std::normal_distribution differs
// between standard libraries, and runs must be identical byte for byte.
class Gaussian {
 public:
  explicit Gaussian(uint64_t seed) : rng_(seed) {}
  double operator()(double sigma) {
    if (sigma <= 0.0) return 0.0;
    if (has_spare_) {
      has_spare_ = false;
      return sigma * spare_;
    }
    const double u1 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return sigma * r * std::cos(2.0 * kPi * u2);
  }
  Eigen::Vector3d Vec(double sigma) {
    const double a = (*this)(sigma), b = (*this)(sigma), c = (*this)(sigma);
    return Eigen::Vector3d(a, b, c);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b) {
  uint64_t x = seed ^ (0x9E3779B97F4A7C15ULL * (a + 1)) ^ (0xC2B2AE3D27D4EB4FULL * (b + 7));
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

// Spheres that cover a body, for clearance queries (center in the body frame, radius).
struct CoverSphere {
  Eigen::Vector3d c_B;
  double r;
};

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

// ---- the joint-space mass matrix of a UVMS ------------------------------------------------
//
// M (10 x 10) over Bullet's generalized velocities u = [w_0 (W); v_0 of the hull's COM (W);
// qdot_0..3] by the composite-rigid-body algorithm, with Bullet's folded masses and inertias
// (the M that Bullet's articulated-body algorithm inverts): spatial inertias I_b and joint axes
// s_j = [a_j; a_j x (p_0 - o_j)] expressed at the hull's COM p_0, where Bullet's base twist
// lives (joint j turns about a_j through o_j); C_j = sum of I_b from link j to the tip;
//   M_00 = C_hull,  M_0j = C_j s_j,  M_ij = s_i^T C_max(i,j) s_j.
// Used by the grasp solve (M^-1 J^T, cheaper than 6 calls of calcAccelerationDeltasMultiDof,
// checked equal to them to 1e-14) and by the joint drives (the effective inverse inertia of
// each joint, (M^-1)_jj, for the implicit end stops and the dampers' stability check). Needs
// Bullet's link transforms at the current positions (forwardKinematics).
struct ArmDynamics {
  static constexpr int kDof = 10;
  Eigen::Matrix<double, kDof, kDof> M = Eigen::Matrix<double, kDof, kDof>::Identity();
  SmallCholesky<kDof> M_chol{Eigen::Matrix<double, kDof, kDof>::Identity()};
  Eigen::Vector3d p_0 = Eigen::Vector3d::Zero();  // hull COM (W)
  std::array<Eigen::Vector3d, 4> axis_W{}, pivot_W{};
  /// (M^-1)_jj of joint j [1/(kg m^2)]: its acceleration per unit joint torque, all else free.
  double JointInverseInertia(int j) const {
    return M_chol.Solve(Eigen::Matrix<double, kDof, 1>::Unit(6 + j))(6 + j);
  }

  void Update(const btMultiBody& mb) {
    p_0 = ToEigen(mb.getBasePos());
    // A body's spatial inertia at p_0 (mass m, rotational inertia I_c about its COM c, r = c - p_0)
    //   [[I_c - m S(r) S(r), m S(r)], [-m S(r), m 1]]
    // is summed over links k..3 as three parts: the rotational inertia about p_0
    // Ibar = sum (I_c + m (|r|^2 1 - r r^T)), the first moment h = sum m r and the mass; then
    // C_k [a; b] = [Ibar a + h x b; m b - h x a] (3x3 work in place of 6x6 sums and products).
    std::array<Vector6d, 4> s_axis;
    std::array<Eigen::Matrix3d, 4> Ibar;
    std::array<Eigen::Vector3d, 4> h;
    std::array<double, 4> mass;
    for (int k = 0; k < 4; ++k) {
      const btMultibodyLink& link = mb.getLink(k);
      const btTransform& Tk = link.m_cachedWorldTransform;
      const Eigen::Matrix3d R_Wk = ToEigen(Tk.getBasis());
      const Eigen::Vector3d p_k = ToEigen(Tk.getOrigin());
      axis_W[k] = R_Wk * ToEigen(link.getAxisTop(0));
      pivot_W[k] = p_k - R_Wk * ToEigen(link.m_dVector);
      s_axis[k] << axis_W[k], axis_W[k].cross(p_0 - pivot_W[k]);
      const double m = mb.getLinkMass(k);
      const Eigen::Vector3d r = p_k - p_0;
      Ibar[k] = R_Wk * ToEigen(mb.getLinkInertia(k)).asDiagonal() * R_Wk.transpose();
      Ibar[k] -= m * (r * r.transpose());
      Ibar[k].diagonal().array() += m * r.squaredNorm();
      h[k] = m * r;
      mass[k] = m;
    }
    for (int k = 2; k >= 0; --k) {
      Ibar[k] += Ibar[k + 1];
      h[k] += h[k + 1];
      mass[k] += mass[k + 1];
    }
    const Eigen::Matrix3d R_W0 = ToEigen(btMatrix3x3(mb.getWorldToBaseRot().inverse()));
    M.topLeftCorner<3, 3>() = Ibar[0] + R_W0 * ToEigen(mb.getBaseInertia()).asDiagonal() * R_W0.transpose();
    M.block<3, 3>(0, 3) = Skew(h[0]);
    M.block<3, 3>(3, 0) = -Skew(h[0]);
    M.block<3, 3>(3, 3) = (mass[0] + mb.getBaseMass()) * Eigen::Matrix3d::Identity();
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d a = s_axis[j].head<3>(), b = s_axis[j].tail<3>();
      Vector6d Cs;
      Cs << Ibar[j] * a + h[j].cross(b), mass[j] * b - h[j].cross(a);
      M.block<6, 1>(0, 6 + j) = Cs;
      M.block<1, 6>(6 + j, 0) = Cs.transpose();
      for (int i = 0; i <= j; ++i) M(6 + i, 6 + j) = M(6 + j, 6 + i) = s_axis[i].dot(Cs);
    }
    M_chol = SmallCholesky<kDof>(M);
  }
};

// ---- the grasp constraints, solved exactly -----------------------------------------------
//
// Each grasp g fixes the end-effector frame E_g (a frame on the last arm link of vehicle g,
// body A) to a frame on the object (body B): 6 velocity rows per grasp,
//   [v_A(p_E) - v_B(p_E); w_A - w_B] = -(kGraspErp / h) [p_A - p_B; theta(R_A R_B^T)]   (W),
// with generalized velocities u = [w (W); v of the COM (W); qdot] (Bullet's layout) and row
// Jacobians J_A (6 x 10) and J_B (6 x 6). The impulses lambda_g act on A along the
// rows and on B opposite. All grasps share the object, so the Delassus matrix is
//   A = blockdiag(K_g) + W M_B^-1 W^T,  K_g = J_A,g M_A,g^-1 J_A,g^T,  W = [J_B,1; ...; J_B,N],
// solved in O(N) with the Woodbury identity: with y_g = K_g^-1 b_g,
//   (M_B + sum_g J_B,g^T K_g^-1 J_B,g) z = sum_g J_B,g^T y_g,   lambda_g = y_g - K_g^-1 J_B,g z.
// This is the exact solution of the linear system that Bullet's sequential-impulse solver
// iterates on for btMultiBodyFixedConstraint (no iteration error, cost independent of
// sim.solver_iterations). M_A is the vehicle's joint-space mass matrix (composite rigid bodies,
// Bullet's folded link inertias), M_B the object's folded rigid inertia.
struct GraspRow {
  btMultiBody* mb = nullptr;  // vehicle (body A)
  const ArmDynamics* dyn = nullptr;  // its mass matrix at the start of the step (Plant updates it)
  int link = 3;               // last arm link
  Eigen::Vector3d pivot_L = Eigen::Vector3d::Zero();        // E in the link's COM frame
  Eigen::Matrix3d R_LE = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pivot_O = Eigen::Vector3d::Zero();        // E in the object frame
  Eigen::Matrix3d R_OE = Eigen::Matrix3d::Identity();
  Vector6d impulse_W = Vector6d::Zero();  // last step: [linear; angular] impulse on A (W) [N s; N m s]
};

class GraspSolver {
 public:
  explicit GraspSolver(btMultiBody* object) : object_(object) {}
  std::vector<GraspRow>& grasps() { return grasps_; }

  // Projects the velocities after Bullet's unconstrained step and contacts onto the grasp
  // constraints. Positions are those at the start of the step (Bullet's forwardKinematics).
  void Solve(double h) {
    const int n = static_cast<int>(grasps_.size());
    if (n == 0) return;
    jac_.resize(n);
    l_jt_.resize(n);
    kinv_.resize(n);
    jb_.resize(n);
    y_.resize(n);
    const Eigen::Vector3d p_O = ToEigen(object_->getBasePos());
    const Eigen::Matrix3d R_WO = ToEigen(btMatrix3x3(object_->getWorldToBaseRot().inverse()));
    const double* uB = object_->getVelocityVector();
    const Vector6d u_B = Eigen::Map<const Vector6d>(uB);
    // Object mass matrix in Bullet's layout [w; v]: diag(R I R^T, m) (folded inertia).
    const Eigen::Vector3d I_B = ToEigen(object_->getBaseInertia());
    Matrix6d M_B = Matrix6d::Zero();
    M_B.topLeftCorner<3, 3>() = R_WO * I_B.asDiagonal() * R_WO.transpose();
    M_B.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * object_->getBaseMass();
    Matrix6d S = M_B;
    Vector6d rhs_z = Vector6d::Zero();
    for (int g = 0; g < n; ++g) {
      GraspRow& gr = grasps_[g];
      btMultiBody* mb = gr.mb;
      if (6 + mb->getNumDofs() != kDof || gr.link != 3) {
        throw std::logic_error("GraspSolver: a grasping vehicle needs 4 arm joints, grasping with the last");
      }
      const btTransform& T = mb->getLink(gr.link).m_cachedWorldTransform;
      const Eigen::Matrix3d R_WL = ToEigen(T.getBasis());
      const Eigen::Vector3d p_A = ToEigen(T.getOrigin()) + R_WL * gr.pivot_L;
      const Eigen::Matrix3d R_A = R_WL * gr.R_LE;
      const Eigen::Vector3d p_B = p_O + R_WO * gr.pivot_O;
      const Eigen::Matrix3d R_B = R_WO * gr.R_OE;
      // Position and (small-angle) orientation error of A relative to B, in W.
      const Eigen::Matrix3d dR = R_A * R_B.transpose();
      Vector6d err;
      err.head<3>() = p_A - p_B;
      err.tail<3>() = 0.5 * Eigen::Vector3d(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1));
      // Body A: rows 0-2 linear along the W axes at p_A, rows 3-5 angular, over Bullet's
      // generalized velocities [w_0; v_0; qdot_0..3] (joint j turns about a_j through o_j).
      const ArmDynamics& d = *gr.dyn;  // M and the joint axes at the start of the step
      const Eigen::Vector3d& p_0 = d.p_0;
      const auto& a = d.axis_W;
      const auto& o = d.pivot_W;
      JacobianA& J = jac_[g];
      J.setZero();
      J.block<3, 3>(0, 0) = -Skew(p_A - p_0);
      J.block<3, 3>(0, 3).setIdentity();
      J.block<3, 3>(3, 0).setIdentity();
      for (int j = 0; j <= gr.link; ++j) {
        J.block<3, 1>(0, 6 + j) = a[j].cross(p_A - o[j]);
        J.block<3, 1>(3, 6 + j) = a[j];
      }
      // With M = L L^T: X = L^-1 J^T, so K = J M^-1 J^T = X^T X and M^-1 J^T lambda = L^-T (X lambda)
      // (the 6 rows forward-substituted together here, one back substitution per grasp below).
      const JacobianA& Xt = l_jt_[g] = d.M_chol.ForwardSolveT<6>(J);
      // Body B (the object): v(p) = v + w x (p - p_O)  =>  J_B = [[-S(r), I]; [I, 0]].
      Matrix6d JB = Matrix6d::Zero();
      const Eigen::Vector3d r_B = p_B - p_O;
      JB.topLeftCorner<3, 3>() = -Skew(r_B);
      JB.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity();
      JB.bottomLeftCorner<3, 3>() = Eigen::Matrix3d::Identity();
      jb_[g] = JB;
      const Matrix6d K = Xt.lazyProduct(Xt.transpose());
      kinv_[g] = SmallCholesky<6>(K).Inverse();
      const Eigen::Map<const Eigen::Matrix<double, kDof, 1>> u_A(mb->getVelocityVector());
      const Vector6d b = -(kGraspErp / h) * err - (J.lazyProduct(u_A) - JB.lazyProduct(u_B));
      y_[g] = kinv_[g].lazyProduct(b);
      S.noalias() += JB.transpose().lazyProduct(kinv_[g].lazyProduct(JB));
      rhs_z.noalias() += JB.transpose().lazyProduct(y_[g]);
    }
    // z is minus the object's velocity change in the M_B metric: du_B = -M_B^-1 sum J_B^T lambda.
    const Vector6d z = SmallCholesky<6>(S).Solve(rhs_z);
    Vector6d jt_lambda_B = Vector6d::Zero();
    for (int g = 0; g < n; ++g) {
      GraspRow& gr = grasps_[g];
      const Vector6d lambda = y_[g] - kinv_[g].lazyProduct(jb_[g].lazyProduct(z));
      gr.impulse_W = lambda;
      const Eigen::Matrix<double, kDof, 1> du_A =
          grasps_[g].dyn->M_chol.BackSolve(l_jt_[g].transpose().lazyProduct(lambda));
      gr.mb->applyDeltaVeeMultiDof(du_A.data(), 1.0);
      jt_lambda_B.noalias() += jb_[g].transpose().lazyProduct(lambda);
    }
    Vector6d du_B;
    du_B.head<3>() = -(R_WO * I_B.cwiseInverse().asDiagonal() * R_WO.transpose()) * jt_lambda_B.head<3>();
    du_B.tail<3>() = -jt_lambda_B.tail<3>() / object_->getBaseMass();
    object_->applyDeltaVeeMultiDof(du_B.data(), 1.0);
  }

 private:
  btMultiBody* object_;
  std::vector<GraspRow> grasps_;
  // Fixed-size storage (no heap traffic per step): a grasping vehicle has 6 base and 4 joint
  // velocities.
  static constexpr int kDof = 10;
  using JacobianA = Eigen::Matrix<double, 6, kDof>;
  std::vector<JacobianA> jac_;
  std::vector<JacobianA> l_jt_;  // (L^-1 J^T)^T, M = L L^T
  std::vector<Matrix6d> kinv_;  // K_g^-1
  std::vector<Matrix6d> jb_;
  std::vector<Vector6d> y_;
};

// Bullet's multibody world with the grasp solve inserted between the velocity solve
// (unconstrained dynamics and contacts) and the position update of the step.
class GraspWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  void SetGraspSolver(GraspSolver* s) { grasp_solver_ = s; }
  double grasp_seconds() const { return grasp_seconds_; }
  void set_profiling(bool on) {
    profiling_ = on;
    grasp_seconds_ = 0.0;
  }
  // Bullet's predictUnconstraintMotion also predicts every multibody's positions at the end of
  // the step (predictPositionsMultiDof) and sets its colliders' interpolation transforms from
  // them (~7% of the step); only continuous collision detection and predictive contacts of
  // rigid bodies (btRigidBody) read those, and this world has none (its bodies are multibodies;
  // the world's chunks are static objects). Rigid bodies, if any, keep Bullet's prediction.
  void predictUnconstraintMotion(btScalar timeStep) override {
    btDiscreteDynamicsWorld::predictUnconstraintMotion(timeStep);
  }

  void solveConstraints(btContactSolverInfo& info) override {
    btMultiBodyDynamicsWorld::solveConstraints(info);
    if (grasp_solver_ == nullptr) return;
    if (!profiling_) {
      grasp_solver_->Solve(info.m_timeStep);
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    grasp_solver_->Solve(info.m_timeStep);
    grasp_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

 private:
  GraspSolver* grasp_solver_ = nullptr;
  bool profiling_ = false;
  double grasp_seconds_ = 0.0;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

struct Plant::Impl {
  // One hydrodynamic body: a base (link = -1) or a link of a multibody.
  struct Body {
    HydroParams hydro;
    AddedMassFolding fold;
    btMultiBody* mb = nullptr;
    int link = -1;
    std::vector<CoverSphere> cover;  // in the body's (COM) frame
    // Per cover sphere, the centre (W) and a lower bound of World::Distance there from the last
    // query (Clearance); the world is static, so d(c) >= d_last - |c - c_last| (1-Lipschitz).
    mutable std::vector<Eigen::Vector3d> cover_last_c;
    mutable std::vector<double> cover_last_d;
    // Kinematics cache at the current time: COM position, rotation, linear and angular
    // velocity of the COM frame, all in W (UpdateKinematics).
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    // Finite-difference accelerations (W) over the last two steps, [k-1] and [k-2]: the
    // inertial acceleration of the COM and the angular acceleration.
    Eigen::Vector3d a_W = Eigen::Vector3d::Zero(), a_W_prev = Eigen::Vector3d::Zero();
    Eigen::Vector3d alpha_W = Eigen::Vector3d::Zero(), alpha_W_prev = Eigen::Vector3d::Zero();
  };

  struct Vehicle {
    std::string name;
    int num_links = 4;
    std::unique_ptr<btMultiBody> mb;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
    std::unique_ptr<btMultiBodyFixedConstraint> bullet_grasp;  // sim.grasp_solver: bullet
    int grasp = -1;  // index into GraspSolver::grasps() (direct solver)
    std::unique_ptr<ThrusterBank> thrusters;
    Eigen::VectorXd thrust_cmd = Eigen::VectorXd::Zero(8);
    Eigen::Vector4d tau_cmd = Eigen::Vector4d::Zero();
    Eigen::Vector4d tau_applied = Eigen::Vector4d::Zero();
    bool servo = false;                            // joint-servo mode (SetJointServo)
    Eigen::Vector4d q_ref = Eigen::Vector4d::Zero();
    Eigen::Vector3d pivot_L3 = Eigen::Vector3d::Zero();  // E in the last link's COM frame
    Eigen::Matrix3d R_L3E = Eigen::Matrix3d::Identity();
    Eigen::Vector3d pivot_O = Eigen::Vector3d::Zero();   // E in the object frame
    Eigen::Matrix3d R_WE_step = Eigen::Matrix3d::Identity();  // R_WE at the start of the step
    Eigen::Vector3d ft_force_sum_E = Eigen::Vector3d::Zero();
    Eigen::Vector3d ft_torque_sum_E = Eigen::Vector3d::Zero();
    int ft_count = 0;
    Eigen::Vector3d ft_bias_force = Eigen::Vector3d::Zero();
    Eigen::Vector3d ft_bias_torque = Eigen::Vector3d::Zero();
    std::unique_ptr<Gaussian> nav_noise, ft_noise, joint_noise;
    std::vector<int> bodies;  // indices into Impl::bodies: hull, link 0..num_links-1
    Eigen::Matrix<double, 10, 1> q0;
    std::unique_ptr<ArmDynamics> dyn;  // vehicles with an arm: M at the start of the step
    bool has_grasp() const { return grasp >= 0 || bullet_grasp != nullptr; }
  };

  PlantConfig cfg;
  std::unique_ptr<World> world;
  // The occupied OctoMap leaves as static triangle meshes with a BVH, one per chunk of
  // kWorldChunkM: a body is tested only against the chunks its AABB overlaps, and within them
  // only against the triangles near it. (A compound of 10^4 boxes costs O(children) per body
  // and step in btCompoundCollisionAlgorithm; 10^4 separate objects cost O(objects) per step in
  // the AABB update and island manager. Both measured at > 1 ms per step for the paper's
  // scene. One mesh for the whole world overlaps every body's AABB: a narrow-phase query per
  // body and step.)
  std::vector<std::unique_ptr<btTriangleMesh>> world_meshes;
  std::vector<std::unique_ptr<btBvhTriangleMeshShape>> world_mesh_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> world_objects;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<GraspWorld> dyn;
  std::unique_ptr<GraspSolver> grasp_solver;

  std::vector<Vehicle> vehicles;
  std::unique_ptr<btMultiBody> object;
  std::unique_ptr<btBoxShape> object_shape;
  std::unique_ptr<btMultiBodyLinkCollider> object_collider;
  int object_body = -1;
  std::vector<int> object_body_ids;  // {object_body}, for UpdateKinematics
  std::vector<Body> bodies;

  std::unique_ptr<CurrentModel> current;
  HydroSwitches switches;

  std::set<const btCollisionObject*> in_contact;
  int collision_count = 0;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  std::vector<btVector3> link_omega, link_vel;

  bool profiling = false;
  StepProfile profile;

  double h = 0.001;
  int64_t truth_every = 33;  // physics steps between truth samples (rounded)
  int accel_history = 0;  // steps of acceleration history available (0, 1, 2)

  // Takes everything out of Bullet's world before the members are destroyed (also when the
  // constructor throws half way: every body is owned here before it is added to the world).
  ~Impl() {
    if (!dyn) return;
    dyn->SetGraspSolver(nullptr);
    for (auto& veh : vehicles) {
      if (veh.bullet_grasp) dyn->removeMultiBodyConstraint(veh.bullet_grasp.get());
      for (auto& c : veh.colliders) dyn->removeCollisionObject(c.get());
      if (veh.mb) dyn->removeMultiBody(veh.mb.get());
    }
    if (object) {
      if (object_collider) dyn->removeCollisionObject(object_collider.get());
      dyn->removeMultiBody(object.get());
    }
    for (auto& o : world_objects) dyn->removeCollisionObject(o.get());
  }

  // Refreshes the kinematics cache of every body from Bullet's state: one forwardKinematics
  // and one compTreeLinkVelocities per multibody.
  void UpdateKinematics() {
    auto update = [&](btMultiBody* mb, const std::vector<int>& body_ids) {
      mb->forwardKinematics(scratch_q, scratch_v);
      const int n = mb->getNumLinks() + 1;
      link_omega.resize(n);
      link_vel.resize(n);
      mb->compTreeLinkVelocities(link_omega.data(), link_vel.data());
      for (int bi : body_ids) {
        Body& b = bodies[bi];
        if (b.link < 0) {
          b.p = ToEigen(mb->getBasePos());
          b.R = ToEigen(btMatrix3x3(mb->getWorldToBaseRot().inverse()));
          b.v = ToEigen(mb->getBaseVel());
          b.w = ToEigen(mb->getBaseOmega());
        } else {
          const btTransform& tr = mb->getLink(b.link).m_cachedWorldTransform;
          b.p = ToEigen(tr.getOrigin());
          b.R = ToEigen(tr.getBasis());
          // compTreeLinkVelocities gives each link's velocities in its own frame.
          b.v = b.R * ToEigen(link_vel[b.link + 1]);
          b.w = b.R * ToEigen(link_omega[b.link + 1]);
        }
      }
    };
    for (auto& veh : vehicles) update(veh.mb.get(), veh.bodies);
    if (object) update(object.get(), object_body_ids);
  }

  Eigen::Matrix3d EndEffectorRotation(const Vehicle& veh) const {
    return bodies[veh.bodies.back()].R * veh.R_L3E;
  }
  Eigen::Vector3d EndEffectorPosition(const Vehicle& veh) const {
    const Body& l3 = bodies[veh.bodies.back()];
    return l3.p + l3.R * veh.pivot_L3;
  }

  void ApplyWrench(const Body& b, const Eigen::Vector3d& F_W, const Eigen::Vector3d& M_W) {
    if (b.link < 0) {
      b.mb->addBaseForce(ToBtVec(F_W));
      b.mb->addBaseTorque(ToBtVec(M_W));
    } else {
      b.mb->addLinkForce(b.link, ToBtVec(F_W));
      b.mb->addLinkTorque(b.link, ToBtVec(M_W));
    }
  }

  // min(bound, clearance of b) [m], exactly the minimum over b's cover spheres of
  // World::Distance(centre) - r, with fewer queries: the spheres are visited in increasing order
  // of a lower bound of their clearance from the previous query (the world is static and
  // Distance is 1-Lipschitz), a sphere whose bound is not below the best so far is skipped, and
  // each query is capped at the best so far (fewer BVH nodes visited).
  double Clearance(const Body& b, double bound = 1e9) const {
    constexpr int kMax = 32;
    const int n = static_cast<int>(b.cover.size());
    if (b.cover_last_d.size() != b.cover.size() || n > kMax) {
      b.cover_last_c.assign(b.cover.size(), Eigen::Vector3d::Zero());
      b.cover_last_d.assign(b.cover.size(), -1e9);  // no bound yet
    }
    std::array<Eigen::Vector3d, kMax> centre;
    std::array<double, kMax> lower;
    std::array<int, kMax> order;
    const int m = std::min(n, kMax);
    for (int i = 0; i < m; ++i) {
      centre[i] = b.p + b.R * b.cover[i].c_B;
      // 1e-9 m: rounding of the bound must never skip a sphere that would lower the minimum.
      lower[i] = b.cover_last_d[i] - (centre[i] - b.cover_last_c[i]).norm() - b.cover[i].r - 1e-9;
      order[i] = i;
    }
    std::sort(order.begin(), order.begin() + m, [&](int x, int y) { return lower[x] < lower[y]; });
    double c = bound;
    for (int j = 0; j < m; ++j) {
      const int i = order[j];
      if (lower[i] >= c) break;  // this and every later sphere cannot lower the minimum
      const double r = b.cover[i].r;
      const double cap = c + r;
      const double d = world->Distance(centre[i], cap);  // min(cap, distance): a lower bound
      b.cover_last_c[i] = centre[i];
      b.cover_last_d[i] = d;
      if (d < cap) c = std::min(c, d - r);
    }
    for (int i = m; i < n; ++i) {  // (more spheres than kMax: plain queries)
      const double cap = c + b.cover[i].r;
      const double d = world->Distance(b.p + b.R * b.cover[i].c_B, cap);
      if (d < cap) c = std::min(c, d - b.cover[i].r);
    }
    return c;
  }
};

// ---------------------------------------------------------------------------------------------

namespace {

// Hydrodynamic parameters of an arm link modelled as a cylinder of radius r along its DH
// segment of length L: isotropic added mass rho V (transverse value of a cylinder), cross-flow
// quadratic drag 0.5 rho Cd 2r L on every axis, rotational drag of a spinning rod.
HydroParams LinkHydro(double mass, double volume, double radius, double length, double cd,
                      double rho) {
  HydroParams h;
  h.mass = mass;
  h.volume = volume;
  const double L = std::max(length, 2.0 * radius);
  const double I_t = mass * (3.0 * radius * radius + L * L) / 12.0;
  h.inertia_diag_G = Eigen::Vector3d(I_t, I_t, I_t);
  const double ma = rho * volume;
  h.added_mass_diag << ma, ma, ma, ma * L * L / 12.0, ma * L * L / 12.0, ma * L * L / 12.0;
  const double dq = 0.5 * rho * cd * 2.0 * radius * L;
  const double dr = 0.5 * rho * cd * 2.0 * radius * std::pow(L, 4) / 32.0;
  h.quadratic_damping << dq, dq, dq, dr, dr, dr;
  return h;
}

}  // namespace

Plant::Plant(const PlantConfig& config) : impl_(std::make_unique<Impl>()), config_(config) {
  Impl& m = *impl_;
  m.cfg = config;
  m.h = config.sim.physics_step_s;
  m.truth_every = std::max<int64_t>(
      1, static_cast<int64_t>(std::llround(1.0 / (config.sim.truth_rate_hz * m.h))));
  if (config.hull_only && config.object.present) {
    throw config::ConfigError(config.source_file +
                              ": key 'arm_model': 'none' (a vehicle without an arm) cannot "
                              "grasp the object; remove 'object' or give an arm model");
  }
  const bool direct_grasps = config.sim.grasp_solver == "direct";
  if (!direct_grasps && config.sim.grasp_solver != "bullet") {
    throw config::ConfigError(config.source_file + ": key 'sim.grasp_solver': expected 'direct' "
                              "or 'bullet', got '" + config.sim.grasp_solver + "'");
  }

  // ---- world
  if (config.world_bt_file) {
    try {
      m.world = std::make_unique<World>(World::Load(*config.world_bt_file, config.world.max_distance_m));
    } catch (const std::exception& e) {
      throw config::ConfigError(config.source_file + ": key 'world.octomap_file': " + e.what());
    }
  } else {
    m.world = std::make_unique<World>(World::Rasterize(config.world));
  }

  m.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  m.dispatcher = std::make_unique<btCollisionDispatcher>(m.collision_config.get());
  m.broadphase = std::make_unique<btDbvtBroadphase>();
  m.solver = std::make_unique<btMultiBodyConstraintSolver>();
  m.dyn = std::make_unique<GraspWorld>(m.dispatcher.get(), m.broadphase.get(), m.solver.get(),
                                       m.collision_config.get());
  m.dyn->setGravity(btVector3(0, 0, 0));  // gravity and buoyancy are applied by the hydro model
  m.dyn->setForceUpdateAllAabbs(false);   // the world's chunks never move: skip their AABBs
  m.dyn->getSolverInfo().m_numIterations = config.sim.solver_iterations;
  m.dyn->getSolverInfo().m_erp = kGraspErp;
  m.dyn->getSolverInfo().m_erp2 = kGraspErp;
  m.dyn->getSolverInfo().m_globalCfm = 0.0;

  // The world as static triangle meshes with a BVH each, one per cube of kWorldChunkM (by leaf
  // centre): the broadphase then pairs a body only with the chunks its AABB overlaps (usually
  // none), where one mesh spanning the whole world overlapped every body's AABB and cost a
  // narrow-phase BVH query per body and step.
  std::map<std::array<int64_t, 3>, std::unique_ptr<btTriangleMesh>> chunks;  // ordered: deterministic
  for (const auto& leaf : m.world->OccupiedLeaves()) {
    std::array<int64_t, 3> key;
    for (int i = 0; i < 3; ++i) key[i] = static_cast<int64_t>(std::floor(leaf.center_W(i) / kWorldChunkM));
    auto& mesh = chunks[key];
    if (!mesh) mesh = std::make_unique<btTriangleMesh>(true, false);
    const double a = 0.5 * leaf.edge_m;
    Eigen::Vector3d v[8];
    for (int i = 0; i < 8; ++i) {
      v[i] = leaf.center_W + a * Eigen::Vector3d((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    }
    static constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                         {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const auto& f : kFaces) {
      mesh->addTriangle(ToBtVec(v[f[0]]), ToBtVec(v[f[1]]), ToBtVec(v[f[2]]), false);
      mesh->addTriangle(ToBtVec(v[f[0]]), ToBtVec(v[f[2]]), ToBtVec(v[f[3]]), false);
    }
  }
  for (auto& [key, mesh] : chunks) {
    auto shape = std::make_unique<btBvhTriangleMeshShape>(mesh.get(), true, true);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setWorldTransform(btTransform::getIdentity());
    obj->setUserIndex(kWorldGroup);
    // Static and never active: Bullet then skips its AABB update every step (it treats a plain
    // btCollisionObject as active); the team's bodies never sleep, so contacts still happen.
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    obj->setActivationState(ISLAND_SLEEPING);
    m.world_meshes.push_back(std::move(mesh));
    m.world_mesh_shapes.push_back(std::move(shape));
    m.dyn->addCollisionObject(obj.get(), kWorldGroup, kTeamGroup);
    m.world_objects.push_back(std::move(obj));
  }

  m.current = MakeCurrentModel(config.current_model, config.current);

  // ---- object: a base-only multibody so that both sides of a grasp use one frame convention
  if (config.object.present) {
    Impl::Body b;
    b.hydro = config.object.hydro;
    b.fold = FoldAddedMass(b.hydro);
    m.object = std::make_unique<btMultiBody>(0, b.fold.mass_sim, ToBtVec(b.fold.inertia_sim_G), false, false);
    m.object->setBasePos(ToBtVec(config.object.X_WO0.translation()));
    m.object->setWorldToBaseRot(ToBtQuat(config.object.X_WO0.linear()).inverse());
    m.object->finalizeMultiDof();
    m.object->setLinearDamping(0);
    m.object->setAngularDamping(0);
    m.object->setCanSleep(false);
    m.dyn->addMultiBody(m.object.get());
    m.object_shape = std::make_unique<btBoxShape>(ToBtVec(0.5 * config.object.size_m));
    m.object_collider = std::make_unique<btMultiBodyLinkCollider>(m.object.get(), -1);
    m.object_collider->setCollisionShape(m.object_shape.get());
    m.object_collider->setWorldTransform(m.object->getBaseWorldTransform());
    m.object->setBaseCollider(m.object_collider.get());
    m.dyn->addCollisionObject(m.object_collider.get(), kTeamGroup, kWorldGroup);
    b.mb = m.object.get();
    b.link = -1;
    b.cover = CoverBox(config.object.size_m);
    m.object_body = static_cast<int>(m.bodies.size());
    m.object_body_ids = {m.object_body};
    m.bodies.push_back(b);
    if (direct_grasps) {
      m.grasp_solver = std::make_unique<GraspSolver>(m.object.get());
      m.dyn->SetGraspSolver(m.grasp_solver.get());
    }
  }

  // ---- vehicles
  const ArmModel& arm = config.arm;
  const double rho = config.water.rho_water;
  const int num_links = config.hull_only ? 0 : 4;
  for (size_t vi = 0; vi < config.vehicles.size(); ++vi) {
    const VehicleSpec& spec = config.vehicles[vi];
    m.vehicles.emplace_back();  // owned by Impl before anything reaches Bullet's world
    Impl::Vehicle& veh = m.vehicles.back();
    veh.name = spec.name;
    veh.num_links = num_links;
    Eigen::Matrix<double, 10, 1> q;
    if (config.object.present) {
      const double heading = std::isnan(spec.heading_rad)
                                 ? math::DefaultGraspHeading(config.object.X_WO0, spec.grasp_point_O)
                                 : spec.heading_rad;
      q = math::PlaceOnGrasp(arm.kinematics, spec.joints_rad, config.object.X_WO0,
                             spec.grasp_point_O, heading).q;
    } else {
      q << spec.position_W, 0.0, 0.0, spec.heading_rad, spec.joints_rad;
    }
    if (config.hull_only) q.tail<4>().setZero();
    veh.q0 = q;

    // Hull
    Impl::Body hull;
    hull.hydro = config.vehicle.hydro;
    hull.fold = FoldAddedMass(hull.hydro);
    veh.mb = std::make_unique<btMultiBody>(num_links, hull.fold.mass_sim, ToBtVec(hull.fold.inertia_sim_G),
                                           false, false);
    btMultiBody* mb = veh.mb.get();
    mb->setBasePos(ToBtVec(Eigen::Vector3d(q.head<3>())));
    const Eigen::Matrix3d R_WB = math::RotationFromRpy(q.segment<3>(3));
    mb->setWorldToBaseRot(ToBtQuat(R_WB).inverse());

    // Links: L_i = F_{i-1} Rz(q_i + offset_i), origin at the joint; COM at s_i / 2 where
    // s_i = (a_i, 0, d_i) is the next frame's origin in L_i.
    std::array<Eigen::Vector3d, 4> s, c;
    for (int i = 0; i < 4; ++i) {
      s[i] = Eigen::Vector3d(arm.kinematics.dh[i].a, 0.0, arm.kinematics.dh[i].d);
      c[i] = 0.5 * s[i];
    }
    std::array<Impl::Body, 4> links;
    for (int i = 0; i < num_links; ++i) {
      const auto& dh = arm.kinematics.dh[i];
      links[i].hydro = LinkHydro(arm.link_mass_kg[i], arm.link_volume_m3[i], arm.link_radius_m[i],
                                 s[i].norm(), arm.link_drag_coefficient, rho);
      links[i].fold = FoldAddedMass(links[i].hydro);
      Eigen::Matrix3d R_parent_this;
      Eigen::Vector3d parent_com_to_pivot;
      if (i == 0) {
        R_parent_this = arm.kinematics.X_BM.linear() * Rz(dh.theta_offset);
        parent_com_to_pivot = arm.kinematics.X_BM.translation();
      } else {
        R_parent_this = Rx(arm.kinematics.dh[i - 1].alpha) * Rz(dh.theta_offset);
        parent_com_to_pivot = s[i - 1] - c[i - 1];
      }
      mb->setupRevolute(i, links[i].fold.mass_sim, ToBtVec(links[i].fold.inertia_sim_G), i - 1,
                        ToBtQuat(Eigen::Matrix3d(R_parent_this.transpose())), btVector3(0, 0, 1),
                        ToBtVec(parent_com_to_pivot), ToBtVec(c[i]), true);
      mb->setJointPos(i, q(6 + i));
    }
    mb->finalizeMultiDof();
    mb->setLinearDamping(0);
    mb->setAngularDamping(0);
    mb->setCanSleep(false);
    mb->setHasSelfCollision(false);
    mb->setUseGyroTerm(true);
    const Eigen::Matrix3d R_WB0 = R_WB;
    mb->setBaseVel(ToBtVec(R_WB0 * spec.velocity_B));
    mb->setBaseOmega(ToBtVec(R_WB0 * spec.angular_velocity_B));
    m.dyn->addMultiBody(mb);

    // Colliders: hull box, link capsules.
    auto hull_shape = std::make_unique<btBoxShape>(ToBtVec(0.5 * config.vehicle.hull_size_m));
    auto hull_col = std::make_unique<btMultiBodyLinkCollider>(mb, -1);
    hull_col->setCollisionShape(hull_shape.get());
    mb->setBaseCollider(hull_col.get());
    m.dyn->addCollisionObject(hull_col.get(), kTeamGroup, kWorldGroup);
    veh.shapes.push_back(std::move(hull_shape));
    veh.colliders.push_back(std::move(hull_col));
    for (int i = 0; i < num_links; ++i) {
      // A capsule around the DH segment (sphere centres at its ends, the COM at its middle):
      // an axis-aligned btCapsuleShape{X,,Z} when the segment lies along a link axis, else the
      // same capsule as the convex hull of two spheres (btMultiSphereShape). No compound
      // wrapper: btCompoundCollisionAlgorithm cost more than the capsule test itself.
      const double len = std::max(s[i].norm(), 1e-3);
      const double r = arm.link_radius_m[i];
      const double off_x = std::hypot(s[i].y(), s[i].z()), off_y = std::hypot(s[i].x(), s[i].z()),
                   off_z = std::hypot(s[i].x(), s[i].y());
      std::unique_ptr<btCollisionShape> shape;
      if (off_x < 1e-12) {
        shape = std::make_unique<btCapsuleShapeX>(r, len);
      } else if (off_y < 1e-12) {
        shape = std::make_unique<btCapsuleShape>(r, len);
      } else if (off_z < 1e-12) {
        shape = std::make_unique<btCapsuleShapeZ>(r, len);
      } else {
        const btVector3 centres[2] = {ToBtVec(-c[i]), ToBtVec(s[i] - c[i])};
        const btScalar radii[2] = {r, r};
        shape = std::make_unique<btMultiSphereShape>(centres, radii, 2);
      }
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb, i);
      col->setCollisionShape(shape.get());
      mb->getLink(i).m_collider = col.get();
      m.dyn->addCollisionObject(col.get(), kTeamGroup, kWorldGroup);
      veh.shapes.push_back(std::move(shape));
      veh.colliders.push_back(std::move(col));
    }

    // Joint limits are end stops applied as stiff spring-dampers in StepPhysics (a Bullet
    // btMultiBodyJointLimitConstraint adds two solver rows per joint on every step, limit
    // reached or not: 32 rows for 4 UVMSs, more than the grasps).

    // Hydro bodies.
    hull.mb = mb;
    hull.link = -1;
    hull.cover = CoverBox(config.vehicle.hull_size_m);
    veh.bodies.push_back(static_cast<int>(m.bodies.size()));
    m.bodies.push_back(hull);
    for (int i = 0; i < num_links; ++i) {
      links[i].mb = mb;
      links[i].link = i;
      links[i].cover = CoverCapsule(-c[i], s[i] - c[i], arm.link_radius_m[i]);
      veh.bodies.push_back(static_cast<int>(m.bodies.size()));
      m.bodies.push_back(links[i]);
    }

    // Thrusters and sensors.
    veh.thrusters = std::make_unique<ThrusterBank>(config.vehicle.thrusters);
    veh.nav_noise = std::make_unique<Gaussian>(MixSeed(config.seed, vi, 1));
    veh.ft_noise = std::make_unique<Gaussian>(MixSeed(config.seed, vi, 2));
    veh.joint_noise = std::make_unique<Gaussian>(MixSeed(config.seed, vi, 3));
    Gaussian bias(MixSeed(config.seed, vi, 4));
    veh.ft_bias_force = bias.Vec(config.sensors.ft_force_bias_std_n);
    veh.ft_bias_torque = bias.Vec(config.sensors.ft_torque_bias_std_nm);

    if (num_links == 4) veh.dyn = std::make_unique<ArmDynamics>();

    // End effector in the last link's COM frame.
    const auto& dh3 = arm.kinematics.dh[3];
    veh.pivot_L3 = s[3] - c[3] + Rx(dh3.alpha) * arm.kinematics.X_4E.translation();
    veh.R_L3E = Rx(dh3.alpha) * arm.kinematics.X_4E.linear();
  }
  m.UpdateKinematics();
  for (auto& veh : m.vehicles) {
    veh.mb->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_v);
  }
  // The joint dampers (gearbox friction + servo) are explicit: stable only while h g c < 2 for
  // the joint's effective inverse inertia g = (M^-1)_jj (about 130, 80, 420, 710 1/(kg m^2) for
  // the Alpha 5 class arm at its nominal pose; the wrist rolls a light link about its own axis).
  for (auto& veh : m.vehicles) {
    if (!veh.dyn) continue;
    veh.dyn->Update(*veh.mb);
    for (int i = 0; i < 4; ++i) {
      const double c = arm.joint_damping_nm_s(i) + arm.servo_damping_nms_rad(i);
      const double hgc = m.h * veh.dyn->JointInverseInertia(i) * c;
      if (hgc >= 2.0) {
        throw config::ConfigError(
            config.source_file + ": keys 'arm_model.joint_damping_nm_s[" + std::to_string(i) +
            "]' + 'arm_model.servo_damping_nms_rad[" + std::to_string(i) + "]' = " + std::to_string(c) +
            " N m s/rad: with joint " + std::to_string(i) + "'s effective inertia " +
            std::to_string(1.0 / veh.dyn->JointInverseInertia(i)) + " kg m^2 at the start (vehicle " + veh.name +
            ") the damper is unstable at sim.physics_step_s = " + std::to_string(m.h) + " s (h c / I = " +
            std::to_string(hgc) + " >= 2); lower the damping below " +
            std::to_string(2.0 / (m.h * veh.dyn->JointInverseInertia(i))) + " N m s/rad or the physics step");
      }
    }
  }
  if (m.object) {
    m.object->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_v);
  }

  // ---- grasps: fixed constraints from the last link to the object, at the end effector.
  if (m.object) {
    const Eigen::Isometry3d& X_WO = config.object.X_WO0;
    for (auto& veh : m.vehicles) {
      const Eigen::Vector3d pE_W = m.EndEffectorPosition(veh);
      const Eigen::Matrix3d R_WE = m.EndEffectorRotation(veh);
      veh.pivot_O = X_WO.inverse() * pE_W;
      const Eigen::Matrix3d R_OE = X_WO.linear().transpose() * R_WE;
      if (direct_grasps) {
        GraspRow g;
        g.mb = veh.mb.get();
        g.dyn = veh.dyn.get();
        g.link = 3;
        g.pivot_L = veh.pivot_L3;
        g.R_LE = veh.R_L3E;
        g.pivot_O = veh.pivot_O;
        g.R_OE = R_OE;
        veh.grasp = static_cast<int>(m.grasp_solver->grasps().size());
        m.grasp_solver->grasps().push_back(g);
      } else {
        veh.bullet_grasp = std::make_unique<btMultiBodyFixedConstraint>(
            veh.mb.get(), 3, m.object.get(), -1, ToBtVec(veh.pivot_L3), ToBtVec(veh.pivot_O),
            btMatrix3x3(ToBtQuat(veh.R_L3E)), btMatrix3x3(ToBtQuat(R_OE)));
        veh.bullet_grasp->setMaxAppliedImpulse(1e6);
        m.dyn->addMultiBodyConstraint(veh.bullet_grasp.get());
      }
    }
  }

  // ---- the start must be free of obstacles
  for (size_t vi = 0; vi < m.vehicles.size(); ++vi) {
    for (int bi : m.vehicles[vi].bodies) {
      const double c = m.Clearance(m.bodies[bi]);
      if (c <= 0.0) {
        throw config::ConfigError(
            config.source_file + ": key 'world': an obstacle overlaps vehicle " +
            m.vehicles[vi].name + (bi == m.vehicles[vi].bodies[0] ? " (hull)" : " (arm)") +
            " at the start (clearance " + std::to_string(c) +
            " m); move the obstacle or the object's initial_position_m");
      }
    }
  }
  if (m.object_body >= 0 && m.Clearance(m.bodies[m.object_body]) <= 0.0) {
    throw config::ConfigError(config.source_file +
                              ": key 'world': an obstacle overlaps the object at the start; move "
                              "the obstacle or object.initial_position_m");
  }
}

Plant::~Plant() = default;

int Plant::num_vehicles() const { return static_cast<int>(impl_->vehicles.size()); }
const World& Plant::world() const { return *impl_->world; }
Eigen::Matrix<double, 10, 1> Plant::StartConfiguration(int v) const { return impl_->vehicles.at(v).q0; }
void Plant::SetHydroSwitches(const HydroSwitches& s) { impl_->switches = s; }
double Plant::HullSimulatedMass() const { return impl_->bodies[impl_->vehicles[0].bodies[0]].fold.mass_sim; }

Eigen::Isometry3d Plant::EndEffectorPose(int v) const {
  const auto& veh = impl_->vehicles.at(v);
  if (veh.num_links == 0) {
    throw std::logic_error("Plant::EndEffectorPose: vehicle " + veh.name + " has no arm (arm_model: none)");
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = impl_->EndEffectorPosition(veh);
  X.linear() = impl_->EndEffectorRotation(veh);
  return X;
}

void Plant::EnableProfiling(bool on) {
  impl_->profiling = on;
  impl_->profile = StepProfile();
  impl_->dyn->set_profiling(on);
}

Plant::StepProfile Plant::Profile() const {
  StepProfile p = impl_->profile;
  p.grasp_s = impl_->dyn->grasp_seconds();
  p.bullet_s -= p.grasp_s;
  return p;
}

void Plant::SetCommand(int v, const Eigen::VectorXd& thrust_N, const Eigen::Vector4d& tau_Nm) {
  auto& veh = impl_->vehicles.at(v);
  veh.thrust_cmd = thrust_N;
  veh.tau_cmd = tau_Nm.cwiseMax(-config_.arm.joint_torque_limit_nm).cwiseMin(config_.arm.joint_torque_limit_nm);
}

void Plant::SetJointServo(int v, const Eigen::Vector4d& q_ref) {
  auto& veh = impl_->vehicles.at(v);
  veh.servo = true;
  veh.q_ref = q_ref.cwiseMax(config_.arm.joint_lower_rad).cwiseMin(config_.arm.joint_upper_rad);
}

void Plant::ClearJointServo(int v) { impl_->vehicles.at(v).servo = false; }

void Plant::StepPhysics() {
  Impl& m = *impl_;
  const double h = m.h;
  using Clock = std::chrono::steady_clock;
  Clock::time_point t_start, t_bullet, t_after;
  if (m.profiling) t_start = Clock::now();
  CurrentState cur;
  if (m.switches.current) {
    cur.v_WC_W = m.current->VelocityW(t_);
    cur.a_WC_W = m.current->AccelerationW(t_);
  }
  for (auto& veh : m.vehicles) veh.mb->clearForcesAndTorques();
  if (m.object) m.object->clearForcesAndTorques();

  // Hydrodynamics on every body (FoldedHydroWrench), explicit in Bullet's step but second-order
  // in time: the velocity-dependent terms (damping, added-mass Coriolis and Munk moment) are
  // evaluated at the predicted mid-step velocity v + (h/2) a, and the residual added mass at
  // the acceleration extrapolated to this step, a = 2 a[k-1] - a[k-2]. With the plain one-step
  // lag and start-of-step velocities, both terms are first order and each injects energy at a
  // rate of order h (the lag about h |dA| |a|^2, the explicit gyroscopic terms about
  // h |C v|^2 / m): a tumbling BlueROV2 hull without damping gained 4.5% of its kinetic energy in
  // 60 s; with the prediction 0.06% (test/physics/plant_energy_test.cc). The extrapolated lag
  // stays stable: the loop (m + A_max) a[k] = F + |dA| (2 a[k-1] - a[k-2]) has roots of modulus
  // sqrt(|dA| / (m + A_max)) < 1 (0.62 in surge).
  const bool damping = m.switches.damping;
  for (auto& b : m.bodies) {
    BodyState bs;
    bs.R_WB = b.R;
    // Second-order extrapolations to the step being taken (see the comment above the loop).
    Eigen::Vector3d a_pred = b.a_W, alpha_pred = b.alpha_W;
    if (m.accel_history >= 2) {
      a_pred = 2.0 * b.a_W - b.a_W_prev;
      alpha_pred = 2.0 * b.alpha_W - b.alpha_W_prev;
    }
    const Eigen::Vector3d v_mid = b.v + 0.5 * h * a_pred, w_mid = b.w + 0.5 * h * alpha_pred;
    bs.nu << b.R.transpose() * v_mid, b.R.transpose() * w_mid;
    Vector6 wrench;
    if (damping) {
      wrench = FoldedHydroWrench(b.hydro, m.cfg.water, b.fold, bs, cur, b.R.transpose() * a_pred);
    } else {
      HydroParams hp = b.hydro;
      hp.linear_damping.setZero();
      hp.quadratic_damping.setZero();
      wrench = FoldedHydroWrench(hp, m.cfg.water, b.fold, bs, cur, b.R.transpose() * a_pred);
    }
    if (!m.switches.restoring) wrench -= RestoringWrench(b.hydro, m.cfg.water, b.R);
    m.ApplyWrench(b, b.R * wrench.head<3>(), b.R * wrench.tail<3>());
  }

  // Thrusters and joint drives.
  for (auto& veh : m.vehicles) {
    veh.thrusters->Step(veh.thrust_cmd, h);
    const Vector6 tw = veh.thrusters->BodyWrench();
    const Eigen::Matrix3d& R_WB = m.bodies[veh.bodies[0]].R;
    veh.mb->addBaseForce(ToBtVec(Eigen::Vector3d(R_WB * tw.head<3>())));
    veh.mb->addBaseTorque(ToBtVec(Eigen::Vector3d(R_WB * tw.tail<3>())));
    // M at the start of the step: for the grasp solve, and for an engaged end stop.
    bool need_dynamics = veh.has_grasp();
    for (int i = 0; i < veh.num_links && !need_dynamics; ++i) {
      const double q = veh.mb->getJointPos(i);
      need_dynamics = q < m.cfg.arm.joint_lower_rad(i) || q > m.cfg.arm.joint_upper_rad(i);
    }
    if (veh.dyn && need_dynamics) veh.dyn->Update(*veh.mb);
    for (int i = 0; i < veh.num_links; ++i) {
      const double q = veh.mb->getJointPos(i), qd = veh.mb->getJointVel(i);
      // Joint torque = drive (command; in servo mode plus the arm's own position loop, within the
      // torque limit) - gearbox friction + end stops beyond the limits. The gearbox and servo
      // dampers are explicit (checked stable at construction: h g c < 2, with the joint's
      // effective inverse inertia g = (M^-1)_jj). The end stop's damper is not: the wrist rolls
      // a link about its own axis (g ~ 700 1/(kg m^2)), so an explicit stop (c = 5 N m s/rad,
      // h g c = 3.5) sent each bounce back faster than it came in (a free arm on a spinning hull
      // gained 10 J in 2 s). While a stop is engaged, the joint's torque is integrated with the
      // stop's damping implicit for this joint alone (backward Euler in its velocity):
      //   tau = tau_explicit / (1 + h g c_stop).
      // (Its spring stays explicit: symplectic, stable while h^2 g K < 4, 0.14 at the wrist.)
      double drive = veh.tau_cmd(i);
      if (veh.servo) {
        // The arm's own joint loop at the physics rate (firmware), feed-forward included,
        // limited by the joint's torque limit (docs/MODEL.md, "Arm joint drives").
        drive += m.cfg.arm.servo_stiffness_nm_rad(i) * (veh.q_ref(i) - q) -
                 m.cfg.arm.servo_damping_nms_rad(i) * qd;
        drive = std::clamp(drive, -m.cfg.arm.joint_torque_limit_nm(i), m.cfg.arm.joint_torque_limit_nm(i));
      }
      double tau = drive - m.cfg.arm.joint_damping_nm_s(i) * qd;
      // End stops: spring-damper beyond the limit (kEndStopStiffness, kEndStopDamping; the
      // damping only while moving further in).
      const double below = m.cfg.arm.joint_lower_rad(i) - q, above = q - m.cfg.arm.joint_upper_rad(i);
      double c_stop = 0.0;
      if (below > 0) {
        tau += kEndStopStiffness * below;
        if (qd < 0) c_stop = kEndStopDamping;
      }
      if (above > 0) {
        tau -= kEndStopStiffness * above;
        if (qd > 0) c_stop = kEndStopDamping;
      }
      tau -= c_stop * qd;
      const double g = (veh.dyn && c_stop > 0.0) ? veh.dyn->JointInverseInertia(i) : 0.0;
      const double scale = 1.0 / (1.0 + h * g * c_stop);
      tau *= scale;
      veh.tau_applied(i) = drive * scale;
      veh.mb->addJointTorque(i, tau);
    }
    if (veh.has_grasp()) veh.R_WE_step = m.EndEffectorRotation(veh);
  }

  if (m.profiling) t_bullet = Clock::now();
  m.dyn->stepSimulation(h, 0, h);
  if (m.profiling) t_after = Clock::now();
  t_ += h;
  ++steps_;

  // Kinematics at t + h and the finite-difference accelerations of the step just taken (the
  // history starts empty: zero, then first order, then second order).
  for (auto& b : m.bodies) {
    b.a_W_prev = b.a_W;
    b.alpha_W_prev = b.alpha_W;
    b.a_W = b.v;      // previous velocities, temporarily
    b.alpha_W = b.w;
  }
  m.UpdateKinematics();
  for (auto& b : m.bodies) {
    b.a_W = (b.v - b.a_W) / h;
    b.alpha_W = (b.w - b.alpha_W) / h;
  }
  m.accel_history = std::min(m.accel_history + 1, 2);

  // F/T: the constraint reaction on the end effector (body A), accumulated in E (R_WE at the
  // start of the step, the frame the constraint rows were built in).
  for (auto& veh : m.vehicles) {
    Eigen::Vector3d f_W, tq_E;
    if (veh.grasp >= 0) {
      const Vector6d& J = m.grasp_solver->grasps()[veh.grasp].impulse_W;
      f_W = J.head<3>() / h;
      tq_E = veh.R_WE_step.transpose() * J.tail<3>() / h;
    } else if (veh.bullet_grasp) {
      // Bullet: linear rows along the W axes, angular rows along the axes of E; the impulse of
      // a row acts on body A (the last link) along +normal, on B along -normal.
      for (int i = 0; i < 3; ++i) {
        f_W(i) = veh.bullet_grasp->getAppliedImpulse(i) / h;
        tq_E(i) = veh.bullet_grasp->getAppliedImpulse(3 + i) / h;
      }
    } else {
      continue;
    }
    veh.ft_force_sum_E += veh.R_WE_step.transpose() * f_W;
    veh.ft_torque_sum_E += tq_E;
    ++veh.ft_count;
  }

  // Collisions with the world: rising edges of contact per body.
  std::set<const btCollisionObject*> now;
  const int nm = m.dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* man = m.dispatcher->getManifoldByIndexInternal(i);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    const btCollisionObject* other =
        a->getUserIndex() == kWorldGroup ? b : (b->getUserIndex() == kWorldGroup ? a : nullptr);
    if (other == nullptr) continue;
    for (int k = 0; k < man->getNumContacts(); ++k) {
      if (man->getContactPoint(k).getDistance() < 0.0) {
        now.insert(other);
        break;
      }
    }
  }
  for (const auto* o : now) {
    if (m.in_contact.count(o) == 0) ++m.collision_count;
  }
  m.in_contact = std::move(now);
  if (m.profiling) {
    const Clock::time_point t_end = Clock::now();
    m.profile.hydro_s += std::chrono::duration<double>(t_bullet - t_start).count();
    m.profile.bullet_s += std::chrono::duration<double>(t_after - t_bullet).count();
    m.profile.other_s += std::chrono::duration<double>(t_end - t_after).count();
    ++m.profile.steps;
  }
}

void Plant::Advance(int n, std::vector<TruthSample>* truth_out) {
  for (int i = 0; i < n; ++i) {
    StepPhysics();
    if (truth_out != nullptr && steps_ % impl_->truth_every == 0) truth_out->push_back(Truth());
  }
}

NavReading Plant::ReadNav(int v) {
  Impl& m = *impl_;
  auto& veh = m.vehicles.at(v);
  const auto& s = m.cfg.sensors;
  const Impl::Body& hull = m.bodies[veh.bodies[0]];
  NavReading r;
  r.p_WB = hull.p + veh.nav_noise->Vec(s.nav_position_noise_m);
  r.rpy = math::WrapRpy(SafeRpy(hull.R) + veh.nav_noise->Vec(s.nav_rpy_noise_rad));
  r.v_WB_B = hull.R.transpose() * hull.v + veh.nav_noise->Vec(s.nav_velocity_noise_m_s);
  r.w_WB_B = hull.R.transpose() * hull.w + veh.nav_noise->Vec(s.nav_angular_velocity_noise_rad_s);
  const auto range = m.world->RangeDown(hull.p, s.altimeter_max_range_m);
  r.altitude = range ? std::max(0.0, *range + (*veh.nav_noise)(s.altimeter_noise_m)) : -1.0;
  return r;
}

FtReading Plant::ReadFt(int v) {
  Impl& m = *impl_;
  auto& veh = m.vehicles.at(v);
  FtReading r;
  if (veh.ft_count > 0) {
    r.force_E = veh.ft_force_sum_E / veh.ft_count;
    r.torque_E = veh.ft_torque_sum_E / veh.ft_count;
  }
  veh.ft_force_sum_E.setZero();
  veh.ft_torque_sum_E.setZero();
  veh.ft_count = 0;
  const auto& s = m.cfg.sensors;
  r.force_E += veh.ft_bias_force + veh.ft_noise->Vec(s.ft_force_noise_n);
  r.torque_E += veh.ft_bias_torque + veh.ft_noise->Vec(s.ft_torque_noise_nm);
  return r;
}

JointReading Plant::ReadJoints(int v) {
  Impl& m = *impl_;
  auto& veh = m.vehicles.at(v);
  const auto& s = m.cfg.sensors;
  JointReading r;
  for (int i = 0; i < 4; ++i) {
    const double q = i < veh.num_links ? veh.mb->getJointPos(i) : 0.0;
    const double qd = i < veh.num_links ? veh.mb->getJointVel(i) : 0.0;
    r.q(i) = q + (*veh.joint_noise)(s.joints_position_noise_rad);
    r.qdot(i) = qd + (*veh.joint_noise)(s.joints_velocity_noise_rad_s);
    r.tau(i) = veh.tau_applied(i);
  }
  return r;
}

TruthSample Plant::Truth() const {
  const Impl& m = *impl_;
  TruthSample t;
  t.t = t_;
  if (m.object) {
    const Impl::Body& o = m.bodies[m.object_body];
    t.has_object = true;
    t.p_WO = o.p;
    t.rpy_WO = SafeRpy(o.R);
    t.v_WO_W = o.v;
    t.w_WO_W = o.w;
    t.object_clearance = m.Clearance(o);
  }
  t.min_clearance = t.object_clearance;
  for (const auto& veh : m.vehicles) {
    const Impl::Body& hull = m.bodies[veh.bodies[0]];
    t.p_WB.push_back(hull.p);
    t.rpy_WB.push_back(SafeRpy(hull.R));
    t.v_WB_B.push_back(hull.R.transpose() * hull.v);
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (int i = 0; i < veh.num_links; ++i) q(i) = veh.mb->getJointPos(i);
    t.q_m.push_back(q);
    t.thrust.push_back(veh.thrusters->Thrust());
    double c = 1e9;
    for (int bi : veh.bodies) c = m.Clearance(m.bodies[bi], c);
    t.vehicle_clearance.push_back(c);
    t.min_clearance = std::min(t.min_clearance, c);
    if (veh.has_grasp()) {
      const Impl::Body& o = m.bodies[m.object_body];
      const Eigen::Vector3d a = m.EndEffectorPosition(veh);
      const Eigen::Vector3d b = o.p + o.R * veh.pivot_O;
      t.max_grasp_error = std::max(t.max_grasp_error, (a - b).norm());
    }
  }
  t.current_W = m.current->VelocityW(t_);
  t.collision_count = m.collision_count;
  return t;
}

Plant::HullKinematics Plant::Hull(int v) const {
  const Impl& m = *impl_;
  const Impl::Body& hull = m.bodies[m.vehicles.at(v).bodies[0]];
  HullKinematics k;
  k.p_WB = hull.p;
  k.R_WB = hull.R;
  k.v_WB_W = hull.v;
  k.w_WB_B = hull.R.transpose() * hull.w;
  return k;
}

EnergySample Plant::Energy() const {
  const Impl& m = *impl_;
  EnergySample e;
  const double g = m.cfg.water.g;
  const double rho = m.cfg.water.rho_water;
  for (const auto& b : m.bodies) {
    const Eigen::Vector3d vb = b.R.transpose() * b.v, wb = b.R.transpose() * b.w;
    const auto& A = b.hydro.added_mass_diag;
    e.kinetic += 0.5 * (b.hydro.mass * vb.squaredNorm() + vb.dot(A.head<3>().cwiseProduct(vb)) +
                        wb.dot((b.hydro.inertia_diag_G + A.tail<3>()).cwiseProduct(wb)));
    // NED: z is depth. Gravity does work m g dz; buoyancy -rho V g dz at the CoB.
    e.potential += -b.hydro.mass * g * b.p.z() + rho * b.hydro.volume * g * (b.p + b.R * b.hydro.r_BB_B).z();
  }
  return e;
}

}  // namespace uvms::plant

