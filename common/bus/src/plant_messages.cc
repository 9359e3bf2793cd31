#include "uvms/bus/plant_messages.h"

#include "uvms/bus/sensor_messages.h"

#include <algorithm>
#include <utility>

namespace uvms::bus {
namespace {

void Copy3(double* dst, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) dst[i] = v(i);
}

}  // namespace

truth_t ToTruthMessage(const TruthValues& s, const std::vector<std::string>& names,
                       int64_t tick, int rejected) {
  truth_t m{};
  m.utime = ToUtime(s.t);
  m.tick = tick;
  m.has_object = s.has_object;
  Copy3(m.object_position, s.p_WO);
  Copy3(m.object_rpy, s.rpy_WO);
  Copy3(m.object_velocity, s.v_WO_W);
  Copy3(m.object_angular_velocity, s.w_WO_W);
  const int n = static_cast<int>(s.p_WB.size());
  m.num_vehicles = n;
  // Rectangular arrays: the largest count of any vehicle, shorter rows padded with zeros.
  int num_joints = 0, num_thrusters = 0;
  for (int v = 0; v < n; ++v) {
    num_joints = std::max(num_joints, static_cast<int>(s.q_m[v].size()));
    num_thrusters = std::max(num_thrusters, static_cast<int>(s.thrust[v].size()));
  }
  m.num_joints = num_joints;
  m.num_thrusters = num_thrusters;
  for (int v = 0; v < n; ++v) {
    m.vehicle_name.push_back(names[static_cast<size_t>(v)]);
    m.vehicle_position.push_back({s.p_WB[v].x(), s.p_WB[v].y(), s.p_WB[v].z()});
    m.vehicle_rpy.push_back({s.rpy_WB[v].x(), s.rpy_WB[v].y(), s.rpy_WB[v].z()});
    m.vehicle_velocity.push_back({s.v_WB_B[v].x(), s.v_WB_B[v].y(), s.v_WB_B[v].z()});
    std::vector<double> q(static_cast<size_t>(num_joints), 0.0);
    for (Eigen::Index j = 0; j < s.q_m[v].size(); ++j) q[static_cast<size_t>(j)] = s.q_m[v](j);
    m.joint_position.push_back(std::move(q));
    std::vector<double> f(static_cast<size_t>(num_thrusters), 0.0);
    for (Eigen::Index j = 0; j < s.thrust[v].size(); ++j) f[static_cast<size_t>(j)] = s.thrust[v](j);
    m.thrust.push_back(std::move(f));
    m.vehicle_clearance.push_back(s.vehicle_clearance[v]);
  }
  Copy3(m.current_velocity, s.current_W);
  m.min_clearance = s.min_clearance;
  m.object_clearance = s.has_object ? s.object_clearance : -1.0;
  m.collision_count = s.collision_count;
  m.max_grasp_error = s.max_grasp_error;
  m.rejected_cmd_count = rejected;
  return m;
}

wrench_t ToWrenchMessage(int64_t utime, const Eigen::Vector3d& force_E,
                         const Eigen::Vector3d& torque_E) {
  wrench_t m{};
  m.utime = utime;
  Copy3(m.force, force_E);
  Copy3(m.torque, torque_E);
  return m;
}

joint_state_t ToJointStateMessage(int64_t utime, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& qdot, const Eigen::VectorXd& tau) {
  joint_state_t m{};
  m.utime = utime;
  m.num_joints = static_cast<int32_t>(q.size());
  m.position.assign(q.data(), q.data() + q.size());
  m.velocity.assign(qdot.data(), qdot.data() + qdot.size());
  m.effort.assign(tau.data(), tau.data() + tau.size());
  return m;
}

modem_geometry_t ToModemGeometryMessage(int64_t utime, int64_t tick,
                                        const std::vector<Eigen::Vector3d>& p_WB) {
  modem_geometry_t m{};
  m.utime = utime;
  m.tick = tick;
  m.num_modems = static_cast<int32_t>(p_WB.size());
  m.position.assign(p_WB.size(), std::vector<double>(3, 0.0));
  for (size_t v = 0; v < p_WB.size(); ++v) {
    for (int i = 0; i < 3; ++i) m.position[v][static_cast<size_t>(i)] = p_WB[v](i);
  }
  return m;
}

std::vector<Eigen::Vector3d> ModemPositions(const modem_geometry_t& m) {
  std::vector<Eigen::Vector3d> p;
  for (int v = 0; v < m.num_modems; ++v) {
    p.emplace_back(m.position[v][0], m.position[v][1], m.position[v][2]);
  }
  return p;
}

}  // namespace uvms::bus
