// Plant::Impl's bookkeeping: taking the bodies out of Bullet's world, the kinematics cache,
// the clearance queries.
#include "plant_impl.h"

#include <algorithm>

namespace uvms::plant {

using internal::ToEigen;

Plant::Impl::~Impl() {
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

void Plant::Impl::UpdateKinematics() {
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

double Plant::Impl::Clearance(const Body& b, double bound) const {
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

}  // namespace uvms::plant
