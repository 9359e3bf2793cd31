// Plant::Plant: the scene built from a PlantConfig in named steps (the world and its collision
// chunks, Bullet's world, the object, each vehicle, the grasps), and the checks of the start.
// The order of the Bullet calls is the order of the bodies in Bullet's world, which the
// results depend on: keep it.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bullet_conversions.h"
#include "plant_impl.h"
#include "uvms/common/placement.h"
#include "uvms/common/rotation.h"
#include "uvms/plant/world_bullet.h"

namespace uvms::plant {

using internal::CoverBox;
using internal::CoverCapsule;
using internal::GraspRow;
using internal::kGraspErp;
using internal::kTeamGroup;
using internal::kWorldGroup;
using internal::Rx;
using internal::Rz;
using internal::ToBtQuat;
using internal::ToBtVec;
using random::MixSeed;

namespace {

// Edge of the cubes the world's collision mesh is split into [m] (a broadphase granularity,
// no physics): small enough that bodies in open water overlap no chunk, large enough that a
// 0.1 m world stays at a few hundred collision objects.
constexpr double kWorldChunkM = 4.0;

// Hydrodynamic parameters of an arm link modelled as a cylinder of radius r along its DH
// segment of length L: isotropic added mass rho V (transverse value of a cylinder), cross-flow
// quadratic drag 0.5 rho Cd 2r L on every axis, rotational drag of a spinning rod.
HydroParams LinkHydro(double mass, double volume, double radius, double length, double cd,
                      double rho) {
  HydroParams h;
  h.mass = mass;
  h.volume = volume;
  const double L = std::max(length, 2.0 * radius);
  const double I_t = mass * (3.0 * radius * radius + L * L) / 12.0;
  h.inertia_diag_G = Eigen::Vector3d(I_t, I_t, I_t);
  const double ma = rho * volume;
  h.added_mass_diag << ma, ma, ma, ma * L * L / 12.0, ma * L * L / 12.0, ma * L * L / 12.0;
  const double dq = 0.5 * rho * cd * 2.0 * radius * L;
  const double dr = 0.5 * rho * cd * 2.0 * radius * std::pow(L, 4) / 32.0;
  h.quadratic_damping << dq, dq, dq, dr, dr, dr;
  return h;
}

// The combinations of keys that the config loader cannot refuse on its own.
void CheckPlantConfig(const PlantConfig& config) {
  if (config.hull_only && config.object.present) {
    throw config::ConfigError(config.source_file +
                              ": key 'arm_model': 'none' (a vehicle without an arm) cannot "
                              "grasp the object; remove 'object' or give an arm model");
  }
  if (config.sim.grasp_solver != "direct" && config.sim.grasp_solver != "bullet") {
    throw config::ConfigError(config.source_file + ": key 'sim.grasp_solver': expected 'direct' "
                              "or 'bullet', got '" + config.sim.grasp_solver + "'");
  }
}

// Start configuration q = [position; rpy; joints] of a vehicle: on its grasp point when there
// is an object (common/src/placement.cc), else as given.
math::UvmsVector StartPose(const PlantConfig& config, const VehicleSpec& spec) {
  const int m = config.arm.num_joints();
  math::UvmsVector q(6 + m);
  if (config.object.present) {
    const double heading = std::isnan(spec.heading_rad)
                               ? math::DefaultGraspHeading(config.object.X_WO0, spec.grasp_point_O)
                               : spec.heading_rad;
    q = math::PlaceOnGrasp(config.arm.kinematics, spec.joints_rad, config.object.X_WO0,
                           spec.grasp_point_O, heading).q;
  } else {
    q << spec.position_W, 0.0, 0.0, spec.heading_rad, spec.joints_rad;
  }
  if (config.hull_only) q.tail(m).setZero();
  return q;
}

}  // namespace

Plant::Plant(const PlantConfig& config) : impl_(std::make_unique<Impl>()), config_(config) {
  Impl& m = *impl_;
  m.cfg = config;
  m.h = config.sim.physics_step_s;
  m.exponential_dampers = config.sim.joint_damper == "exponential";
  m.truth_every = std::max<int64_t>(
      1, static_cast<int64_t>(std::llround(1.0 / (config.sim.truth_rate_hz * m.h))));
  CheckPlantConfig(config);
  const bool direct_grasps = config.sim.grasp_solver == "direct";

  m.LoadWorld(config);
  m.CreateDynamicsWorld(config);
  m.AddWorldChunks();
  m.current = MakeCurrentModel(config.current_model, config.current);
  if (config.object.present) m.AddObject(config, direct_grasps);
  for (size_t vi = 0; vi < config.vehicles.size(); ++vi) m.AddVehicle(config, vi);

  m.UpdateKinematics();
  for (auto& veh : m.vehicles) {
    veh.mb->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_v);
  }
  m.CheckJointDampers(config);
  if (m.object) {
    m.object->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_v);
    m.AddGrasps(config, direct_grasps);
  }
  m.CheckStartClearance(config);
}

void Plant::Impl::LoadWorld(const PlantConfig& config) {
  if (config.world_bt_file) {
    try {
      world = std::make_unique<World>(World::Load(*config.world_bt_file, config.world.max_distance_m));
    } catch (const std::exception& e) {
      throw config::ConfigError(config.source_file + ": key 'world.octomap_file': " + e.what());
    }
  } else {
    world = std::make_unique<World>(World::Rasterize(config.world));
  }
}

void Plant::Impl::CreateDynamicsWorld(const PlantConfig& config) {
  collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  dyn = std::make_unique<GraspWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                     collision_config.get());
  dyn->setGravity(btVector3(0, 0, 0));  // gravity and buoyancy are applied by the hydro model
  dyn->setForceUpdateAllAabbs(false);   // the world's chunks never move: skip their AABBs
  dyn->getSolverInfo().m_numIterations = config.sim.solver_iterations;
  dyn->getSolverInfo().m_erp = kGraspErp;
  dyn->getSolverInfo().m_erp2 = kGraspErp;
  dyn->getSolverInfo().m_globalCfm = 0.0;
}

// The world's collision chunks (world_bullet.h) as static collision objects, in key order.
void Plant::Impl::AddWorldChunks() {
  world_chunks = MakeCollisionChunks(*world, kWorldChunkM);
  for (const auto& chunk : world_chunks) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(chunk.shape.get());
    obj->setWorldTransform(btTransform::getIdentity());
    obj->setUserIndex(kWorldGroup);
    // Static and never active: Bullet then skips its AABB update every step (it treats a plain
    // btCollisionObject as active); the team's bodies never sleep, so contacts still happen.
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    obj->setActivationState(ISLAND_SLEEPING);
    dyn->addCollisionObject(obj.get(), kWorldGroup, kTeamGroup);
    world_objects.push_back(std::move(obj));
  }
}

// The object: a base-only multibody so that both sides of a grasp use one frame convention.
void Plant::Impl::AddObject(const PlantConfig& config, bool direct_grasps) {
  Body b;
  b.hydro = config.object.hydro;
  b.fold = FoldAddedMass(b.hydro);
  object = std::make_unique<btMultiBody>(0, b.fold.mass_sim, ToBtVec(b.fold.inertia_sim_G), false, false);
  object->setBasePos(ToBtVec(config.object.X_WO0.translation()));
  object->setWorldToBaseRot(ToBtQuat(config.object.X_WO0.linear()).inverse());
  object->finalizeMultiDof();
  object->setLinearDamping(0);
  object->setAngularDamping(0);
  object->setCanSleep(false);
  dyn->addMultiBody(object.get());
  object_shape = std::make_unique<btBoxShape>(ToBtVec(0.5 * config.object.size_m));
  object_collider = std::make_unique<btMultiBodyLinkCollider>(object.get(), -1);
  object_collider->setCollisionShape(object_shape.get());
  object_collider->setWorldTransform(object->getBaseWorldTransform());
  object->setBaseCollider(object_collider.get());
  dyn->addCollisionObject(object_collider.get(), kTeamGroup, kWorldGroup);
  b.mb = object.get();
  b.link = -1;
  b.cover = CoverBox(config.object.size_m);
  object_body = static_cast<int>(bodies.size());
  object_body_ids = {object_body};
  bodies.push_back(b);
  if (direct_grasps) {
    grasp_solver = std::make_unique<GraspSolver>(object.get());
    dyn->SetGraspSolver(grasp_solver.get());
  }
}

void Plant::Impl::AddVehicle(const PlantConfig& config, size_t vi) {
  const VehicleSpec& spec = config.vehicles[vi];
  const ArmModel& arm = config.arm;
  const int m = arm.num_joints();
  const int num_links = config.hull_only ? 0 : m;
  vehicles.emplace_back();  // owned by Impl before anything reaches Bullet's world
  Vehicle& veh = vehicles.back();
  veh.name = spec.name;
  veh.num_links = num_links;
  veh.joint_count = m;
  veh.tau_cmd = math::ArmVector::Zero(m);
  veh.tau_applied = math::ArmVector::Zero(m);
  veh.q_ref = math::ArmVector::Zero(m);
  veh.q0 = StartPose(config, spec);

  // Links: L_i = F_{i-1} Rz(q_i + offset_i), origin at the joint; COM at s_i / 2 where
  // s_i = (a_i, 0, d_i) is the next frame's origin in L_i.
  ArmSegments seg;
  seg.s.resize(static_cast<size_t>(m));
  seg.c.resize(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) {
    seg.s[i] = Eigen::Vector3d(arm.kinematics.dh[i].a, 0.0, arm.kinematics.dh[i].d);
    seg.c[i] = 0.5 * seg.s[i];
  }
  Body hull;
  hull.hydro = config.VehicleModelOf(vi).hydro;
  veh.hull_size_m = config.VehicleModelOf(vi).hull_size_m;
  hull.fold = FoldAddedMass(hull.hydro);
  std::vector<Body> links(static_cast<size_t>(num_links));
  for (int i = 0; i < num_links; ++i) {
    links[i].hydro = LinkHydro(arm.link_mass_kg[i], arm.link_volume_m3[i], arm.link_radius_m[i],
                               seg.s[i].norm(), arm.link_drag_coefficient, config.water.rho_water);
    links[i].fold = FoldAddedMass(links[i].hydro);
  }

  AddVehicleMultibody(veh, config, spec, hull, links, seg);
  AddVehicleColliders(veh, config, seg);
  // Joint limits are end stops applied as stiff spring-dampers in StepPhysics (a Bullet
  // btMultiBodyJointLimitConstraint adds two solver rows per joint on every step, limit
  // reached or not: 32 rows for 4 UVMSs with 4-joint arms, more than the grasps).
  AddVehicleBodies(veh, config, seg, std::move(hull), std::move(links));

  // Thrusters and sensors.
  veh.thrusters = std::make_unique<ThrusterBank>(config.VehicleModelOf(vi).thrusters);
  veh.thrust_cmd = Eigen::VectorXd::Zero(veh.thrusters->size());
  veh.nav_noise = std::make_unique<Gaussian>(MixSeed(config.seed, vi, 1));
  veh.ft_noise = std::make_unique<Gaussian>(MixSeed(config.seed, vi, 2));
  veh.joint_noise = std::make_unique<Gaussian>(MixSeed(config.seed, vi, 3));
  Gaussian bias(MixSeed(config.seed, vi, 4));
  veh.ft_bias_force = bias.Vec(config.sensors.ft_force_bias_std_n);
  veh.ft_bias_torque = bias.Vec(config.sensors.ft_torque_bias_std_nm);
  // Faults of the truth (truth_perturbation.faults): a biased F/T sensor, joint friction.
  veh.joint_coulomb_nm = Eigen::VectorXd::Zero(num_links);
  for (const HardwareFault& f : spec.faults) {
    if (f.kind == "ft_bias") {
      veh.ft_bias_force += f.ft_bias.head<3>();
      veh.ft_bias_torque += f.ft_bias.tail<3>();
    }
    if (f.kind == "joint_friction" && f.index < num_links) veh.joint_coulomb_nm(f.index) += f.value;
  }

  if (num_links > 0) veh.dyn = std::make_unique<ArmDynamics>();

  // End effector in the last link's COM frame (none without an arm model).
  if (m > 0) {
    const auto& dh3 = arm.kinematics.dh[static_cast<size_t>(m - 1)];
    veh.pivot_L3 = seg.s[m - 1] - seg.c[m - 1] + Rx(dh3.alpha) * arm.kinematics.X_4E.translation();
    veh.R_L3E = Rx(dh3.alpha) * arm.kinematics.X_4E.linear();
  }
}

// The vehicle's multibody (hull as the base, the arm's revolute links) at its start pose and
// velocity, added to Bullet's world.
void Plant::Impl::AddVehicleMultibody(Vehicle& veh, const PlantConfig& config,
                                      const VehicleSpec& spec, const Body& hull,
                                      const std::vector<Body>& links, const ArmSegments& seg) {
  const ArmModel& arm = config.arm;
  const math::UvmsVector& q = veh.q0;
  veh.mb = std::make_unique<btMultiBody>(veh.num_links, hull.fold.mass_sim,
                                         ToBtVec(hull.fold.inertia_sim_G), false, false);
  btMultiBody* mb = veh.mb.get();
  mb->setBasePos(ToBtVec(Eigen::Vector3d(q.head<3>())));
  const Eigen::Matrix3d R_WB = math::RotationFromRpy(q.segment<3>(3));
  mb->setWorldToBaseRot(ToBtQuat(R_WB).inverse());
  for (int i = 0; i < veh.num_links; ++i) {
    const auto& dh = arm.kinematics.dh[i];
    Eigen::Matrix3d R_parent_this;
    Eigen::Vector3d parent_com_to_pivot;
    if (i == 0) {
      R_parent_this = arm.kinematics.X_BM.linear() * Rz(dh.theta_offset);
      parent_com_to_pivot = arm.kinematics.X_BM.translation();
    } else {
      R_parent_this = Rx(arm.kinematics.dh[i - 1].alpha) * Rz(dh.theta_offset);
      parent_com_to_pivot = seg.s[i - 1] - seg.c[i - 1];
    }
    mb->setupRevolute(i, links[i].fold.mass_sim, ToBtVec(links[i].fold.inertia_sim_G), i - 1,
                      ToBtQuat(Eigen::Matrix3d(R_parent_this.transpose())), btVector3(0, 0, 1),
                      ToBtVec(parent_com_to_pivot), ToBtVec(seg.c[i]), true);
    mb->setJointPos(i, q(6 + i));
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(0);
  mb->setAngularDamping(0);
  mb->setCanSleep(false);
  mb->setHasSelfCollision(false);
  mb->setUseGyroTerm(true);
  mb->setBaseVel(ToBtVec(R_WB * spec.velocity_B));
  mb->setBaseOmega(ToBtVec(R_WB * spec.angular_velocity_B));
  dyn->addMultiBody(mb);
}

// Colliders: the hull's box, a capsule around each link's DH segment.
void Plant::Impl::AddVehicleColliders(Vehicle& veh, const PlantConfig& config,
                                      const ArmSegments& seg) {
  btMultiBody* mb = veh.mb.get();
  auto hull_shape = std::make_unique<btBoxShape>(ToBtVec(0.5 * veh.hull_size_m));
  auto hull_col = std::make_unique<btMultiBodyLinkCollider>(mb, -1);
  hull_col->setCollisionShape(hull_shape.get());
  mb->setBaseCollider(hull_col.get());
  dyn->addCollisionObject(hull_col.get(), kTeamGroup, kWorldGroup);
  veh.shapes.push_back(std::move(hull_shape));
  veh.colliders.push_back(std::move(hull_col));
  for (int i = 0; i < veh.num_links; ++i) {
    // A capsule around the DH segment (sphere centres at its ends, the COM at its middle):
    // an axis-aligned btCapsuleShape{X,,Z} when the segment lies along a link axis, else the
    // same capsule as the convex hull of two spheres (btMultiSphereShape). No compound
    // wrapper: btCompoundCollisionAlgorithm cost more than the capsule test itself.
    const Eigen::Vector3d& s = seg.s[i];
    const double len = std::max(s.norm(), 1e-3);
    const double r = config.arm.link_radius_m[i];
    const double off_x = std::hypot(s.y(), s.z()), off_y = std::hypot(s.x(), s.z()),
                 off_z = std::hypot(s.x(), s.y());
    std::unique_ptr<btCollisionShape> shape;
    if (off_x < 1e-12) {
      shape = std::make_unique<btCapsuleShapeX>(r, len);
    } else if (off_y < 1e-12) {
      shape = std::make_unique<btCapsuleShape>(r, len);
    } else if (off_z < 1e-12) {
      shape = std::make_unique<btCapsuleShapeZ>(r, len);
    } else {
      const btVector3 centres[2] = {ToBtVec(-seg.c[i]), ToBtVec(s - seg.c[i])};
      const btScalar radii[2] = {r, r};
      shape = std::make_unique<btMultiSphereShape>(centres, radii, 2);
    }
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb, i);
    col->setCollisionShape(shape.get());
    mb->getLink(i).m_collider = col.get();
    dyn->addCollisionObject(col.get(), kTeamGroup, kWorldGroup);
    veh.shapes.push_back(std::move(shape));
    veh.colliders.push_back(std::move(col));
  }
}

// The vehicle's hydrodynamic bodies (hull, then links 0..m-1) with their cover spheres.
void Plant::Impl::AddVehicleBodies(Vehicle& veh, const PlantConfig& config, const ArmSegments& seg,
                                   Body hull, std::vector<Body> links) {
  btMultiBody* mb = veh.mb.get();
  hull.mb = mb;
  hull.link = -1;
  hull.cover = CoverBox(veh.hull_size_m);
  veh.bodies.push_back(static_cast<int>(bodies.size()));
  bodies.push_back(hull);
  for (int i = 0; i < veh.num_links; ++i) {
    links[i].mb = mb;
    links[i].link = i;
    links[i].cover = CoverCapsule(-seg.c[i], seg.s[i] - seg.c[i], config.arm.link_radius_m[i]);
    veh.bodies.push_back(static_cast<int>(bodies.size()));
    bodies.push_back(links[i]);
  }
}

// The joint dampers (gearbox friction + servo) are explicit: stable only while h g c < 2 for
// the joint's effective inverse inertia g = (M^-1)_jj (about 130, 80, 420, 710 1/(kg m^2) for
// the Alpha 5 class arm at its nominal pose; the wrist rolls a light link about its own axis).
// Leaves each arm's ArmDynamics at the start pose.
void Plant::Impl::CheckJointDampers(const PlantConfig& config) {
  const ArmModel& arm = config.arm;
  for (auto& veh : vehicles) {
    if (!veh.dyn) continue;
    veh.dyn->Update(*veh.mb);
    veh.joint_inverse_inertia0.resize(veh.num_links);
    for (int i = 0; i < veh.num_links; ++i) veh.joint_inverse_inertia0(i) = veh.dyn->JointInverseInertia(i);
    if (exponential_dampers) continue;  // stable at any step
    for (int i = 0; i < veh.num_links; ++i) {
      const double c = arm.joint_damping_nm_s(i) + arm.servo_damping_nms_rad(i);
      const double hgc = h * veh.dyn->JointInverseInertia(i) * c;
      if (hgc >= 2.0) {
        throw config::ConfigError(
            config.source_file + ": keys 'arm_model.joint_damping_nm_s[" + std::to_string(i) +
            "]' + 'arm_model.servo_damping_nms_rad[" + std::to_string(i) + "]' = " + std::to_string(c) +
            " N m s/rad: with joint " + std::to_string(i) + "'s effective inertia " +
            std::to_string(1.0 / veh.dyn->JointInverseInertia(i)) + " kg m^2 at the start (vehicle " + veh.name +
            ") the damper is unstable at sim.physics_step_s = " + std::to_string(h) + " s (h c / I = " +
            std::to_string(hgc) + " >= 2); lower the damping below " +
            std::to_string(2.0 / (h * veh.dyn->JointInverseInertia(i))) + " N m s/rad or the physics step");
      }
    }
  }
}

// The grasps: fixed constraints from the last link to the object, at the end effector.
void Plant::Impl::AddGrasps(const PlantConfig& config, bool direct_grasps) {
  const Eigen::Isometry3d& X_WO = config.object.X_WO0;
  for (auto& veh : vehicles) {
    const Eigen::Vector3d pE_W = EndEffectorPosition(veh);
    const Eigen::Matrix3d R_WE = EndEffectorRotation(veh);
    veh.pivot_O = X_WO.inverse() * pE_W;
    const Eigen::Matrix3d R_OE = X_WO.linear().transpose() * R_WE;
    if (direct_grasps) {
      GraspRow g;
      g.mb = veh.mb.get();
      g.dyn = veh.dyn.get();
      g.link = veh.num_links - 1;
      g.pivot_L = veh.pivot_L3;
      g.R_LE = veh.R_L3E;
      g.pivot_O = veh.pivot_O;
      g.R_OE = R_OE;
      veh.grasp = static_cast<int>(grasp_solver->grasps().size());
      grasp_solver->grasps().push_back(g);
    } else {
      veh.bullet_grasp = std::make_unique<btMultiBodyFixedConstraint>(
          veh.mb.get(), veh.num_links - 1, object.get(), -1, ToBtVec(veh.pivot_L3), ToBtVec(veh.pivot_O),
          btMatrix3x3(ToBtQuat(veh.R_L3E)), btMatrix3x3(ToBtQuat(R_OE)));
      veh.bullet_grasp->setMaxAppliedImpulse(1e6);
      dyn->addMultiBodyConstraint(veh.bullet_grasp.get());
    }
  }
}

// The start must be free of obstacles.
void Plant::Impl::CheckStartClearance(const PlantConfig& config) const {
  for (size_t vi = 0; vi < vehicles.size(); ++vi) {
    for (int bi : vehicles[vi].bodies) {
      const double c = Clearance(bodies[bi]);
      if (c <= 0.0) {
        throw config::ConfigError(
            config.source_file + ": key 'world': an obstacle overlaps vehicle " +
            vehicles[vi].name + (bi == vehicles[vi].bodies[0] ? " (hull)" : " (arm)") +
            " at the start (clearance " + std::to_string(c) +
            " m); move the obstacle or the object's initial_position_m");
      }
    }
  }
  if (object_body >= 0 && Clearance(bodies[object_body]) <= 0.0) {
    throw config::ConfigError(config.source_file +
                              ": key 'world': an obstacle overlaps the object at the start; move "
                              "the obstacle or object.initial_position_m");
  }
}

}  // namespace uvms::plant
