#include "uvms/ctrl/uvms_controller.h"

#include <algorithm>
#include <cmath>

#include "uvms/common/euler_jacobian.h"
#include "uvms/common/grasp.h"
#include "uvms/common/rotation.h"
#include "uvms/common/uvms_kinematics.h"

namespace uvms::ctrl {
namespace {

std::vector<ThrusterGeometry> ToGeometry(const std::vector<config::ThrusterSpec>& specs) {
  std::vector<ThrusterGeometry> out;
  for (const auto& s : specs) {
    ThrusterGeometry g;
    g.position_B = s.position_B;
    g.direction_B = s.direction_B;
    g.max_forward_N = s.max_forward_N;
    g.max_reverse_N = s.max_reverse_N;
    out.push_back(g);
  }
  return out;
}

MomentumObserverConfig ObserverConfig(const ControllerConfig& c) {
  MomentumObserverConfig p;
  p.object = c.object;
  p.load_share = c.load_share;
  p.k_mu = c.K_mu;
  p.sample_period_s = c.control_period_s;
  return p;
}

VehicleDisturbanceObserverConfig DisturbanceConfig(const ControllerConfig& c) {
  VehicleDisturbanceObserverConfig p;
  VehicleNominalModel& m = p.vehicle;
  m.mass_diag_kg = c.vehicle_mass_diag;
  m.inertia_diag_kg_m2 = c.vehicle_inertia_diag;
  m.weight_mass_kg = c.vehicle_mass_kg;
  m.volume_m3 = c.vehicle_volume_m3;
  m.cob_B_m = c.vehicle_cob_m;
  m.linear_damping = c.vehicle_linear_damping;
  m.quadratic_damping = c.vehicle_quadratic_damping;
  m.water_density_kg_m3 = c.water_density;
  m.gravity_m_s2 = c.gravity;
  // The arm's net weight in water (its nominal links) is a known force on the hull, not a
  // current (departure 14).
  double arm_net_kg = 0.0;
  for (size_t k = 0; k < c.arm.link_mass_kg.size(); ++k) {
    arm_net_kg += c.arm.link_mass_kg[k] -
                  (k < c.arm.link_volume_m3.size() ? c.water_density * c.arm.link_volume_m3[k] : 0.0);
  }
  m.known_force_W = Eigen::Vector3d(0.0, 0.0, arm_net_kg * c.gravity);
  p.rate_per_s = c.disturbance_observer_rate;
  p.model = c.current_observer ? VehicleDisturbanceModel::kCurrent : VehicleDisturbanceModel::kWrench;
  // The lead serves the team: a follower's reference moves with the object, so whatever its
  // thrusters leave of its own current drag lands on the leader (departure 14). A vehicle
  // without an object does not use it (there the differentiated estimate is only noise).
  p.lead = c.disturbance_observer_lead && c.has_object;
  return p;
}

}  // namespace

UvmsController::UvmsController(ControllerConfig config)
    : config_(std::move(config)),
      impedance_(config_.impedance),
      allocation_(ToGeometry(config_.thrusters)),
      disturbance_(DisturbanceConfig(config_)) {
  if (config_.has_object) {
    observer_ = std::make_unique<MomentumObserver>(ObserverConfig(config_));
  }
  if (config_.leader) {
    Vector6 pose0;
    pose0 << config_.X_WO0.translation(), math::RpyFromRotation(config_.X_WO0.linear());
    leader_ = std::make_unique<LeaderTrajectory>(NavigationFunction(config_.mission->navigation),
                                                 config_.mission->trajectory, pose0, 0.0);
  } else {
    estimator_ = std::make_unique<PrescribedPerformanceEstimator>(config_.estimator);
  }
}

UvmsController::~UvmsController() = default;

int UvmsController::ReceiveFrames(const std::vector<std::vector<uint8_t>>& payloads) {
  int n = 0;
  for (const auto& p : payloads) {
    acomms::TrajectoryState s;
    if (!acomms::DecodeTrajectoryState(p, &s)) continue;
    ++n;
    if (!leader_ && (!leader_state_ || s.t >= leader_state_->t)) leader_state_ = s;
  }
  return n;
}

std::vector<uint8_t> UvmsController::TakeOutgoingFrame() {
  std::vector<uint8_t> out;
  out.swap(outgoing_);
  return out;
}

Vector6 UvmsController::ObjectCurrentInertialW(const Eigen::Matrix3d& R_WO) const {
  Vector6 w = Vector6::Zero();
  const auto& o = config_.object;
  // net_weight = (m - rho V) g, so rho V = m - net_weight / g.
  const double displaced = o.mass_kg - o.net_weight_N / config_.gravity;
  const Eigen::Vector3d M_c = o.added_mass_O.head<3>() + Eigen::Vector3d::Constant(displaced);
  w.head<3>() = R_WO * M_c.cwiseProduct(R_WO.transpose() * disturbance_.estimate().current_rate_W);
  return w;
}

ControllerOutputs UvmsController::Step(const ControllerInputs& in, double dt) {
  ControllerOutputs out;
  const OwnState s = OwnKinematics(in, &out);
  if (!started_) StartLaws(s, in.t);
  const DesiredMotion d = leader_ ? LeaderDesired(s, in.t, dt, &out) : FollowerDesired(s, in.t, dt, &out);

  ImpedanceInputs ii;
  ii.p_O = s.p_O;
  ii.R_WO = s.R_WO;
  ii.v_O = s.v_O;
  ii.p_d = d.p_d;
  ii.R_d = d.R_d;
  ii.v_d = d.v_d;
  ii.vdot_d = d.vdot_d;
  ii.lambda = s.lambda;
  ii.p_OE_W = s.p_OE_W;
  const Vector6 static_load = StaticLoad(s);
  ObjectShare(s, static_load, &ii);
  out.external_wrench = ii.lambda_ei;

  // ---- the impedance law (desired_wrench, eq32-eq38, eq10a-eq10c)
  ii.actuators_free = actuators_free_;
  const ImpedanceOutputs io = impedance_.Step(ii, dt);
  out.pose_error = io.pose_error;
  out.z = io.z;
  out.u = io.u;
  out.v_desired = d.v_d;
  out.theta_norm = io.theta_norm;
  out.theta_d_norm = io.theta_d_norm;

  // ---- task space to actuators: tau = J^T u + N tau_0 (eq. UVMS_task_space)
  const Vector6 u_cmd = FeasibleWrench(s, io.u, static_load, &out);
  math::UvmsVector tau = s.J.transpose() * u_cmd;
  const Vector6 d_hat = VehicleDisturbance(in, s);
  out.vehicle_disturbance = d_hat;
  ArmAndNullSpace(in, s, &tau, &out);
  Actuate(tau, d_hat, &out);
  started_ = true;
  dt_prev_ = dt;
  return out;
}

UvmsController::OwnState UvmsController::OwnKinematics(const ControllerInputs& in, ControllerOutputs* out) const {
  const auto& arm = config_.arm.kinematics;
  OwnState s;
  const int m = config_.arm.num_joints();
  if (in.q_m.size() != m || in.qdot_m.size() != m) {
    throw std::invalid_argument("UvmsController::Step: " + std::to_string(in.q_m.size()) +
                                " joint angles and " + std::to_string(in.qdot_m.size()) +
                                " rates, expected the arm's " + std::to_string(m));
  }
  math::UvmsVector q(6 + m), zeta(6 + m);
  q << in.p_WB, in.rpy_WB, in.q_m;
  zeta << in.v_WB_B, in.w_WB_B, in.qdot_m;
  s.X_WE = math::ForwardKinematics(arm, q);
  s.J = math::GeometricJacobian(arm, q);  // eq222
  const Vector6 v_E = s.J * zeta;
  const Eigen::Isometry3d X_WO = s.X_WE * config_.X_EO;
  s.R_WO = X_WO.linear();
  s.p_O = X_WO.translation();
  s.p_OE_W = s.X_WE.translation() - s.p_O;  // l_i in W
  s.v_O = math::GraspJacobianInverse(s.p_OE_W) * v_E;  // inverse of eq4
  s.rpy_O = math::RpyFromRotation(s.R_WO);
  s.x_O << s.p_O, s.rpy_O;
  out->x_object = s.x_O;
  out->v_object = s.v_O;
  // F/T reading rotated to W: the wrench the object exerts on E, about E (lambda_i of eq6).
  s.lambda << s.X_WE.linear() * in.force_E, s.X_WE.linear() * in.torque_E;
  out->measured_wrench = s.lambda;
  return s;
}

void UvmsController::StartLaws(const OwnState& s, double t) {
  if (leader_) leader_->Reset(s.x_O, t);
  if (estimator_) estimator_->Reset(s.x_O, t);
  if (observer_) observer_->Reset(s.v_O, s.R_WO, t);
}

UvmsController::DesiredMotion UvmsController::LeaderDesired(const OwnState& st, double t, double dt,
                                                            ControllerOutputs* out) {
  // The plan waits for a team that lags behind it (departure, docs/CONTROL.md): the field is
  // scaled by s in [0, 1] over this step (same integral curves), and so are the velocity and
  // acceleration the impedance law tracks.
  LeaderTrajectorySample s = leader_->Current();
  double scale = 1.0;
  const double wait = config_.mission->wait_distance_m;
  if (wait > 0.0) {
    const double lag = (st.p_O - s.pose.head<3>()).norm();
    scale = std::clamp(2.0 - 2.0 * lag / wait, 0.0, 1.0);
  }
  s.velocity *= scale;
  s.acceleration *= scale * scale;
  out->x_desired = s.pose;
  out->xdot_desired = s.velocity;
  out->xddot_desired = s.acceleration;
  DesiredMotion d;
  const Eigen::Vector3d rpy_d = s.pose.tail<3>();
  d.p_d = s.pose.head<3>();
  d.R_d = math::RotationFromRpy(rpy_d);
  // v_d = J_O^-1(eta_d) xdot_d; vdot_d = J_O^-1 xddot_d + d/dt(J_O^-1) xdot_d.
  const Matrix6 Jinv = math::ObjectRepresentationJacobianInverse(rpy_d);
  d.v_d = Jinv * s.velocity;
  d.vdot_d = Jinv * s.acceleration +
             math::ObjectRepresentationJacobianInverseDot(rpy_d, s.velocity.tail<3>()) * s.velocity;
  leader_->Step(dt, scale);
  out->desired_source = ControllerOutputs::DesiredSource::kPlan;
  if (config_.explicit_comms) LeaderSendFrame(s, t);
  return d;
}

void UvmsController::LeaderSendFrame(const LeaderTrajectorySample& s, double t) {
  // Explicit baseline: one frame with (t, x_d, xdot_d) per slot t = offset + m period.
  const double since = t - config_.explicit_offset_s;
  const int64_t slot = since < -1e-9 ? -1
                                     : static_cast<int64_t>(std::floor(since / config_.explicit_period_s + 1e-6));
  if (slot >= 0 && slot > last_slot_) {
    last_slot_ = slot;
    acomms::TrajectoryState st;
    st.t = t;
    st.x = s.pose;
    st.xdot = s.velocity;
    outgoing_ = acomms::EncodeTrajectoryState(st);
  }
}

Vector6 UvmsController::FusedObjectPose(const Vector6& x_O, const Vector6& xdot_O) {
  // Complementary filter (departure, docs/CONTROL.md): the pose from nav + joints carries
  // white noise that eq12's gain 2k/rho_inf turns into a noisy xhat_dot; the velocity
  // measurement is far cleaner. x_f predicts with xdot_O and is pulled to x_O at 1/T.
  Vector6 x_in = x_O;
  if (config_.pose_fusion_time_s > 0.0) {
    if (!started_) {
      x_O_fused_ = x_O;
    } else {
      x_O_fused_ += dt_prev_ * xdot_prev_;
      const double a = 1.0 - std::exp(-dt_prev_ / config_.pose_fusion_time_s);
      Vector6 d = x_O - x_O_fused_;
      for (int j = 3; j < 6; ++j) d(j) = math::WrapAngle(d(j));
      x_O_fused_ += a * d;
    }
    x_in = x_O_fused_;
  }
  xdot_prev_ = xdot_O;
  return x_in;
}

void UvmsController::FilterDesiredVelocity(const Eigen::Vector3d& rpy_O, const Vector6& xhat_dot, double dt) {
  // eq20: v_d = J_O^-1(eta_2,O) xhat_dot, then (departure) a first-order filter and bounds;
  // vdot_d is the filter's own derivative, consistent with the filtered v_d.
  const Matrix6 Jinv = math::ObjectRepresentationJacobianInverse(rpy_O);
  Vector6 v_raw = Jinv * xhat_dot;
  const double vn = v_raw.head<3>().norm(), wn = v_raw.tail<3>().norm();
  if (vn > config_.estimate_max_speed_m_s) v_raw.head<3>() *= config_.estimate_max_speed_m_s / vn;
  if (wn > config_.estimate_max_rate_rad_s) v_raw.tail<3>() *= config_.estimate_max_rate_rad_s / wn;
  // Departure 7: the estimated rotation is fed forward with a gain (1: eq20 as printed).
  const double g_w = config_.estimate_angular_feedforward;
  v_raw.tail<3>() *= g_w;
  const double tau_f = config_.estimate_velocity_filter_s;
  if (!started_ || tau_f <= 0.0) {
    v_d_filtered_ = v_raw;
    a_d_filtered_ = Jinv * xddot_estimate_;
    a_d_filtered_.tail<3>() *= g_w;
  } else {
    // Critically damped second-order filter, poles at -w with w = 2 / tau_f (low-frequency
    // lag tau_f), solved exactly for an input held over dt. Its state a_d is the derivative
    // of v_d: a desired acceleration without differentiating the noisy estimate.
    const double w = 2.0 / tau_f, ew = std::exp(-w * dt);
    for (int j = 0; j < 6; ++j) {
      const double y0 = v_d_filtered_(j) - v_raw(j), dy0 = a_d_filtered_(j);
      const double c = dy0 + w * y0;
      v_d_filtered_(j) = v_raw(j) + (y0 + c * dt) * ew;
      a_d_filtered_(j) = (dy0 - w * c * dt) * ew;
    }
  }
}

UvmsController::DesiredMotion UvmsController::FollowerDesired(const OwnState& s, double t, double dt,
                                                              ControllerOutputs* out) {
  // eq20 uses the measured orientation eta_2,O.
  const Vector6 xdot_O = math::ObjectRepresentationJacobian(s.rpy_O) * s.v_O;
  const Vector6 x_in = FusedObjectPose(s.x_O, xdot_O);
  const PrescribedPerformanceOutput e = estimator_->Evaluate(x_in, xdot_O);
  out->x_desired = e.xhat;
  out->xdot_desired = e.xhat_dot;
  out->xddot_desired = xddot_estimate_;
  out->estimation_error = e.e;
  out->rho = e.rho;
  DesiredMotion d;
  d.p_d = e.xhat.head<3>();
  if (config_.hold_roll_pitch) {
    // Departure 7: the follower holds the object's roll and pitch of its first tick.
    if (!started_) roll_pitch_hold_ = s.x_O.segment<2>(3);
    out->x_desired.segment<2>(3) = roll_pitch_hold_;
  }
  d.R_d = math::RotationFromRpy(out->x_desired.tail<3>());
  FilterDesiredVelocity(s.rpy_O, e.xhat_dot, dt);
  d.vdot_d = a_d_filtered_;
  d.v_d = v_d_filtered_;
  const PrescribedPerformanceOutput next = estimator_->Step(x_in, xdot_O, dt);
  xddot_estimate_ = next.xhat_ddot_mean;
  out->desired_source = ControllerOutputs::DesiredSource::kEstimator;
  if (config_.explicit_comms && leader_state_) ApplyLeaderFrame(t, &d, out);
  return d;
}

void UvmsController::ApplyLeaderFrame(double t, DesiredMotion* d, ControllerOutputs* out) const {
  // Explicit baseline (docs/CONTROL.md): the leader's state, extrapolated at constant
  // velocity over its age, replaces the estimate while it is fresh; the estimator runs on
  // underneath, so that it is current when the frames stop.
  const double age = t - leader_state_->t;
  out->comm_age = age;
  if (age >= 0.0 && age < config_.explicit_max_age_s) {
    Vector6 x_e = leader_state_->x + age * leader_state_->xdot;
    for (int j = 3; j < 6; ++j) x_e(j) = math::WrapAngle(x_e(j));
    const Vector6 xdot_e = leader_state_->xdot;
    out->x_desired = x_e;
    out->xdot_desired = xdot_e;
    out->xddot_desired = Vector6::Zero();
    out->desired_source = ControllerOutputs::DesiredSource::kLeaderFrame;
    d->p_d = x_e.head<3>();
    d->R_d = math::RotationFromRpy(x_e.tail<3>());
    const Matrix6 Jinv_e = math::ObjectRepresentationJacobianInverse(x_e.tail<3>());
    d->v_d = Jinv_e * xdot_e;
    d->vdot_d = math::ObjectRepresentationJacobianInverseDot(x_e.tail<3>(), xdot_e.tail<3>()) * xdot_e;
  }
}

Vector6 UvmsController::StaticLoad(const OwnState& s) const {
  // The object's static load (departure 11): what the robots together must apply to hold it at
  // rest: its net weight (the restoring part of n_O), minus the current's wrench on it at this
  // vehicle's own current estimate (ObjectCurrentWrenchW) and minus the force of the current's
  // acceleration ((rho V + M_A) a_c, departure 14). Zero unless a follower carries it.
  Vector6 static_load = Vector6::Zero();
  if (!leader_ && observer_ && config_.object_load_feedforward) {
    static_load = ObjectBiasW(config_.object, Vector6::Zero(), s.R_WO) -
                  ObjectCurrentWrenchW(config_.object, s.v_O, s.R_WO, disturbance_.estimate().current_W) -
                  ObjectCurrentInertialW(s.R_WO);
  }
  return static_load;
}

void UvmsController::ObjectShare(const OwnState& s, const Vector6& static_load, ImpedanceInputs* ii) {
  if (!observer_) {
    ii->M_Oi.setZero();
    ii->n_Oi.setZero();
    return;
  }
  const Vector6 zeta_i = started_ ? observer_->Step(s.v_O, s.R_WO, dt_prev_) : Vector6::Zero();
  // external_estimate, with the reading passed through the observer's own low-pass so that
  // both terms carry the same lag (otherwise every change of the robot's own wrench shows up
  // as an external disturbance for ~1/K_mu).
  const Vector6 JTlambda = math::GraspJacobian(s.p_OE_W).transpose() * s.lambda;
  if (!started_) {
    jtl_filtered_ = Vector6::Zero();
  } else {
    for (int j = 0; j < 6; ++j) {
      const double a = 1.0 - std::exp(-config_.K_mu(j) * dt_prev_);
      jtl_filtered_(j) += a * (JTlambda(j) - jtl_filtered_(j));
    }
  }
  ii->lambda_ei = ExternalWrenchEstimate(zeta_i, jtl_filtered_);
  ii->M_Oi = config_.load_share * ObjectInertiaW(config_.object, s.R_WO);
  ii->n_Oi = config_.load_share * ObjectBiasW(config_.object, s.v_O, s.R_WO);
  if (!leader_ && config_.object_load_feedforward) {
    // Departure 11: eq. external_estimate reads the follower's own push as everyone's, so at
    // rest its desired wrench is its own push and the adaptation (eq10c) drives that push to
    // zero: the load would land on the leader. The follower expects to carry its share of
    // the static load, so that the law settles where its push is that share.
    ii->lambda_ei += config_.load_share * static_load;
  }
}

Vector6 UvmsController::FeasibleWrench(const OwnState& s, const Vector6& u, const Vector6& static_load,
                                       ControllerOutputs* out) {
  // The arm carries u from the vehicle to the object: never ask it for more than its joints
  // hold (departure, docs/CONTROL.md): u is scaled down, direction kept, so that the joint
  // torques J_q^T u stay within 80% of the limits.
  Vector6 u_cmd = u;
  if (!leader_ && observer_ && config_.object_load_feedforward) {
    // Departure 11: the follower also feeds its share of the static load (above) forward.
    out->object_load_feedforward =
        config_.load_share * math::GraspJacobianInverseTranspose(s.p_OE_W) * static_load;
    // u carries -g lambda (eq10a, departure 8): at rest the end effector's push is then
    // u_rest / (1 - g), so (1 - g) of the share goes into u for the push to be the share.
    u_cmd += (1.0 - config_.impedance.force_cancellation_gain) * out->object_load_feedforward;
  }
  const int m = config_.arm.num_joints();
  const math::ArmVector tq = s.J.rightCols(m).transpose() * u_cmd;
  double scale = 1.0;
  for (int j = 0; j < m; ++j) {
    const double cap = 0.8 * config_.arm.joint_torque_limit_nm(j);
    if (std::abs(tq(j)) > cap) scale = std::min(scale, cap / std::abs(tq(j)));
  }
  u_cmd *= scale;
  out->u = u_cmd;
  // Anti-windup (departure 9): the next adaptation step knows the arm could not carry u.
  // Without an object the arm carries no load, so its cap is not a saturation of the law.
  actuators_free_ = scale >= 1.0 || !config_.has_object;
  return u_cmd;
}

Vector6 UvmsController::VehicleDisturbance(const ControllerInputs& in, const OwnState& s) {
  // Vehicle disturbance observer (departure 14, docs/CONTROL.md; VehicleDisturbanceObserver).
  // The F/T reading of this tick is the mean reaction over the interval that just ended, the
  // same interval over which tau_thr_prev_ acted and nu changed.
  VehicleDisturbanceObserverInputs vin;
  vin.nu_B << in.v_WB_B, in.w_WB_B;
  vin.R_WB = math::RotationFromRpy(in.rpy_WB);
  vin.tau_thr_B = tau_thr_prev_;
  // The arm's reaction on the vehicle: the F/T wrench carried to B (J_v^T lambda).
  vin.tau_arm_B = s.J.leftCols<6>().transpose() * s.lambda;
  return disturbance_.Step(vin, dt_prev_).d_B;
}

void UvmsController::ArmAndNullSpace(const ControllerInputs& in, const OwnState& s, math::UvmsVector* tau,
                                     ControllerOutputs* out) const {
  if (config_.arm_servo) {
    // Joint-servo mode: the arm holds its nominal joints (its own loop), so the end-effector
    // wrench comes from the vehicle: J_v^T u (minus the vehicle's own estimated disturbance);
    // the arm part of J^T u is the servo's feed-forward.
    out->joint_servo = true;
    out->joint_position_ref = config_.nominal_joints;
    return;
  }
  // Null space: keep the vehicle level and the arm near its nominal pose, without disturbing
  // the end-effector wrench: N = I - J^T (J^+)^T, J^+ = W^-1 J^T (J W^-1 J^T)^-1, W a
  // diagonal inertia-like weight.
  const math::UvmsJacobian& J = s.J;
  const int m = config_.arm.num_joints();
  const int dofs = 6 + m;
  math::UvmsVector w_diag(dofs);
  w_diag << config_.vehicle_mass_diag, config_.vehicle_inertia_diag, math::ArmVector::Constant(m, 0.05);
  const math::UvmsVector Winv = w_diag.cwiseInverse();
  const Matrix6 JWJ = J * Winv.asDiagonal() * J.transpose();
  const math::UvmsJacobianT Jpinv = Winv.asDiagonal() * J.transpose() * JWJ.inverse();
  const math::UvmsMatrix N =
      math::UvmsMatrix::Identity(dofs, dofs) - J.transpose() * Jpinv.transpose();
  math::UvmsVector tau0 = math::UvmsVector::Zero(dofs);
  const auto& ns = config_.null_space;
  tau0(3) = -ns.level_stiffness_nm * math::WrapAngle(in.rpy_WB.x()) - ns.level_damping_nms * in.w_WB_B.x();
  tau0(4) = -ns.level_stiffness_nm * math::WrapAngle(in.rpy_WB.y()) - ns.level_damping_nms * in.w_WB_B.y();
  tau0.tail(m) = -ns.joint_stiffness_nm * (in.q_m - config_.nominal_joints) - ns.joint_damping_nms * in.qdot_m;
  *tau += N * tau0;
}

void UvmsController::Actuate(const math::UvmsVector& tau, const Vector6& d_hat, ControllerOutputs* out) {
  // Body wrench (minus the estimated disturbance) -> the vehicle's thrusters; joint torques
  // within limits. A rank < 6 layout produces only the request's projection onto range(B)
  // (thruster_allocation.h); the rest is dropped and reported (docs/CONTROL.md, "Thruster
  // allocation"). The disturbance observer is fed the achieved wrench, so the dropped part
  // does not accumulate in d_hat.
  const ThrusterAllocationResult a = allocation_.Allocate(tau.head<6>() - d_hat);
  tau_thr_prev_ = a.achieved_wrench_B;
  out->thrust = a.thrust_N;
  out->unachievable_wrench_B = a.unachievable_wrench_B;
  out->thrust_saturated = a.saturated;
  if (a.saturated) actuators_free_ = false;  // anti-windup: the thrusters could not deliver either
  out->joint_torque = tau.tail(config_.arm.num_joints())
                          .cwiseMax(-config_.arm.joint_torque_limit_nm)
                          .cwiseMin(config_.arm.joint_torque_limit_nm);
}

}  // namespace uvms::ctrl
