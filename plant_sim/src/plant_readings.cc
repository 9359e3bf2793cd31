// The plant's readings: the sensors (navigation, F/T, joints) with their noise and bias, the
// truth and the energy.
#include <algorithm>
#include <cmath>

#include "plant_impl.h"
#include "uvms/common/rotation.h"

namespace uvms::plant {
namespace {

// rpy for logging and navigation, also at gimbal lock (math::RpyFromRotation throws there; a
// plant must not stop because a vehicle pitched through 90 deg): roll is then set to 0.
Eigen::Vector3d SafeRpy(const Eigen::Matrix3d& R) {
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  if (cos_pitch >= math::kGimbalLockCos) return math::RpyFromRotation(R);
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  return Eigen::Vector3d(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
}

}  // namespace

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
  const int nj = veh.joint_count;
  r.q.resize(nj);
  r.qdot.resize(nj);
  r.tau.resize(nj);
  for (int i = 0; i < nj; ++i) {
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
    Eigen::VectorXd q = Eigen::VectorXd::Zero(veh.joint_count);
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
