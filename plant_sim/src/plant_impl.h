#pragma once
// Plant::Impl: the plant's state (Bullet's world and bodies, the hydrodynamic bodies with their
// kinematics cache, the vehicles' actuators and sensor accumulators) and the steps that build
// it (plant_build.cc) and advance it (plant_step.cc); the readings are in plant_readings.cc.
// Internal to the plant (plant_sim/src).
#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <array>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "arm_dynamics.h"
#include "uvms/common/eigen_types.h"
#include "bullet_conversions.h"
#include "cover_spheres.h"
#include "grasp_solver.h"
#include "uvms/common/random.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/world_bullet.h"

namespace uvms::plant {
namespace internal {

inline constexpr int kWorldGroup = 1;  // collision filter: the static world
inline constexpr int kTeamGroup = 2;   // hulls, links, object: collide with the world only

}  // namespace internal

struct Plant::Impl {
  using ArmDynamics = internal::ArmDynamics;
  using CoverSphere = internal::CoverSphere;
  using Gaussian = random::Gaussian;
  using GraspSolver = internal::GraspSolver;
  using GraspWorld = internal::GraspWorld;

  // One hydrodynamic body: a base (link = -1) or a link of a multibody.
  struct Body {
    HydroParams hydro;
    AddedMassFolding fold;
    btMultiBody* mb = nullptr;
    int link = -1;
    std::vector<CoverSphere> cover;  // in the body's (COM) frame
    // Per cover sphere, the centre (W) and a lower bound of World::Distance there from the last
    // query (Clearance); the world is static, so d(c) >= d_last - |c - c_last| (1-Lipschitz).
    mutable std::vector<Eigen::Vector3d> cover_last_c;
    mutable std::vector<double> cover_last_d;
    // Kinematics cache at the current time: COM position, rotation, linear and angular
    // velocity of the COM frame, all in W (UpdateKinematics).
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    // Finite-difference accelerations (W) over the last two steps, [k-1] and [k-2]: the
    // inertial acceleration of the COM and the angular acceleration.
    Eigen::Vector3d a_W = Eigen::Vector3d::Zero(), a_W_prev = Eigen::Vector3d::Zero();
    Eigen::Vector3d alpha_W = Eigen::Vector3d::Zero(), alpha_W_prev = Eigen::Vector3d::Zero();
  };

  struct Vehicle {
    std::string name;
    int num_links = 0;  // the arm's joints (arm_model.dh rows), 0 for hull_only
    std::unique_ptr<btMultiBody> mb;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
    std::unique_ptr<btMultiBodyFixedConstraint> bullet_grasp;  // sim.grasp_solver: bullet
    int grasp = -1;  // index into GraspSolver::grasps() (direct solver)
    // The vehicle's own thrusters (its vehicle model's layout): thrust_cmd has
    // thrusters->size() entries.
    std::unique_ptr<ThrusterBank> thrusters;
    Eigen::VectorXd thrust_cmd;
    // Joint drives: m = the arm model's DH rows entries (joint_count), also for hull_only.
    int joint_count = 0;
    math::ArmVector tau_cmd;
    math::ArmVector tau_applied;
    bool servo = false;                            // joint-servo mode (SetJointServo)
    math::ArmVector q_ref;
    Eigen::Vector3d pivot_L3 = Eigen::Vector3d::Zero();  // E in the last link's COM frame
    Eigen::Matrix3d R_L3E = Eigen::Matrix3d::Identity();
    Eigen::Vector3d pivot_O = Eigen::Vector3d::Zero();   // E in the object frame
    Eigen::Matrix3d R_WE_step = Eigen::Matrix3d::Identity();  // R_WE at the start of the step
    Eigen::Vector3d ft_force_sum_E = Eigen::Vector3d::Zero();
    Eigen::Vector3d ft_torque_sum_E = Eigen::Vector3d::Zero();
    int ft_count = 0;
    Eigen::Vector3d ft_bias_force = Eigen::Vector3d::Zero();
    Eigen::Vector3d ft_bias_torque = Eigen::Vector3d::Zero();
    std::unique_ptr<Gaussian> nav_noise, ft_noise, joint_noise;
    Eigen::Vector3d hull_size_m = Eigen::Vector3d::Zero();  // the vehicle's own model's
    // Unmodelled Coulomb friction of each joint (truth_perturbation.faults) [N m] and the
    // effective inverse inertia of the joint at the start, (M^-1)_jj [1/(kg m^2)].
    Eigen::VectorXd joint_coulomb_nm;
    Eigen::VectorXd joint_inverse_inertia0;
    std::vector<int> bodies;  // indices into Impl::bodies: hull, link 0..num_links-1
    math::UvmsVector q0;  // 6 + m
    std::unique_ptr<ArmDynamics> dyn;  // vehicles with an arm: M at the start of the step
    bool has_grasp() const { return grasp >= 0 || bullet_grasp != nullptr; }
  };

  PlantConfig cfg;
  std::unique_ptr<World> world;
  // The occupied OctoMap leaves as static triangle meshes with a BVH, one per chunk of
  // kWorldChunkM (world_bullet.h), and their collision objects: a body is tested only against
  // the chunks its AABB overlaps, and within them only against the triangles near it. (10^4
  // separate objects cost O(objects) per step in the AABB update and island manager; measured
  // at > 1 ms per step for the paper's scene.)
  std::vector<WorldCollisionChunk> world_chunks;
  std::vector<std::unique_ptr<btCollisionObject>> world_objects;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<GraspWorld> dyn;
  std::unique_ptr<GraspSolver> grasp_solver;

  std::vector<Vehicle> vehicles;
  std::unique_ptr<btMultiBody> object;
  std::unique_ptr<btBoxShape> object_shape;
  std::unique_ptr<btMultiBodyLinkCollider> object_collider;
  int object_body = -1;
  std::vector<int> object_body_ids;  // {object_body}, for UpdateKinematics
  std::vector<Body> bodies;

  std::unique_ptr<CurrentModel> current;
  HydroSwitches switches;

  std::set<const btCollisionObject*> in_contact;
  int collision_count = 0;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  std::vector<btVector3> link_omega, link_vel;

  bool profiling = false;
  StepProfile profile;

  double h = 0.001;
  bool exponential_dampers = false;  // sim.joint_damper: exponential
  int64_t truth_every = 33;  // physics steps between truth samples (rounded)
  int accel_history = 0;  // steps of acceleration history available (0, 1, 2)

  // Takes everything out of Bullet's world before the members are destroyed (also when the
  // constructor throws half way: every body is owned here before it is added to the world).
  ~Impl();

  // Refreshes the kinematics cache of every body from Bullet's state: one forwardKinematics
  // and one compTreeLinkVelocities per multibody.
  void UpdateKinematics();

  Eigen::Matrix3d EndEffectorRotation(const Vehicle& veh) const {
    return bodies[veh.bodies.back()].R * veh.R_L3E;
  }
  Eigen::Vector3d EndEffectorPosition(const Vehicle& veh) const {
    const Body& l3 = bodies[veh.bodies.back()];
    return l3.p + l3.R * veh.pivot_L3;
  }

  void ApplyWrench(const Body& b, const Eigen::Vector3d& F_W, const Eigen::Vector3d& M_W) {
    if (b.link < 0) {
      b.mb->addBaseForce(internal::ToBtVec(F_W));
      b.mb->addBaseTorque(internal::ToBtVec(M_W));
    } else {
      b.mb->addLinkForce(b.link, internal::ToBtVec(F_W));
      b.mb->addLinkTorque(b.link, internal::ToBtVec(M_W));
    }
  }

  // min(bound, clearance of b) [m], exactly the minimum over b's cover spheres of
  // World::Distance(centre) - r, with fewer queries: the spheres are visited in increasing order
  // of a lower bound of their clearance from the previous query (the world is static and
  // Distance is 1-Lipschitz), a sphere whose bound is not below the best so far is skipped, and
  // each query is capped at the best so far (fewer BVH nodes visited).
  double Clearance(const Body& b, double bound = 1e9) const;

  // ---- construction (plant_build.cc), in the order Plant::Plant calls them
  void LoadWorld(const PlantConfig& config);
  void CreateDynamicsWorld(const PlantConfig& config);
  void AddWorldChunks();
  void AddObject(const PlantConfig& config, bool direct_grasps);
  void AddVehicle(const PlantConfig& config, size_t vi);
  // The arm's DH segments in each link frame: s_i = (a_i, 0, d_i), the next frame's origin in
  // L_i, and the link's COM c_i = s_i / 2.
  struct ArmSegments {
    std::vector<Eigen::Vector3d> s, c;  // one per DH row
  };
  void AddVehicleMultibody(Vehicle& veh, const PlantConfig& config, const VehicleSpec& spec,
                           const Body& hull, const std::vector<Body>& links,
                           const ArmSegments& seg);
  void AddVehicleColliders(Vehicle& veh, const PlantConfig& config, const ArmSegments& seg);
  void AddVehicleBodies(Vehicle& veh, const PlantConfig& config, const ArmSegments& seg, Body hull,
                        std::vector<Body> links);
  void CheckJointDampers(const PlantConfig& config);
  void AddGrasps(const PlantConfig& config, bool direct_grasps);
  void CheckStartClearance(const PlantConfig& config) const;

  // ---- one physics step (plant_step.cc), in the order Plant::StepPhysics calls them
  void ApplyHydrodynamics(double t);
  void ApplyActuators();
  double JointTorque(Vehicle& veh, int i);
  void UpdateAccelerations();
  void AccumulateFt();
  void CountCollisions();
};

}  // namespace uvms::plant
