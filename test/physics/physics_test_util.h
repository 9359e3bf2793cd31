#pragma once

/// @file
/// Helpers of the plant's physics validation tests (test/physics): scenario loading, trim of a
/// UVMS to neutral buoyancy and zero restoring moment, the arm's gravity-compensation torques,
/// the restoring wrench of a whole UVMS, thrust allocation, and an RK4 reference for 1-DoF
/// decay. Everything here is computed from the configuration and common/'s DH kinematics, i.e.
/// independently of the plant's Bullet model that the tests check.

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "uvms/common/rotation.h"
#include "uvms/common/uvms_kinematics.h"
#include "uvms/config/config.h"
#include "uvms/plant/hydrodynamics.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/plant_config.h"

namespace uvms::plant::test {

/// A scenario file of this directory (test/physics).
inline PlantConfig LoadTestConfig(const std::string& name) {
  return LoadPlantConfig(config::Node::LoadFile(std::string(UVMS_PHYSICS_TEST_DIR) + "/" + name));
}

/// A scenario of config/scenarios.
inline PlantConfig LoadScenario(const std::string& name) {
  return LoadPlantConfig(
      config::Node::LoadFile(std::string(UVMS_SOURCE_DIR) + "/config/scenarios/" + name));
}

/// Still water and perfect sensors: constant zero current, no noise, no bias.
inline void MakeStillAndNoiseFree(PlantConfig* c) {
  c->current_model = "constant";
  c->current.constant_v_W.setZero();
  const SensorSpec defaults;
  c->sensors = defaults;
}

/// The start configuration the plant builds for vehicle `v` of a scenario without an object.
inline math::UvmsVector StartQ(const PlantConfig& c, int v) {
  math::UvmsVector q(6 + c.vehicles[v].joints_rad.size());
  q << c.vehicles[v].position_W, 0.0, 0.0, c.vehicles[v].heading_rad, c.vehicles[v].joints_rad;
  return q;
}

/// The scenario's arm with `extra` more joints after its last (m -> m + extra, at most
/// math::kMaxArmJoints): each a 0.08 m link along x of its DH frame, twisted by +pi/2 from the
/// one before (so that consecutive extra joints are not parallel), 0.3 kg, 1.8e-4 m^3, radius
/// 0.02 m, limits +-1.5 rad, 5 N m, damping 0.2 N m s/rad, servo 20 N m/rad and 0.5 N m s/rad,
/// nominal 0. Every vehicle's start joints get a 0 for each. For the tests that the plant
/// builds any number of joints from the DH rows.
inline void AddArmJoints(PlantConfig* c, int extra) {
  ArmModel& a = c->arm;
  const int m0 = a.num_joints();
  const int m = m0 + extra;
  for (int k = 0; k < extra; ++k) {
    a.kinematics.dh.push_back(math::DhRow{0.08, (k % 2 == 0) ? 0.0 : 1.5707963267948966, 0.0, 0.0});
    a.link_mass_kg.push_back(0.3);
    a.link_volume_m3.push_back(1.8e-4);
    a.link_radius_m.push_back(0.02);
  }
  auto grow = [&](math::ArmVector* v, double value) {
    math::ArmVector out = math::ArmVector::Constant(m, value);
    out.head(m0) = *v;
    *v = out;
  };
  grow(&a.joint_lower_rad, -1.5);
  grow(&a.joint_upper_rad, 1.5);
  grow(&a.joint_torque_limit_nm, 5.0);
  grow(&a.joint_damping_nm_s, 0.2);
  grow(&a.nominal_joints_rad, 0.0);
  grow(&a.servo_stiffness_nm_rad, 20.0);
  grow(&a.servo_damping_nms_rad, 0.5);
  for (auto& v : c->vehicles) grow(&v.joints_rad, 0.0);
}

/// Geometry of one UVMS at configuration q, from common/'s DH kinematics: the arm's link
/// centres of mass (midpoints of consecutive DH frame origins, as the plant builds its links),
/// joint axes and pivots (joint j turns about z of DH frame j through its origin), in W.
struct UvmsGeometry {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector3d> link_com_W;  // one per joint of the arm model
  std::vector<Eigen::Vector3d> joint_axis_W;
  std::vector<Eigen::Vector3d> joint_pivot_W;
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
};

inline UvmsGeometry Geometry(const ArmModel& arm, const math::UvmsVector& q) {
  UvmsGeometry g;
  if (arm.num_joints() == 0) {  // arm_model: none
    const Eigen::Isometry3d X_WB = math::VehiclePose(q);
    g.p_WB = X_WB.translation();
    g.R_WB = X_WB.linear();
    return g;
  }
  const math::UvmsFrames f = math::ForwardKinematicsAllFrames(arm.kinematics, q);
  g.p_WB = f.X_WB.translation();
  g.R_WB = f.X_WB.linear();
  const int m = arm.num_joints();
  g.link_com_W.resize(m);
  g.joint_axis_W.resize(m);
  g.joint_pivot_W.resize(m);
  for (int j = 0; j < m; ++j) {
    g.link_com_W[j] = 0.5 * (f.X_Wk[j].translation() + f.X_Wk[j + 1].translation());
    g.joint_axis_W[j] = f.X_Wk[j].linear().col(2);
    g.joint_pivot_W[j] = f.X_Wk[j].translation();
  }
  g.X_WE = f.X_WE;
  return g;
}

/// Net restoring force of link j, weight minus buoyancy, in W (NED: +z is down) [N].
inline Eigen::Vector3d LinkRestoringForceW(const PlantConfig& c, int j) {
  return (c.arm.link_mass_kg[j] - c.water.rho_water * c.arm.link_volume_m3[j]) * c.water.g *
         Eigen::Vector3d::UnitZ();
}

/// Total restoring (gravity + buoyancy) wrench on a whole UVMS at configuration q: force in W
/// [N] and moment about the point `about_W` in W [N m]. Hull: weight at the CoG (the origin),
/// buoyancy at the CoB; links: weight and buoyancy at the link's COM.
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

inline Wrench UvmsRestoringWrench(const PlantConfig& c, const math::UvmsVector& q,
                                  const Eigen::Vector3d& about_W) {
  const UvmsGeometry g = Geometry(c.arm, q);
  const double rho = c.water.rho_water, grav = c.water.g;
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  Wrench w;
  const Eigen::Vector3d f_weight = c.vehicle.hydro.mass * grav * ez;
  const Eigen::Vector3d f_buoy = -rho * c.vehicle.hydro.volume * grav * ez;
  const Eigen::Vector3d p_cob = g.p_WB + g.R_WB * c.vehicle.hydro.r_BB_B;
  w.force += f_weight + f_buoy;
  w.torque += (g.p_WB - about_W).cross(f_weight) + (p_cob - about_W).cross(f_buoy);
  if (!c.hull_only) {
    for (int j = 0; j < c.arm.num_joints(); ++j) {
      const Eigen::Vector3d f = LinkRestoringForceW(c, j);
      w.force += f;
      w.torque += (g.link_com_W[j] - about_W).cross(f);
    }
  }
  return w;
}

/// Trims vehicle model `c->vehicle` (shared by all vehicles) at the level configuration q:
/// flotation is added to (or removed from) the hull so that the whole UVMS has the net
/// buoyancy `net_buoyancy_N` (rho g V - m g, > 0 rises), and the hull's CoB is moved
/// horizontally so that the restoring moment about the hull's CoG vanishes (the CoB stays
/// `cob_height_m` above the CoG). The configured UVMS is 0.06 kg heavy and carries its arm's
/// 0.32 kg (in water) at the bow, so ballast alone (>= 0 kg) cannot trim it: this is what a
/// real vehicle's trim foam does.
inline void Trim(PlantConfig* c, const math::UvmsVector& q, double net_buoyancy_N,
                 double cob_height_m = 0.01) {
  const double rho = c->water.rho_water, grav = c->water.g;
  double links_mass = 0.0, links_volume = 0.0;
  if (!c->hull_only) {
    for (int j = 0; j < c->arm.num_joints(); ++j) {
      links_mass += c->arm.link_mass_kg[j];
      links_volume += c->arm.link_volume_m3[j];
    }
  }
  HydroParams& h = c->vehicle.hydro;
  h.volume = (net_buoyancy_N / grav + h.mass + links_mass) / rho - links_volume;
  // Moment about the hull CoG (level vehicle): the buoyancy rho g V_h at the CoB must balance
  // the links' net weights w_j at their COMs: r_CoB,xy = sum w_j r_j,xy / (rho g V_h).
  const UvmsGeometry g = Geometry(c->arm, q);
  Eigen::Vector3d moment_arm_W = Eigen::Vector3d::Zero();
  if (!c->hull_only) {
    for (int j = 0; j < c->arm.num_joints(); ++j) {
      moment_arm_W += LinkRestoringForceW(*c, j).z() * (g.link_com_W[j] - g.p_WB);
    }
  }
  const Eigen::Vector3d r_W = moment_arm_W / (rho * grav * h.volume);
  Eigen::Vector3d r_B = g.R_WB.transpose() * Eigen::Vector3d(r_W.x(), r_W.y(), 0.0);
  r_B.z() = -cob_height_m;
  h.r_BB_B = r_B;
}

/// Joint torques that hold the arm still against the net weight of its links at q [N m]:
/// tau_j = -sum_{k >= j} a_j . ((c_k - o_j) x f_k).
inline Eigen::VectorXd GravityCompensation(const PlantConfig& c, const math::UvmsVector& q) {
  const UvmsGeometry g = Geometry(c.arm, q);
  const int m = c.arm.num_joints();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(m);
  for (int j = 0; j < m; ++j) {
    for (int k = j; k < m; ++k) {
      tau(j) -= g.joint_axis_W[j].dot((g.link_com_W[k] - g.joint_pivot_W[j]).cross(LinkRestoringForceW(c, k)));
    }
  }
  return tau;
}

/// Thrust setpoints (one per thruster of the layout) that produce the body wrench w_B = [F_B; M_B] exactly (minimum-norm
/// solution of B T = w_B for the configured layout).
inline Eigen::VectorXd Allocate(const PlantConfig& c, const Vector6& w_B) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> B(6, c.vehicle.thrusters.size());
  for (size_t i = 0; i < c.vehicle.thrusters.size(); ++i) {
    const auto& t = c.vehicle.thrusters[i];
    B.col(i) << t.direction_B, t.position_B.cross(t.direction_B);
  }
  return B.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(w_B);
}

/// x(t) of the 1-DoF decay  m_eff dx/dt = -(lin + quad |x|) x + force, x(0) = x0, by RK4 with
/// step dt (the reference of the free-decay and current tests).
inline double Rk4Decay(double m_eff, double lin, double quad, double force, double x0, double t,
                       double dt = 1e-5) {
  auto f = [&](double x) { return (force - (lin + quad * std::abs(x)) * x) / m_eff; };
  double x = x0;
  const int n = static_cast<int>(std::llround(t / dt));
  for (int i = 0; i < n; ++i) {
    const double k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

/// [p_WB; rpy; q_m] of vehicle v from a truth sample.
inline math::UvmsVector TruthQ(const TruthSample& s, int v) {
  math::UvmsVector q(6 + s.q_m[v].size());
  q << s.p_WB[v], s.rpy_WB[v], s.q_m[v];
  return q;
}

}  // namespace uvms::plant::test
