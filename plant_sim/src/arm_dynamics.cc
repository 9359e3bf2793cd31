#include "arm_dynamics.h"

#include "bullet_conversions.h"
#include "uvms/common/rotation.h"

namespace uvms::plant::internal {

using math::Skew;

void ArmDynamics::Update(const btMultiBody& mb) {
  p_0 = ToEigen(mb.getBasePos());
  // A body's spatial inertia at p_0 (mass m, rotational inertia I_c about its COM c, r = c - p_0)
  //   [[I_c - m S(r) S(r), m S(r)], [-m S(r), m 1]]
  // is summed over links k..m-1 as three parts: the rotational inertia about p_0
  // Ibar = sum (I_c + m (|r|^2 1 - r r^T)), the first moment h = sum m r and the mass; then
  // C_k [a; b] = [Ibar a + h x b; m b - h x a] (3x3 work in place of 6x6 sums and products).
  const int m_links = mb.getNumLinks();
  dof = 6 + m_links;
  std::array<Vector6d, math::kMaxArmJoints> s_axis;
  std::array<Eigen::Matrix3d, math::kMaxArmJoints> Ibar;
  std::array<Eigen::Vector3d, math::kMaxArmJoints> h;
  std::array<double, math::kMaxArmJoints> mass;
  for (int k = 0; k < m_links; ++k) {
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
  for (int k = m_links - 2; k >= 0; --k) {
    Ibar[k] += Ibar[k + 1];
    h[k] += h[k + 1];
    mass[k] += mass[k + 1];
  }
  M = MatrixM::Identity(dof, dof);
  const Eigen::Matrix3d R_W0 = ToEigen(btMatrix3x3(mb.getWorldToBaseRot().inverse()));
  M.topLeftCorner<3, 3>() = Ibar[0] + R_W0 * ToEigen(mb.getBaseInertia()).asDiagonal() * R_W0.transpose();
  M.block<3, 3>(0, 3) = Skew(h[0]);
  M.block<3, 3>(3, 0) = -Skew(h[0]);
  M.block<3, 3>(3, 3) = (mass[0] + mb.getBaseMass()) * Eigen::Matrix3d::Identity();
  for (int j = 0; j < m_links; ++j) {
    const Eigen::Vector3d a = s_axis[j].head<3>(), b = s_axis[j].tail<3>();
    Vector6d Cs;
    Cs << Ibar[j] * a + h[j].cross(b), mass[j] * b - h[j].cross(a);
    M.block<6, 1>(0, 6 + j) = Cs;
    M.block<1, 6>(6 + j, 0) = Cs.transpose();
    for (int i = 0; i <= j; ++i) M(6 + i, 6 + j) = M(6 + j, 6 + i) = s_axis[i].dot(Cs);
  }
  M_chol = BoundedCholesky<kMaxDof>(M);
}

}  // namespace uvms::plant::internal
