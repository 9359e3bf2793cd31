#include "uvms/config/models.h"

#include <cmath>

#include <string>

namespace uvms::config {
namespace {

std::string PerJoint(int m) {
  return "a list of " + std::to_string(m) + " numbers, one per arm joint (arm_model.dh has " +
         std::to_string(m) + " rows)";
}

void RequireJoints(const Node& n, int m, const std::string& what) {
  if (!n.IsSequence() || static_cast<int>(n.size()) != m) {
    n.Fail("a list of " + std::to_string(m) + " " + what + ", one per arm joint (arm_model.dh has " +
           std::to_string(m) + " rows)");
  }
}

std::vector<double> AsPositiveList(const Node& n, int m, const std::string& unit) {
  RequireJoints(n, m, "numbers > 0 " + unit);
  std::vector<double> out(static_cast<size_t>(m));
  for (size_t i = 0; i < out.size(); ++i) out[i] = n[i].AsPositive(unit);
  return out;
}

Eigen::Matrix3d AsRotation(const Node& n) {
  if (!n.IsSequence() || n.size() != 3) n.Fail("a 3x3 rotation matrix (3 rows of 3 numbers)");
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    const auto row = n[r].AsDoubles(3);
    for (int c = 0; c < 3; ++c) R(r, c) = row[c];
  }
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    n.Fail("a proper rotation matrix (orthonormal, determinant +1)");
  }
  return R;
}

}  // namespace

math::ArmVector AsJointVector(const Node& n, int m) {
  if (!n.IsSequence() || static_cast<int>(n.size()) != m) n.Fail(PerJoint(m));
  const auto v = n.AsDoubles(m);
  math::ArmVector out(m);
  for (int i = 0; i < m; ++i) out(i) = v[static_cast<size_t>(i)];
  return out;
}

Eigen::Matrix<double, 6, 1> AsNonNegative6(const Node& n) {
  if (!n.IsSequence() || n.size() != 6) n.Fail("a list of 6 numbers >= 0");
  Eigen::Matrix<double, 6, 1> out;
  for (size_t i = 0; i < 6; ++i) out(i) = n[i].AsNonNegative();
  return out;
}

Eigen::Matrix<double, 6, 1> AsPositive6(const Node& n, const std::string& unit) {
  if (!n.IsSequence() || n.size() != 6) n.Fail("a list of 6 numbers > 0 " + unit);
  Eigen::Matrix<double, 6, 1> out;
  for (size_t i = 0; i < 6; ++i) out(i) = n[i].AsPositive(unit);
  return out;
}

ArmModel LoadArmModel(const Node& n) {
  n.CheckKeys({"mount_position_m", "mount_rotation", "dh", "tool_offset_m", "link_mass_kg",
               "link_volume_m3", "link_radius_m", "link_drag_coefficient", "joint_lower_rad",
               "joint_upper_rad", "joint_torque_limit_nm", "joint_damping_nm_s",
               "nominal_joints_rad", "servo_stiffness_nm_rad", "servo_damping_nms_rad"});
  ArmModel a;
  a.kinematics.X_BM = Eigen::Isometry3d::Identity();
  a.kinematics.X_BM.translation() = n["mount_position_m"].AsVector3();
  a.kinematics.X_BM.linear() = AsRotation(n["mount_rotation"]);
  const Node dh = n["dh"];
  if (!dh.IsSequence() || dh.size() < 1 || dh.size() > static_cast<size_t>(math::kMaxArmJoints)) {
    dh.Fail("a list of 1.." + std::to_string(math::kMaxArmJoints) +
            " DH rows {a, alpha, d, theta_offset}, one per revolute joint");
  }
  const int m = static_cast<int>(dh.size());
  a.kinematics.dh.resize(dh.size());
  for (size_t i = 0; i < dh.size(); ++i) {
    dh[i].CheckKeys({"a", "alpha", "d", "theta_offset"});
    a.kinematics.dh[i].a = dh[i]["a"].AsDouble();
    a.kinematics.dh[i].alpha = dh[i]["alpha"].AsDouble();
    a.kinematics.dh[i].d = dh[i]["d"].AsDouble();
    a.kinematics.dh[i].theta_offset = dh[i]["theta_offset"].AsDouble();
  }
  a.kinematics.X_4E = Eigen::Isometry3d::Identity();
  if (n.Has("tool_offset_m")) a.kinematics.X_4E.translation() = n["tool_offset_m"].AsVector3();
  a.link_mass_kg = AsPositiveList(n["link_mass_kg"], m, "[kg]");
  const Node vol = n["link_volume_m3"];
  RequireJoints(vol, m, "numbers >= 0 [m^3]");
  a.link_volume_m3.resize(static_cast<size_t>(m));
  for (size_t i = 0; i < vol.size(); ++i) a.link_volume_m3[i] = vol[i].AsNonNegative("[m^3]");
  a.link_radius_m = AsPositiveList(n["link_radius_m"], m, "[m]");
  a.link_drag_coefficient =
      n.Has("link_drag_coefficient") ? n["link_drag_coefficient"].AsNonNegative() : 1.0;
  a.joint_lower_rad = AsJointVector(n["joint_lower_rad"], m);
  a.joint_upper_rad = AsJointVector(n["joint_upper_rad"], m);
  for (int i = 0; i < m; ++i) {
    if (!(a.joint_lower_rad(i) < a.joint_upper_rad(i))) {
      n["joint_upper_rad"][i].Fail("a number above joint_lower_rad[" + std::to_string(i) + "]");
    }
  }
  const auto tl = AsPositiveList(n["joint_torque_limit_nm"], m, "[N m]");
  a.joint_torque_limit_nm = math::ArmVector(m);
  for (int i = 0; i < m; ++i) a.joint_torque_limit_nm(i) = tl[static_cast<size_t>(i)];
  const Node jd = n["joint_damping_nm_s"];
  RequireJoints(jd, m, "numbers >= 0 [N m s/rad]");
  a.joint_damping_nm_s = math::ArmVector(m);
  for (int i = 0; i < m; ++i) a.joint_damping_nm_s(i) = jd[i].AsNonNegative("[N m s/rad]");
  a.nominal_joints_rad = AsJointVector(n["nominal_joints_rad"], m);
  a.servo_stiffness_nm_rad = n.Has("servo_stiffness_nm_rad")
                                 ? AsJointVector(n["servo_stiffness_nm_rad"], m)
                                 : math::ArmVector(math::ArmVector::Constant(m, 40.0));
  a.servo_damping_nms_rad = n.Has("servo_damping_nms_rad")
                                ? AsJointVector(n["servo_damping_nms_rad"], m)
                                : math::ArmVector(math::ArmVector::Constant(m, 2.0));
  for (int i = 0; i < m; ++i) {
    if (a.nominal_joints_rad(i) < a.joint_lower_rad(i) || a.nominal_joints_rad(i) > a.joint_upper_rad(i)) {
      n["nominal_joints_rad"][i].Fail("an angle within the joint limits");
    }
  }
  try {
    math::ValidateArmParams(a.kinematics);
  } catch (const std::invalid_argument& e) {
    n.Fail(std::string("a valid arm (") + e.what() + ")");
  }
  return a;
}

std::vector<ThrusterSpec> LoadThrusters(const Node& t) {
  t.CheckKeys({"max_forward_n", "max_reverse_n", "time_constant_s", "layout"});
  const double fwd = t["max_forward_n"].AsPositive("[N]");
  const double rev = t["max_reverse_n"].AsPositive("[N]");
  const double tau = t["time_constant_s"].AsNonNegative("[s]");
  const Node layout = t["layout"];
  if (!layout.IsSequence() || layout.size() < 1) {
    layout.Fail("a list of 1 or more thrusters {position_m, direction} (e.g. BlueROV2 Heavy: "
                "4 horizontal, 4 vertical; BlueROV2 standard: 4 horizontal, 2 vertical)");
  }
  std::vector<ThrusterSpec> out;
  for (size_t i = 0; i < layout.size(); ++i) {
    const Node th = layout[i];
    th.CheckKeys({"position_m", "direction"});
    ThrusterSpec c;
    c.position_B = th["position_m"].AsVector3();
    c.direction_B = th["direction"].AsVector3();
    if (std::abs(c.direction_B.norm() - 1.0) > 1e-6) th["direction"].Fail("a unit vector");
    c.direction_B.normalize();
    c.max_forward_N = fwd;
    c.max_reverse_N = rev;
    c.time_constant_s = tau;
    out.push_back(c);
  }
  return out;
}

Node WithNominalDefaults(const Node& root) {
  Node out = root;
  for (const char* section : {"vehicle_model", "arm_model", "object", "water", "sensors"}) {
    out = out.WithDefault(std::string("nominal.") + section, section);
  }
  if (out.Has("vehicles") && out["vehicles"].IsSequence()) {
    const size_t n = out["vehicles"].size();
    for (size_t i = 0; i < n; ++i) {
      const std::string v = "vehicles[" + std::to_string(i) + "]";
      out = out.WithDefault(v + ".nominal.vehicle_model", v + ".vehicle_model");
    }
  }
  return out;
}

Node BeliefOnly(const Node& root) {
  Node out = WithNominalDefaults(root);
  for (const char* section : {"vehicle_model", "arm_model", "water", "sensors", "current", "world",
                              "truth_perturbation"}) {
    out = out.Without(section);
  }
  if (out.Has("object") && out["object"].IsMap()) {
    for (const std::string& k : out["object"].Keys()) {
      if (k != "initial_position_m" && k != "initial_rpy_rad") out = out.Without("object." + k);
    }
  }
  if (out.Has("vehicles") && out["vehicles"].IsSequence()) {
    for (size_t i = 0; i < out["vehicles"].size(); ++i) {
      out = out.Without("vehicles[" + std::to_string(i) + "].vehicle_model");
    }
  }
  return out;
}

Node NominalVehicleModel(const Node& root, size_t i) {
  const Node v = root["vehicles"][i];
  return v.Has("nominal.vehicle_model") ? v["nominal.vehicle_model"] : root["nominal.vehicle_model"];
}

}  // namespace uvms::config
