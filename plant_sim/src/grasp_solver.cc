#include "grasp_solver.h"

#include <chrono>
#include <stdexcept>

#include "bullet_conversions.h"
#include "uvms/common/rotation.h"

namespace uvms::plant::internal {

using math::Skew;

void GraspSolver::Solve(double h) {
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
    const int dof = 6 + mb->getNumDofs();
    if (gr.link != mb->getNumLinks() - 1 || gr.dyn->dof != dof) {
      throw std::logic_error("GraspSolver: a grasping vehicle grasps with its arm's last link");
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
    // generalized velocities [w_0; v_0; qdot_0..m-1] (joint j turns about a_j through o_j).
    const ArmDynamics& d = *gr.dyn;  // M and the joint axes at the start of the step
    const Eigen::Vector3d& p_0 = d.p_0;
    const auto& a = d.axis_W;
    const auto& o = d.pivot_W;
    JacobianA& J = jac_[g];
    J.setZero(6, dof);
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
    const Eigen::Map<const Eigen::VectorXd> u_A(mb->getVelocityVector(), dof);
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
    const ArmDynamics::VectorM du_A =
        grasps_[g].dyn->M_chol.BackSolve(l_jt_[g].transpose().lazyProduct(lambda));
    gr.mb->applyDeltaVeeMultiDof(du_A.data(), 1.0);
    jt_lambda_B.noalias() += jb_[g].transpose().lazyProduct(lambda);
  }
  Vector6d du_B;
  du_B.head<3>() = -(R_WO * I_B.cwiseInverse().asDiagonal() * R_WO.transpose()) * jt_lambda_B.head<3>();
  du_B.tail<3>() = -jt_lambda_B.tail<3>() / object_->getBaseMass();
  object_->applyDeltaVeeMultiDof(du_B.data(), 1.0);
}

void GraspWorld::solveConstraints(btContactSolverInfo& info) {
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

}  // namespace uvms::plant::internal
