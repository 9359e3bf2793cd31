#include "uvms/config/models.h"

#include <cmath>

#include <Eigen/SVD>

namespace uvms::config {
namespace {

std::array<double, 4> AsPositive4(const Node& n, const std::string& unit) {
  if (!n.IsSequence() || n.size() != 4) n.Fail("a list of 4 numbers > 0 " + unit);
  std::array<double, 4> out{};
  for (size_t i = 0; i < 4; ++i) out[i] = n[i].AsPositive(unit);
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

Eigen::Vector4d AsVector4(const Node& n) {
  const auto v = n.AsDoubles(4);
  return Eigen::Vector4d(v[0], v[1], v[2], v[3]);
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
  if (!dh.IsSequence() || dh.size() != 4) dh.Fail("a list of 4 DH rows {a, alpha, d, theta_offset}");
  for (size_t i = 0; i < 4; ++i) {
    dh[i].CheckKeys({"a", "alpha", "d", "theta_offset"});
    a.kinematics.dh[i].a = dh[i]["a"].AsDouble();
    a.kinematics.dh[i].alpha = dh[i]["alpha"].AsDouble();
    a.kinematics.dh[i].d = dh[i]["d"].AsDouble();
    a.kinematics.dh[i].theta_offset = dh[i]["theta_offset"].AsDouble();
  }
  a.kinematics.X_4E = Eigen::Isometry3d::Identity();
  if (n.Has("tool_offset_m")) a.kinematics.X_4E.translation() = n["tool_offset_m"].AsVector3();
  a.link_mass_kg = AsPositive4(n["link_mass_kg"], "[kg]");
  const Node vol = n["link_volume_m3"];
  if (!vol.IsSequence() || vol.size() != 4) vol.Fail("a list of 4 numbers >= 0 [m^3]");
  for (size_t i = 0; i < 4; ++i) a.link_volume_m3[i] = vol[i].AsNonNegative("[m^3]");
  a.link_radius_m = AsPositive4(n["link_radius_m"], "[m]");
  a.link_drag_coefficient =
      n.Has("link_drag_coefficient") ? n["link_drag_coefficient"].AsNonNegative() : 1.0;
  a.joint_lower_rad = AsVector4(n["joint_lower_rad"]);
  a.joint_upper_rad = AsVector4(n["joint_upper_rad"]);
  for (int i = 0; i < 4; ++i) {
    if (!(a.joint_lower_rad(i) < a.joint_upper_rad(i))) {
      n["joint_upper_rad"][i].Fail("a number above joint_lower_rad[" + std::to_string(i) + "]");
    }
  }
  const auto tl = AsPositive4(n["joint_torque_limit_nm"], "[N m]");
  a.joint_torque_limit_nm = Eigen::Vector4d(tl[0], tl[1], tl[2], tl[3]);
  const Node jd = n["joint_damping_nm_s"];
  if (!jd.IsSequence() || jd.size() != 4) jd.Fail("a list of 4 numbers >= 0 [N m s/rad]");
  for (int i = 0; i < 4; ++i) a.joint_damping_nm_s(i) = jd[i].AsNonNegative("[N m s/rad]");
  a.nominal_joints_rad = AsVector4(n["nominal_joints_rad"]);
  if (n.Has("servo_stiffness_nm_rad")) a.servo_stiffness_nm_rad = AsVector4(n["servo_stiffness_nm_rad"]);
  if (n.Has("servo_damping_nms_rad")) a.servo_damping_nms_rad = AsVector4(n["servo_damping_nms_rad"]);
  for (int i = 0; i < 4; ++i) {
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
  if (!layout.IsSequence() || layout.size() != 8) {
    layout.Fail("a list of 8 thrusters (BlueROV2 Heavy: 4 horizontal, 4 vertical)");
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
  Eigen::Matrix<double, 6, 8> B;
  for (int i = 0; i < 8; ++i) {
    B.col(i).head<3>() = out[i].direction_B;
    B.col(i).tail<3>() = out[i].position_B.cross(out[i].direction_B);
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 8>> svd(B);
  if (svd.singularValues()(5) < 1e-3) {
    layout.Fail("a thruster layout whose allocation matrix has rank 6 (fully actuated)");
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
