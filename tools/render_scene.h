#pragma once
/// @file
/// The renderer's model of a run, without OpenGL and without LCM (so that it is unit-tested on
/// its own): what the scene holds (from a scenario config and an OctoMap .bt), one ground-truth
/// sample (SIM_TRUTH as plain data), interpolation between samples, and the camera rigs.
///
/// Frames: W is NED (x north, y east, z down); every position here is in W [m], every rpy is
/// ZYX roll, pitch, yaw [rad] (docs/ICD.md). On screen "up" is -z (towards the surface).
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uvms/common/uvms_kinematics.h"

namespace uvms::tools::render {

/// A sphere obstacle of world.spheres.
struct SphereObstacle {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();  ///< [m]
  double radius_m = 1.0;                               ///< [m]
};

/// A box obstacle of world.boxes (yawed about the world z axis).
struct BoxObstacle {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();    ///< edge lengths along its x, y, z [m]
  double yaw_rad = 0.0;                                ///< about +z of W [rad]
};

/// What the renderer knows of a scenario. Every field has the value used when no config is
/// given (the project's defaults: BlueROV2 Heavy hull, Reach Alpha 5 arm, 1.2 x 1.2 x 0.3 m
/// object), and `has_config` says whether a config supplied them.
struct SceneSpec {
  bool has_config = false;
  std::string config_path;                      ///< the file read, for messages
  std::optional<double> seabed_depth_m;         ///< world.seabed_depth_m [m, z of W]
  std::optional<std::array<Eigen::Vector3d, 2>> bounds_W;  ///< world.bounds_min_m, _max_m [m]
  std::vector<SphereObstacle> spheres;          ///< world.spheres
  std::vector<BoxObstacle> boxes;               ///< world.boxes
  /// vehicle_model.hull_size_m: length (x), width (y), height (z) [m].
  Eigen::Vector3d hull_size_m = Eigen::Vector3d(0.457, 0.575, 0.254);
  /// A vehicle's own vehicles[i].vehicle_model.hull_size_m (a mixed team), by vehicle name.
  std::map<std::string, Eigen::Vector3d> hull_size_by_name;
  /// The hull size of the vehicle named `name` [m].
  const Eigen::Vector3d& HullSize(const std::string& name) const {
    const auto it = hull_size_by_name.find(name);
    return it == hull_size_by_name.end() ? hull_size_m : it->second;
  }
  math::ArmParams arm = math::ReachAlpha5Default();  ///< arm_model geometry
  double arm_link_radius_m = 0.02;              ///< arm_model.link_radius_m (largest) [m]
  Eigen::Vector3d object_size_m = Eigen::Vector3d(1.2, 1.2, 0.3);  ///< object.size_m [m]
  std::string leader_name;                      ///< vehicle with role 'leader' ("" = the first)
  std::optional<Eigen::Vector3d> goal_position_W;  ///< leader's mission.goal_position_m [m]
  Eigen::Vector3d goal_rpy = Eigen::Vector3d::Zero();  ///< leader's mission.goal_rpy_rad [rad]
};

/// Reads the keys listed in SceneSpec from a scenario file (with its includes). Keys that are
/// absent keep their defaults; keys that are present must be well formed.
/// @throws config::ConfigError (file, line and key) on a missing file or a malformed key.
SceneSpec LoadSceneSpec(const std::string& config_path);

/// Occupied leaves of an OctoMap, as axis-aligned cubes, and which of their faces are visible.
struct VoxelCube {
  Eigen::Vector3f center_W = Eigen::Vector3f::Zero();  ///< [m]
  float size_m = 0.1f;                                 ///< edge length [m]
  /// Bit f set when face f (0:+x 1:-x 2:+y 3:-y 4:+z 5:-z) borders free or unknown space.
  uint8_t visible_faces = 0x3f;
};
struct VoxelWorld {
  std::vector<VoxelCube> cubes;  ///< occupied leaves with at least one visible face
  size_t occupied_leaves = 0;    ///< occupied leaves at the depth used
  int depth = 16;                ///< tree depth used (16 = the file's resolution)
  double resolution_m = 0.1;     ///< the file's resolution [m]
  double cube_size_min_m = 0.1;  ///< edge of the smallest cube drawn [m]
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero();  ///< bounding box of the cubes [m]
  Eigen::Vector3d max_W = Eigen::Vector3d::Zero();
};

/// Loads an OctoMap binary file (.bt, as written by uvms_plant --world-out) and lists its
/// occupied leaves. When more than `max_cubes` leaves are occupied, the tree is read at a
/// coarser depth (inner nodes stand for their children, occupied if any child is) until no
/// more than `max_cubes` remain, so big worlds are drawn coarser rather than with holes.
/// Faces between two occupied cells are dropped. @throws std::runtime_error naming the file.
VoxelWorld LoadVoxelWorld(const std::string& bt_path, size_t max_cubes);

/// One vehicle in a ground-truth sample.
struct VehicleSample {
  std::string name;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    ///< hull position [m]
  Eigen::Vector3d rpy_WB = Eigen::Vector3d::Zero();  ///< hull attitude [rad]
  Eigen::VectorXd q_m;  ///< arm joint angles [rad] (SIM_TRUTH's row; the arm's m are drawn)
  double clearance_m = 0.0;                          ///< distance to the nearest obstacle [m]
};

/// One SIM_TRUTH message as plain data (truth_t, docs/ICD.md).
struct TruthSample {
  int64_t utime = 0;  ///< simulation time [us]
  bool has_object = true;
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();    ///< object CoM [m]
  Eigen::Vector3d rpy_WO = Eigen::Vector3d::Zero();  ///< object attitude [rad]
  Eigen::Vector3d v_WO = Eigen::Vector3d::Zero();    ///< object velocity in W [m/s]
  std::vector<VehicleSample> vehicles;
  Eigen::Vector3d v_current_W = Eigen::Vector3d::Zero();  ///< water current at the object [m/s]
  double min_clearance_m = 0.0;   ///< [m]
  int collision_count = 0;        ///< since the start [-]
  double max_grasp_error_m = 0.0;  ///< [m]
  double time_s() const { return static_cast<double>(utime) * 1e-6; }
};

/// The state at time t_s between a (at or before) and b (after): positions, velocities and
/// joint angles linearly, Euler angles along the shorter way round; counters, clearances and
/// names from a. Vehicles are paired by index when both samples list the same names, else a's
/// are returned unchanged. Outside [a, b] the nearer sample is returned.
TruthSample Interpolate(const TruthSample& a, const TruthSample& b, double t_s);

/// The sample at t_s from samples sorted by utime: interpolated between the bracketing pair,
/// clamped to the first/last. `hint` (in/out, may be null) speeds up monotonic queries.
/// @pre samples is not empty.
TruthSample SampleAt(const std::vector<TruthSample>& samples, double t_s, size_t* hint);

/// Index of the leader in `s.vehicles`: the vehicle named `leader_name`, else 0.
size_t LeaderIndex(const TruthSample& s, const std::string& leader_name);

/// A camera: eye and target in W [m], up vector in W (unit), vertical field of view [deg].
struct CameraPose {
  Eigen::Vector3d eye_W = Eigen::Vector3d(-10, 0, -5);
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d up_W = -Eigen::Vector3d::UnitZ();
  double fov_y_deg = 50.0;
};

enum class CameraMode { kChase, kOrbit, kTop, kFixed };
/// "chase", "orbit", "top", "fixed" -> mode; std::nullopt otherwise.
std::optional<CameraMode> ParseCameraMode(const std::string& name);
const char* CameraModeName(CameraMode mode);

/// Moves a camera along a run. Stateful (chase eases its heading so that the picture does not
/// swing with every change of the object's course); feed it frames in time order.
///  - chase: behind the object's direction of travel (its horizontal velocity, smoothed; at
///    rest, the direction to the goal; else north), 7 m back and 3.5 m above, looking at it;
///  - orbit: circling the object at 8 m, 3.5 m above, one turn per 40 s of simulation time;
///  - top: 14 m straight above the object, north up on screen (east to the right);
///  - fixed: one pose for the whole run, framing `region` from above and from the side, so
///    that its longer horizontal extent runs left to right (north or east to the right).
class CameraRig {
 public:
  /// `region_min_W`, `region_max_W`: the box the fixed camera frames (start, goal, path,
  /// obstacles); `goal_W`: used by chase at rest. `aspect` = width / height.
  CameraRig(CameraMode mode, const Eigen::Vector3d& region_min_W,
            const Eigen::Vector3d& region_max_W, std::optional<Eigen::Vector3d> goal_W,
            double aspect);
  /// The pose for the frame at t_s showing object position p_WO with velocity v_WO.
  CameraPose Update(double t_s, const Eigen::Vector3d& p_WO, const Eigen::Vector3d& v_WO);

 private:
  CameraMode mode_;
  Eigen::Vector3d region_min_W_, region_max_W_;
  std::optional<Eigen::Vector3d> goal_W_;
  double aspect_;
  bool has_state_ = false;
  double last_t_s_ = 0.0;
  Eigen::Vector3d heading_W_ = Eigen::Vector3d::UnitX();  ///< chase: unit, horizontal
};

}  // namespace uvms::tools::render
