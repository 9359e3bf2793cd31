// One physics step h (Plant::StepPhysics):
//  1. hydrodynamics (FoldedHydroWrench) on every body from the state at t (kinematics cache),
//     thrusters (lag + saturation), joint drives and end stops: all applied as Bullet forces;
//  2. Bullet's step (GraspWorld::stepSimulation): articulated-body forward dynamics of every
//     multibody (velocities at t + h without constraints), contacts with the world, then the
//     grasp constraints (GraspSolver, an exact solve; or Bullet's btMultiBodyFixedConstraint
//     with sim.grasp_solver: bullet), then the positions (semi-implicit Euler);
//  3. the kinematics cache at t + h, the finite-difference accelerations for the lagged
//     residual added mass, the F/T accumulators and the contact bookkeeping.
#include <algorithm>
#include <chrono>
#include <set>
#include <utility>

#include "bullet_conversions.h"
#include "plant_impl.h"

namespace uvms::plant {

using internal::kWorldGroup;
using internal::ToBtVec;

namespace {

// Joint end stops [N m/rad], [N m s/rad]: a 0.01 rad overshoot meets 2 N m; with the arm's
// smallest folded link inertia the stop's period is > 20 physics steps (stable).
constexpr double kEndStopStiffness = 200.0;
constexpr double kEndStopDamping = 5.0;

}  // namespace

void Plant::StepPhysics() {
  Impl& m = *impl_;
  const double h = m.h;
  using Clock = std::chrono::steady_clock;
  Clock::time_point t_start, t_bullet, t_after;
  if (m.profiling) t_start = Clock::now();
  m.ApplyHydrodynamics(t_);
  m.ApplyActuators();

  if (m.profiling) t_bullet = Clock::now();
  m.dyn->stepSimulation(h, 0, h);
  if (m.profiling) t_after = Clock::now();
  t_ += h;
  ++steps_;

  m.UpdateAccelerations();
  m.AccumulateFt();
  m.CountCollisions();
  if (m.profiling) {
    const Clock::time_point t_end = Clock::now();
    m.profile.hydro_s += std::chrono::duration<double>(t_bullet - t_start).count();
    m.profile.bullet_s += std::chrono::duration<double>(t_after - t_bullet).count();
    m.profile.other_s += std::chrono::duration<double>(t_end - t_after).count();
    ++m.profile.steps;
  }
}

void Plant::Advance(int n, std::vector<TruthSample>* truth_out) {
  for (int i = 0; i < n; ++i) {
    StepPhysics();
    if (truth_out != nullptr && steps_ % impl_->truth_every == 0) truth_out->push_back(Truth());
  }
}

// Clears the forces of the step before, then applies the hydrodynamics of every body
// (FoldedHydroWrench), explicit in Bullet's step but second-order in time: the
// velocity-dependent terms (damping, added-mass Coriolis and Munk moment) are evaluated at the
// predicted mid-step velocity v + (h/2) a, and the residual added mass at the acceleration
// extrapolated to this step, a = 2 a[k-1] - a[k-2]. With the plain one-step lag and
// start-of-step velocities, both terms are first order and each injects energy at a rate of
// order h (the lag about h |dA| |a|^2, the explicit gyroscopic terms about h |C v|^2 / m): a
// tumbling BlueROV2 hull without damping gained 4.5% of its kinetic energy in 60 s; with the
// prediction 0.06% (test/physics/plant_energy_test.cc). The extrapolated lag stays stable: the
// loop (m + A_max) a[k] = F + |dA| (2 a[k-1] - a[k-2]) has roots of modulus
// sqrt(|dA| / (m + A_max)) < 1 (0.62 in surge).
void Plant::Impl::ApplyHydrodynamics(double t) {
  CurrentState cur;
  if (switches.current) {
    cur.v_WC_W = current->VelocityW(t);
    cur.a_WC_W = current->AccelerationW(t);
  }
  for (auto& veh : vehicles) veh.mb->clearForcesAndTorques();
  if (object) object->clearForcesAndTorques();

  const bool damping = switches.damping;
  for (auto& b : bodies) {
    BodyState bs;
    bs.R_WB = b.R;
    // Second-order extrapolations to the step being taken (see the comment above).
    Eigen::Vector3d a_pred = b.a_W, alpha_pred = b.alpha_W;
    if (accel_history >= 2) {
      a_pred = 2.0 * b.a_W - b.a_W_prev;
      alpha_pred = 2.0 * b.alpha_W - b.alpha_W_prev;
    }
    const Eigen::Vector3d v_mid = b.v + 0.5 * h * a_pred, w_mid = b.w + 0.5 * h * alpha_pred;
    bs.nu << b.R.transpose() * v_mid, b.R.transpose() * w_mid;
    Vector6 wrench;
    if (damping) {
      wrench = FoldedHydroWrench(b.hydro, cfg.water, b.fold, bs, cur, b.R.transpose() * a_pred);
    } else {
      HydroParams hp = b.hydro;
      hp.linear_damping.setZero();
      hp.quadratic_damping.setZero();
      wrench = FoldedHydroWrench(hp, cfg.water, b.fold, bs, cur, b.R.transpose() * a_pred);
    }
    if (!switches.restoring) wrench -= RestoringWrench(b.hydro, cfg.water, b.R);
    ApplyWrench(b, b.R * wrench.head<3>(), b.R * wrench.tail<3>());
  }
}

// Thrusters and joint drives of every vehicle.
void Plant::Impl::ApplyActuators() {
  for (auto& veh : vehicles) {
    veh.thrusters->Step(veh.thrust_cmd, h);
    const Vector6 tw = veh.thrusters->BodyWrench();
    const Eigen::Matrix3d& R_WB = bodies[veh.bodies[0]].R;
    veh.mb->addBaseForce(ToBtVec(Eigen::Vector3d(R_WB * tw.head<3>())));
    veh.mb->addBaseTorque(ToBtVec(Eigen::Vector3d(R_WB * tw.tail<3>())));
    // M at the start of the step: for the grasp solve, and for an engaged end stop.
    bool need_dynamics = veh.has_grasp() || exponential_dampers;
    for (int i = 0; i < veh.num_links && !need_dynamics; ++i) {
      const double q = veh.mb->getJointPos(i);
      need_dynamics = q < cfg.arm.joint_lower_rad(i) || q > cfg.arm.joint_upper_rad(i);
    }
    if (veh.dyn && need_dynamics) veh.dyn->Update(*veh.mb);
    for (int i = 0; i < veh.num_links; ++i) veh.mb->addJointTorque(i, JointTorque(veh, i));
    if (veh.has_grasp()) veh.R_WE_step = EndEffectorRotation(veh);
  }
}

// The torque on joint i of the step; sets veh.tau_applied(i), the drive's share.
// Joint torque = drive (command; in servo mode plus the arm's own position loop, within the
// torque limit) - gearbox friction + end stops beyond the limits. The gearbox and servo
// dampers are explicit (checked stable at construction: h g c < 2, with the joint's effective
// inverse inertia g = (M^-1)_jj). The end stop's damper is not: the wrist rolls a link about
// its own axis (g ~ 700 1/(kg m^2)), so an explicit stop (c = 5 N m s/rad, h g c = 3.5) sent
// each bounce back faster than it came in (a free arm on a spinning hull gained 10 J in 2 s).
// While a stop is engaged, the joint's torque is integrated with the stop's damping implicit
// for this joint alone (backward Euler in its velocity):
//   tau = tau_explicit / (1 + h g c_stop).
// (Its spring stays explicit: symplectic, stable while h^2 g K < 4, 0.14 at the wrist.)
double Plant::Impl::JointTorque(Vehicle& veh, int i) {
  const ArmModel& arm = cfg.arm;
  const double q = veh.mb->getJointPos(i), qd = veh.mb->getJointVel(i);
  // sim.joint_damper: exponential: the dampers c = gearbox + servo, integrated exactly over the
  // step for this joint alone (qdot' = -g c qdot, g its effective inverse inertia at this
  // step's pose): the torque c_h qdot, c_h = c (1 - exp(-x)) / x with x = h g c (-> c as h -> 0;
  // the velocity is never reversed, stable at any step). Otherwise c_h = c (explicit).
  double damper_scale = 1.0;
  if (exponential_dampers && veh.dyn) {
    const double c = arm.joint_damping_nm_s(i) + (veh.servo ? arm.servo_damping_nms_rad(i) : 0.0);
    const double x = h * veh.dyn->M_chol.InverseDiagonal(6 + i) * c;
    if (x > 1e-12) damper_scale = -std::expm1(-x) / x;
  }
  double drive = veh.tau_cmd(i);
  if (veh.servo) {
    // The arm's own joint loop at the physics rate (firmware), feed-forward included,
    // limited by the joint's torque limit (docs/MODEL.md, "Arm joint drives").
    drive += arm.servo_stiffness_nm_rad(i) * (veh.q_ref(i) - q) - damper_scale * arm.servo_damping_nms_rad(i) * qd;
    drive = std::clamp(drive, -arm.joint_torque_limit_nm(i), arm.joint_torque_limit_nm(i));
  }
  double tau = drive - damper_scale * arm.joint_damping_nm_s(i) * qd;
  // Unmodelled Coulomb friction (truth_perturbation.faults): at most f against the motion; a
  // joint that this torque can stop within the step sticks. The stopping torque is implicit for
  // this joint alone, taken with twice its start inverse inertia (so it never reverses the
  // motion: at most half the velocity is removed by the estimate's error).
  if (veh.joint_coulomb_nm.size() > i && veh.joint_coulomb_nm(i) > 0.0 &&
      veh.joint_inverse_inertia0.size() > i) {
    const double f = veh.joint_coulomb_nm(i);
    const double stop = -qd / (h * 2.0 * veh.joint_inverse_inertia0(i)) - tau;
    tau += std::clamp(stop, -f, f);
  }
  // End stops: spring-damper beyond the limit (kEndStopStiffness, kEndStopDamping; the
  // damping only while moving further in).
  const double below = arm.joint_lower_rad(i) - q, above = q - arm.joint_upper_rad(i);
  double c_stop = 0.0;
  if (below > 0) {
    tau += kEndStopStiffness * below;
    if (qd < 0) c_stop = kEndStopDamping;
  }
  if (above > 0) {
    tau -= kEndStopStiffness * above;
    if (qd > 0) c_stop = kEndStopDamping;
  }
  tau -= c_stop * qd;
  const double g = (veh.dyn && c_stop > 0.0) ? veh.dyn->JointInverseInertia(i) : 0.0;
  const double scale = 1.0 / (1.0 + h * g * c_stop);
  tau *= scale;
  veh.tau_applied(i) = drive * scale;
  return tau;
}

// Kinematics at t + h and the finite-difference accelerations of the step just taken (the
// history starts empty: zero, then first order, then second order).
void Plant::Impl::UpdateAccelerations() {
  for (auto& b : bodies) {
    b.a_W_prev = b.a_W;
    b.alpha_W_prev = b.alpha_W;
    b.a_W = b.v;      // previous velocities, temporarily
    b.alpha_W = b.w;
  }
  UpdateKinematics();
  for (auto& b : bodies) {
    b.a_W = (b.v - b.a_W) / h;
    b.alpha_W = (b.w - b.alpha_W) / h;
  }
  accel_history = std::min(accel_history + 1, 2);
}

// F/T: the constraint reaction on the end effector (body A), accumulated in E (R_WE at the
// start of the step, the frame the constraint rows were built in).
void Plant::Impl::AccumulateFt() {
  for (auto& veh : vehicles) {
    Eigen::Vector3d f_W, tq_E;
    if (veh.grasp >= 0) {
      const internal::Vector6d& J = grasp_solver->grasps()[veh.grasp].impulse_W;
      f_W = J.head<3>() / h;
      tq_E = veh.R_WE_step.transpose() * J.tail<3>() / h;
    } else if (veh.bullet_grasp) {
      // Bullet: linear rows along the W axes, angular rows along the axes of E; the impulse of
      // a row acts on body A (the last link) along +normal, on B along -normal.
      for (int i = 0; i < 3; ++i) {
        f_W(i) = veh.bullet_grasp->getAppliedImpulse(i) / h;
        tq_E(i) = veh.bullet_grasp->getAppliedImpulse(3 + i) / h;
      }
    } else {
      continue;
    }
    veh.ft_force_sum_E += veh.R_WE_step.transpose() * f_W;
    veh.ft_torque_sum_E += tq_E;
    ++veh.ft_count;
  }
}

// Collisions with the world: rising edges of contact per body.
void Plant::Impl::CountCollisions() {
  std::set<const btCollisionObject*> now;
  const int nm = dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(i);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    const btCollisionObject* other =
        a->getUserIndex() == kWorldGroup ? b : (b->getUserIndex() == kWorldGroup ? a : nullptr);
    if (other == nullptr) continue;
    for (int k = 0; k < man->getNumContacts(); ++k) {
      if (man->getContactPoint(k).getDistance() < 0.0) {
        now.insert(other);
        break;
      }
    }
  }
  for (const auto* o : now) {
    if (in_contact.count(o) == 0) ++collision_count;
  }
  in_contact = std::move(now);
}

}  // namespace uvms::plant
