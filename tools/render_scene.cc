#include "render_scene.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <Eigen/Geometry>
#include <octomap/OcTree.h>

#include "uvms/common/constants.h"
#include "uvms/common/rotation.h"
#include "uvms/config/config.h"
#include "uvms/config/models.h"

namespace uvms::tools::render {
namespace {

using ::uvms::math::kPi;

// Camera rig geometry (see CameraRig in render_scene.h).
constexpr double kChaseBack_m = 7.0;
constexpr double kChaseUp_m = 3.5;
constexpr double kChaseHeadingTau_s = 3.0;  // time constant of the heading's easing
constexpr double kChaseMinSpeed_m_s = 0.03;  // below: the heading is not taken from velocity
constexpr double kOrbitRadius_m = 8.0;
constexpr double kOrbitUp_m = 3.5;
constexpr double kOrbitPeriod_s = 40.0;
constexpr double kTopHeight_m = 14.0;
constexpr double kFixedElevation_rad = 35.0 * kPi / 180.0;
constexpr double kFixedAzimuthOffset_rad = 20.0 * kPi / 180.0;
constexpr double kFixedMargin = 0.90;  // the region fills at most 90 % of the picture
constexpr double kFovY_deg = 50.0;

Eigen::Vector3d SphereCenter(const config::Node& n) { return n["center_m"].AsVector3(); }

}  // namespace

SceneSpec LoadSceneSpec(const std::string& config_path) {
  const config::Node root = config::Node::LoadFile(config_path);
  SceneSpec s;
  s.has_config = true;
  s.config_path = config_path;
  if (root.Has("world")) {
    const config::Node w = root["world"];
    if (w.Has("seabed_depth_m")) s.seabed_depth_m = w["seabed_depth_m"].AsDouble();
    if (w.Has("bounds_min_m") && w.Has("bounds_max_m")) {
      s.bounds_W = std::array<Eigen::Vector3d, 2>{w["bounds_min_m"].AsVector3(),
                                                  w["bounds_max_m"].AsVector3()};
    }
    if (w.Has("spheres")) {
      const config::Node sp = w["spheres"];
      if (!sp.IsSequence()) sp.Fail("a list of {center_m: [x, y, z], radius_m: r}");
      for (size_t i = 0; i < sp.size(); ++i) {
        SphereObstacle o;
        o.center_W = SphereCenter(sp[i]);
        o.radius_m = sp[i]["radius_m"].AsPositive("[m]");
        s.spheres.push_back(o);
      }
    }
    if (w.Has("boxes")) {
      const config::Node b = w["boxes"];
      if (!b.IsSequence()) b.Fail("a list of {center_m, size_m, yaw_rad}");
      for (size_t i = 0; i < b.size(); ++i) {
        BoxObstacle o;
        o.center_W = b[i]["center_m"].AsVector3();
        o.size_m = b[i]["size_m"].AsVector3();
        for (int k = 0; k < 3; ++k) {
          if (!(o.size_m(k) > 0.0)) b[i]["size_m"][k].Fail("a number > 0 [m]");
        }
        o.yaw_rad = b[i].GetDouble("yaw_rad", 0.0);
        s.boxes.push_back(o);
      }
    }
  }
  if (root.Has("vehicle_model.hull_size_m")) {
    const config::Node h = root["vehicle_model.hull_size_m"];
    s.hull_size_m = h.AsVector3();
    for (int k = 0; k < 3; ++k) {
      if (!(s.hull_size_m(k) > 0.0)) h[k].Fail("a number > 0 [m]");
    }
  }
  if (root.Has("arm_model")) {
    const config::ArmModel arm = config::LoadArmModel(root["arm_model"]);
    s.arm = arm.kinematics;
    s.arm_link_radius_m = *std::max_element(arm.link_radius_m.begin(), arm.link_radius_m.end());
  }
  if (root.Has("object.size_m")) {
    const config::Node o = root["object.size_m"];
    s.object_size_m = o.AsVector3();
    for (int k = 0; k < 3; ++k) {
      if (!(s.object_size_m(k) > 0.0)) o[k].Fail("a number > 0 [m]");
    }
  }
  if (root.Has("vehicles")) {
    const config::Node v = root["vehicles"];
    if (!v.IsSequence()) v.Fail("a list of vehicles {name, role, ...}");
    std::optional<size_t> leader;
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i].GetString("role", "") == "leader" && !leader) leader = i;
    }
    if (!leader && v.size() > 0) leader = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      if (!v[i].Has("vehicle_model.hull_size_m")) continue;
      const config::Node h = v[i]["vehicle_model.hull_size_m"];
      const Eigen::Vector3d size = h.AsVector3();
      for (int k = 0; k < 3; ++k) {
        if (!(size(k) > 0.0)) h[k].Fail("a number > 0 [m]");
      }
      s.hull_size_by_name[v[i].GetString("name", "UVMS" + std::to_string(i))] = size;
    }
    if (leader) {
      const config::Node l = v[*leader];
      s.leader_name = l.GetString("name", "UVMS" + std::to_string(*leader));
      if (l.Has("mission.goal_position_m")) {
        s.goal_position_W = l["mission.goal_position_m"].AsVector3();
      }
      if (l.Has("mission.goal_rpy_rad")) s.goal_rpy = l["mission.goal_rpy_rad"].AsVector3();
    }
  }
  return s;
}

VoxelWorld LoadVoxelWorld(const std::string& bt_path, size_t max_cubes) {
  octomap::OcTree tree(0.1);
  if (!tree.readBinary(bt_path)) {
    throw std::runtime_error(bt_path + ": not a readable OctoMap binary tree (.bt); write one "
                             "with `uvms_plant --world-out FILE.bt`");
  }
  VoxelWorld w;
  w.resolution_m = tree.getResolution();
  const int max_depth = static_cast<int>(tree.getTreeDepth());
  // Coarsen until the occupied leaves fit in max_cubes.
  int depth = max_depth;
  size_t count = 0;
  for (; depth >= 1; --depth) {
    count = 0;
    for (auto it = tree.begin_leafs(depth); it != tree.end_leafs(); ++it) {
      if (tree.isNodeOccupied(*it)) ++count;
    }
    if (count <= max_cubes) break;
  }
  w.depth = std::max(depth, 1);
  w.occupied_leaves = count;
  const double cell = w.resolution_m * std::ldexp(1.0, max_depth - w.depth);
  w.cube_size_min_m = cell;
  // Occupied at point p (at the depth drawn)?
  auto occupied = [&](const Eigen::Vector3d& p) {
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z(), w.depth);
    return n != nullptr && tree.isNodeOccupied(n);
  };
  bool first = true;
  for (auto it = tree.begin_leafs(w.depth); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    // Face f borders free space where any cell-sized square across it is not occupied.
    const int n = std::max(1, static_cast<int>(std::lround(size / cell)));
    uint8_t faces = 0;
    for (int f = 0; f < 6; ++f) {
      const int axis = f / 2;
      const double sign = (f % 2 == 0) ? 1.0 : -1.0;
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      bool visible = false;
      for (int i = 0; i < n && !visible; ++i) {
        for (int j = 0; j < n && !visible; ++j) {
          Eigen::Vector3d p = c;
          p(axis) += sign * (0.5 * size + 0.5 * cell);
          p(u) += -0.5 * size + (i + 0.5) * cell;
          p(v) += -0.5 * size + (j + 0.5) * cell;
          if (!occupied(p)) visible = true;
        }
      }
      if (visible) faces |= static_cast<uint8_t>(1u << f);
    }
    if (faces == 0) continue;
    VoxelCube cube;
    cube.center_W = c.cast<float>();
    cube.size_m = static_cast<float>(size);
    cube.visible_faces = faces;
    w.cubes.push_back(cube);
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * size);
    if (first) {
      w.min_W = c - half;
      w.max_W = c + half;
      first = false;
    } else {
      w.min_W = w.min_W.cwiseMin(c - half);
      w.max_W = w.max_W.cwiseMax(c + half);
    }
  }
  return w;
}

namespace {

Eigen::Vector3d InterpolateRpy(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  if (!a.allFinite() || !b.allFinite()) return a;
  const Eigen::Quaterniond qa = math::QuaternionFromRpy(a);
  const Eigen::Quaterniond qb = math::QuaternionFromRpy(b);
  try {
    return math::RpyFromQuaternion(qa.slerp(s, qb));
  } catch (const std::domain_error&) {
    return s < 0.5 ? a : b;  // within 0.5 deg of gimbal lock: no interpolation
  }
}

}  // namespace

TruthSample Interpolate(const TruthSample& a, const TruthSample& b, double t_s) {
  const double ta = a.time_s();
  const double tb = b.time_s();
  if (!(tb > ta) || t_s <= ta) return a;
  if (t_s >= tb) return b;
  const double s = (t_s - ta) / (tb - ta);
  TruthSample out = a;
  out.utime = a.utime + static_cast<int64_t>(std::llround(s * static_cast<double>(b.utime - a.utime)));
  auto lerp = [s](const auto& x, const auto& y) { return (x + s * (y - x)).eval(); };
  out.p_WO = lerp(a.p_WO, b.p_WO);
  out.rpy_WO = InterpolateRpy(a.rpy_WO, b.rpy_WO, s);
  out.v_WO = lerp(a.v_WO, b.v_WO);
  out.v_current_W = lerp(a.v_current_W, b.v_current_W);
  bool same = a.vehicles.size() == b.vehicles.size();
  for (size_t i = 0; same && i < a.vehicles.size(); ++i) {
    same = a.vehicles[i].name == b.vehicles[i].name;
  }
  if (same) {
    for (size_t i = 0; i < a.vehicles.size(); ++i) {
      out.vehicles[i].p_WB = lerp(a.vehicles[i].p_WB, b.vehicles[i].p_WB);
      out.vehicles[i].rpy_WB = InterpolateRpy(a.vehicles[i].rpy_WB, b.vehicles[i].rpy_WB, s);
      if (a.vehicles[i].q_m.size() == b.vehicles[i].q_m.size()) {
        out.vehicles[i].q_m = lerp(a.vehicles[i].q_m, b.vehicles[i].q_m);
      }
    }
  }
  return out;
}

TruthSample SampleAt(const std::vector<TruthSample>& samples, double t_s, size_t* hint) {
  size_t i = (hint != nullptr && *hint < samples.size()) ? *hint : 0;
  if (samples[i].time_s() > t_s) i = 0;
  while (i + 1 < samples.size() && samples[i + 1].time_s() <= t_s) ++i;
  if (hint != nullptr) *hint = i;
  if (i + 1 >= samples.size()) return samples[i];
  return Interpolate(samples[i], samples[i + 1], t_s);
}

size_t LeaderIndex(const TruthSample& s, const std::string& leader_name) {
  for (size_t i = 0; i < s.vehicles.size(); ++i) {
    if (s.vehicles[i].name == leader_name) return i;
  }
  return 0;
}

std::optional<CameraMode> ParseCameraMode(const std::string& name) {
  if (name == "chase") return CameraMode::kChase;
  if (name == "orbit") return CameraMode::kOrbit;
  if (name == "top") return CameraMode::kTop;
  if (name == "fixed") return CameraMode::kFixed;
  return std::nullopt;
}

const char* CameraModeName(CameraMode mode) {
  switch (mode) {
    case CameraMode::kChase: return "chase";
    case CameraMode::kOrbit: return "orbit";
    case CameraMode::kTop: return "top";
    case CameraMode::kFixed: return "fixed";
  }
  return "?";
}

CameraRig::CameraRig(CameraMode mode, const Eigen::Vector3d& region_min_W,
                     const Eigen::Vector3d& region_max_W, std::optional<Eigen::Vector3d> goal_W,
                     double aspect)
    : mode_(mode),
      region_min_W_(region_min_W),
      region_max_W_(region_max_W),
      goal_W_(std::move(goal_W)),
      aspect_(aspect > 0.0 ? aspect : 16.0 / 9.0) {}

CameraPose CameraRig::Update(double t_s, const Eigen::Vector3d& p_WO,
                             const Eigen::Vector3d& v_WO) {
  CameraPose pose;
  pose.fov_y_deg = kFovY_deg;
  const Eigen::Vector3d up_W = -Eigen::Vector3d::UnitZ();  // towards the surface
  switch (mode_) {
    case CameraMode::kChase: {
      // Desired heading: horizontal velocity, else towards the goal, else keep.
      Eigen::Vector3d h(v_WO.x(), v_WO.y(), 0.0);
      bool have = h.allFinite() && h.norm() > kChaseMinSpeed_m_s;
      if (!have && goal_W_) {
        h = Eigen::Vector3d(goal_W_->x() - p_WO.x(), goal_W_->y() - p_WO.y(), 0.0);
        have = h.norm() > 0.5;
      }
      if (have) {
        h.normalize();
        if (!has_state_) {
          heading_W_ = h;
        } else if (t_s > last_t_s_) {
          const double alpha = 1.0 - std::exp(-(t_s - last_t_s_) / kChaseHeadingTau_s);
          const Eigen::Vector3d mixed = heading_W_ + alpha * (h - heading_W_);
          if (mixed.norm() > 1e-6) heading_W_ = mixed.normalized();
        }
      }
      pose.target_W = p_WO;
      pose.eye_W = p_WO - kChaseBack_m * heading_W_ + kChaseUp_m * up_W;
      pose.up_W = up_W;
      break;
    }
    case CameraMode::kOrbit: {
      const double a = 2.0 * kPi * t_s / kOrbitPeriod_s;
      pose.target_W = p_WO;
      pose.eye_W = p_WO + kOrbitRadius_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0) +
                   kOrbitUp_m * up_W;
      pose.up_W = up_W;
      break;
    }
    case CameraMode::kTop: {
      pose.target_W = p_WO;
      pose.eye_W = p_WO + kTopHeight_m * up_W;
      pose.up_W = Eigen::Vector3d::UnitX();  // north up on screen, east to the right
      break;
    }
    case CameraMode::kFixed: {
      const Eigen::Vector3d c = 0.5 * (region_min_W_ + region_max_W_);
      const Eigen::Vector3d ext = (region_max_W_ - region_min_W_).cwiseAbs();
      // Look across the longer horizontal extent so that it runs left to right: from the
      // east looking west when it runs north-south (north to the right), from the south
      // looking north when it runs east-west (east to the right); turned a little for depth.
      const double base = ext.x() >= ext.y() ? -kPi / 2.0 : 0.0;  // azimuth of the view dir
      const double az = base + kFixedAzimuthOffset_rad;
      const Eigen::Vector3d horiz(std::cos(az), std::sin(az), 0.0);
      const Eigen::Vector3d f =
          (std::cos(kFixedElevation_rad) * horiz - std::sin(kFixedElevation_rad) * up_W)
              .normalized();  // forward: horizontal and downwards (+z)
      const Eigen::Vector3d r = f.cross(up_W).normalized();
      const Eigen::Vector3d u = r.cross(f);
      const double ty = std::tan(0.5 * kFovY_deg * kPi / 180.0) * kFixedMargin;
      const double tx = ty * aspect_;
      double d = 3.0;
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d corner((k & 1) ? region_max_W_.x() : region_min_W_.x(),
                                     (k & 2) ? region_max_W_.y() : region_min_W_.y(),
                                     (k & 4) ? region_max_W_.z() : region_min_W_.z());
        const Eigen::Vector3d q = corner - c;
        const double x = q.dot(r), y = q.dot(u), z = q.dot(f);
        d = std::max(d, std::abs(x) / tx - z);
        d = std::max(d, std::abs(y) / ty - z);
      }
      pose.target_W = c;
      pose.eye_W = c - d * f;
      pose.up_W = u;
      break;
    }
  }
  has_state_ = true;
  last_t_s_ = t_s;
  return pose;
}

}  // namespace uvms::tools::render
