#pragma once
/// The plant: N+1 UVMSs (Bullet Featherstone multibodies: floating hull + 4 revolute links),
/// the grasped object (a base-only multibody), fixed grasp constraints, Fossen hydrodynamics
/// on every body, thrusters, joint drives, the OctoMap world, and the sensors. No LCM: the
/// front end (plant_main.cc) moves readings and commands to and from the bus.
#include <array>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/plant/plant_config.h"

namespace uvms::plant {

/// Navigation output of one vehicle (noise included).
struct NavReading {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WB_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero();
  double altitude = -1.0;  ///< range to the seabed [m], -1 if none in range
};

/// Wrist force/torque sensor: the wrench the object exerts on the end effector, in E, about
/// the origin of E, averaged over the sensor period (noise and bias included).
struct FtReading {
  Eigen::Vector3d force_E = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_E = Eigen::Vector3d::Zero();
};

/// The vehicle's m arm joints (its arm model's DH rows; zeros for hull_only).
struct JointReading {
  Eigen::VectorXd q, qdot, tau;
};

/// Ground truth of one instant.
struct TruthSample {
  double t = 0.0;
  bool has_object = false;
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_WO = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WO_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WO_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p_WB, rpy_WB, v_WB_B;
  std::vector<Eigen::VectorXd> q_m;     ///< each vehicle's m joints
  std::vector<Eigen::VectorXd> thrust;  ///< each vehicle's own thrusters
  Eigen::Vector3d current_W = Eigen::Vector3d::Zero();
  std::vector<double> vehicle_clearance;
  double object_clearance = 1e9;
  double min_clearance = 1e9;
  int collision_count = 0;
  double max_grasp_error = 0.0;
};

/// Whole-system mechanical energy bookkeeping (for validation): kinetic energy of every body with
/// its physical inertia M_RB + M_A (diagonal added mass, not the folded one Bullet integrates),
/// and potential energy of gravity (at the CoG) and buoyancy (at the CoB) [J].
struct EnergySample {
  double kinetic = 0.0;
  double potential = 0.0;
};

class Plant {
 public:
  /// Builds the world, places every vehicle on its grasp point, checks the start.
  /// @throws config::ConfigError if the start is not possible (an obstacle overlapping a
  ///         body at the start, a .bt file that cannot be loaded, an arm joint damper that
  ///         would be unstable at the physics step, arm_model: none with an object, ...).
  explicit Plant(const PlantConfig& config);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  int num_vehicles() const;
  double time() const { return t_; }
  int64_t steps() const { return steps_; }
  const PlantConfig& config() const { return config_; }

  /// Sets the actuator setpoints of vehicle `v`, held until the next call. Thrust values are
  /// saturated and lagged by the thruster model, joint torques clamped to their limits.
  /// Preconditions (checked by the front end): sizes num_thrusters(v) and num_joints(v),
  /// finite. @throws std::invalid_argument on other sizes.
  void SetCommand(int v, const Eigen::VectorXd& thrust_N, const Eigen::VectorXd& tau_Nm);
  /// Vehicle v's thruster count (its own vehicle model's layout, its ThrusterBank) and arm
  /// joint count (the arm model's DH rows): what its <V>_CMD must carry.
  int num_thrusters(int v) const;
  int num_joints(int v) const;

  /// Joint-servo mode for vehicle v (as real arms have): from now on the arm's own loop at the
  /// physics rate adds servo_stiffness (q_ref - q) - servo_damping qdot to the commanded joint
  /// torque (then feed-forward), within the torque limits. q_ref is clamped to the joint limits.
  void SetJointServo(int v, const Eigen::VectorXd& q_ref);
  /// Back to torque mode.
  void ClearJointServo(int v);

  /// Advances one physics step h (docs/MODEL.md, "Bullet multibody and constraints").
  void StepPhysics();
  /// Advances `n` physics steps; a TruthSample is appended to `truth_out` (if not null) at each
  /// truth-rate instant passed.
  void Advance(int n, std::vector<TruthSample>* truth_out);

  /// Sensor readings now (noise drawn from the seeded generators). The F/T reading is the mean
  /// of the grasp constraint's reaction on the end effector since the previous ReadFt of that
  /// vehicle, each step's reaction expressed in E at that step (zero, plus bias and noise, if
  /// no step was taken since).
  NavReading ReadNav(int v);
  FtReading ReadFt(int v);
  JointReading ReadJoints(int v);

  TruthSample Truth() const;
  EnergySample Energy() const;

  /// The hull of vehicle v now, cheaply (no clearance queries): what the raw sensor models
  /// sample at every physics step (raw_sensor_suite.h).
  struct HullKinematics {
    Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();      ///< body origin (CoG) in W [m]
    Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  ///< [-]
    Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();    ///< velocity of the origin, in W [m/s]
    Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero();    ///< angular velocity, in B [rad/s]
  };
  HullKinematics Hull(int v) const;

  /// The world (OctoMap) the plant collides with.
  const World& world() const;

  /// Start configuration of vehicle v: [p_WB; rpy; q_m].
  Eigen::VectorXd StartConfiguration(int v) const;  ///< q0, 6 + m entries

  /// Pose X_WE of vehicle v's end effector now, as Bullet's multibody carries it (for
  /// validation against the DH kinematics of common/).
  /// @throws std::logic_error for a vehicle without an arm (arm_model: none).
  Eigen::Isometry3d EndEffectorPose(int v) const;

  /// Test hooks: switch hydrodynamic terms off (default all on). damping = false also drops the
  /// damping of the current's relative velocity; current = false means still water.
  struct HydroSwitches {
    bool restoring = true;
    bool damping = true;
    bool current = true;
  };
  void SetHydroSwitches(const HydroSwitches& s);
  /// Mass of the body as Bullet integrates it (folded added mass) [kg]; 0 = hull of vehicle v.
  double HullSimulatedMass() const;

  /// Wall-clock split of StepPhysics, for benchmarks (bench/uvms_bench_plant). Profiling reads
  /// a steady clock three times per step; it never changes the simulation.
  struct StepProfile {
    int64_t steps = 0;     ///< steps profiled
    double hydro_s = 0;    ///< hydrodynamics, thrusters, joint drives (our code, before Bullet) [s]
    double bullet_s = 0;   ///< Bullet's stepSimulation without the grasp solve [s]
    double grasp_s = 0;    ///< the direct grasp-constraint solve (our code, inside the step) [s]
    double other_s = 0;    ///< after Bullet: kinematics cache, F/T, contacts [s]
  };
  /// Switches profiling on (counters reset to zero) or off.
  void EnableProfiling(bool on);
  StepProfile Profile() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PlantConfig config_;
  double t_ = 0.0;
  int64_t steps_ = 0;
};

}  // namespace uvms::plant
