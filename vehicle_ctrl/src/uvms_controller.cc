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

// Bound of the current estimate [m/s]: far above any current a work-class vehicle operates in.
constexpr double kMaxCurrentEstimate = 3.0;
// Smallest relative water speed at which the current observer's Newton slope is taken [m/s].
constexpr double kCurrentSlopeSpeed = 0.1;

// The current's force beyond the still-water drag: D(v) v - D(v_r) v_r, per body axis, with
// D(x) = Dl + Dq |x| (nominal linear + quadratic damping).
Eigen::Vector3d CurrentForce(const Eigen::Vector3d& Dl, const Eigen::Vector3d& Dq, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& vr) {
  return (Dl + Dq.cwiseProduct(v.cwiseAbs())).cwiseProduct(v) - (Dl + Dq.cwiseProduct(vr.cwiseAbs())).cwiseProduct(vr);
}

MomentumObserverConfig ObserverConfig(const ControllerConfig& c) {
  MomentumObserverConfig p;
  p.object = c.object;
  p.load_share = c.load_share;
  p.k_mu = c.K_mu;
  p.sample_period_s = c.control_period_s;
  return p;
}


}  // namespace

UvmsController::UvmsController(ControllerConfig config)
    : config_(std::move(config)),
      impedance_(config_.impedance),
      allocation_(ToGeometry(config_.thrusters)) {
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
  w.head<3>() = R_WO * M_c.cwiseProduct(R_WO.transpose() * ac_hat_W_);
  return w;
}

ControllerOutputs UvmsController::Step(const ControllerInputs& in, double dt) {
  ControllerOutputs out;
  const auto& arm = config_.arm.kinematics;

  // ---- own state: q, zeta, end effector, and the object through the rigid grasp (eq4)
  math::Vector10d q, zeta;
  q << in.p_WB, in.rpy_WB, in.q_m;
  zeta << in.v_WB_B, in.w_WB_B, in.qdot_m;
  const Eigen::Isometry3d X_WE = math::ForwardKinematics(arm, q);
  const math::Matrix6x10d J = math::GeometricJacobian(arm, q);  // eq222
  const Vector6 v_E = J * zeta;
  const Eigen::Isometry3d X_WO = X_WE * config_.X_EO;
  const Eigen::Matrix3d R_WO = X_WO.linear();
  const Eigen::Vector3d p_O = X_WO.translation();
  const Eigen::Vector3d p_OE_W = X_WE.translation() - p_O;  // l_i in W
  const Vector6 v_O = math::GraspJacobianInverse(p_OE_W) * v_E;  // inverse of eq4
  const Eigen::Vector3d rpy_O = math::RpyFromRotation(R_WO);
  Vector6 x_O;
  x_O << p_O, rpy_O;
  out.x_object = x_O;
  out.v_object = v_O;

  // F/T reading rotated to W: the wrench the object exerts on E, about E (lambda_i of eq6).
  Vector6 lambda;
  lambda << X_WE.linear() * in.force_E, X_WE.linear() * in.torque_E;
  out.measured_wrench = lambda;

  // ---- desired object motion: leader (eq8, eq9) or follower estimate (eq12, eq13, eq20)
  Eigen::Vector3d p_d;
  Eigen::Matrix3d R_d;
  Vector6 v_d, vdot_d;
  if (!started_) {
    if (leader_) leader_->Reset(x_O, in.t);
    if (estimator_) estimator_->Reset(x_O, in.t);
    if (observer_) observer_->Reset(v_O, R_WO, in.t);
  }
  if (leader_) {
    // The plan waits for a team that lags behind it (departure, docs/CONTROL.md): the field is
    // scaled by s in [0, 1] over this step (same integral curves), and so are the velocity and
    // acceleration the impedance law tracks.
    LeaderTrajectorySample s = leader_->Current();
    double scale = 1.0;
    const double wait = config_.mission->wait_distance_m;
    if (wait > 0.0) {
      const double lag = (p_O - s.pose.head<3>()).norm();
      scale = std::clamp(2.0 - 2.0 * lag / wait, 0.0, 1.0);
    }
    s.velocity *= scale;
    s.acceleration *= scale * scale;
    out.x_desired = s.pose;
    out.xdot_desired = s.velocity;
    out.xddot_desired = s.acceleration;
    const Eigen::Vector3d rpy_d = s.pose.tail<3>();
    p_d = s.pose.head<3>();
    R_d = math::RotationFromRpy(rpy_d);
    // v_d = J_O^-1(eta_d) xdot_d; vdot_d = J_O^-1 xddot_d + d/dt(J_O^-1) xdot_d.
    const Matrix6 Jinv = math::ObjectRepresentationJacobianInverse(rpy_d);
    v_d = Jinv * s.velocity;
    vdot_d = Jinv * s.acceleration +
             math::ObjectRepresentationJacobianInverseDot(rpy_d, s.velocity.tail<3>()) * s.velocity;
    leader_->Step(dt, scale);
    out.desired_source = ControllerOutputs::DesiredSource::kPlan;
    if (config_.explicit_comms) {
      // Explicit baseline: one frame with (t, x_d, xdot_d) per slot t = offset + m period.
      const double since = in.t - config_.explicit_offset_s;
      const int64_t slot = since < -1e-9 ? -1
                                         : static_cast<int64_t>(std::floor(since / config_.explicit_period_s + 1e-6));
      if (slot >= 0 && slot > last_slot_) {
        last_slot_ = slot;
        acomms::TrajectoryState st;
        st.t = in.t;
        st.x = s.pose;
        st.xdot = s.velocity;
        outgoing_ = acomms::EncodeTrajectoryState(st);
      }
    }
  } else {
    // eq20 uses the measured orientation eta_2,O.
    const Vector6 xdot_O = math::ObjectRepresentationJacobian(rpy_O) * v_O;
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
    const PrescribedPerformanceOutput e = estimator_->Evaluate(x_in, xdot_O);
    out.x_desired = e.xhat;
    out.xdot_desired = e.xhat_dot;
    out.xddot_desired = xddot_estimate_;
    out.estimation_error = e.e;
    out.rho = e.rho;
    p_d = e.xhat.head<3>();
    if (config_.hold_roll_pitch) {
      // Departure 7: the follower holds the object's roll and pitch of its first tick.
      if (!started_) roll_pitch_hold_ = x_O.segment<2>(3);
      out.x_desired.segment<2>(3) = roll_pitch_hold_;
    }
    R_d = math::RotationFromRpy(out.x_desired.tail<3>());
    // eq20: v_d = J_O^-1(eta_2,O) xhat_dot, then (departure) a first-order filter and bounds;
    // vdot_d is the filter's own derivative, consistent with the filtered v_d.
    const Matrix6 Jinv = math::ObjectRepresentationJacobianInverse(rpy_O);
    Vector6 v_raw = Jinv * e.xhat_dot;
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
    vdot_d = a_d_filtered_;
    v_d = v_d_filtered_;
    const PrescribedPerformanceOutput next = estimator_->Step(x_in, xdot_O, dt);
    xddot_estimate_ = next.xhat_ddot_mean;
    out.desired_source = ControllerOutputs::DesiredSource::kEstimator;
    if (config_.explicit_comms && leader_state_) {
      // Explicit baseline (docs/CONTROL.md): the leader's state, extrapolated at constant
      // velocity over its age, replaces the estimate while it is fresh; the estimator runs on
      // underneath, so that it is current when the frames stop.
      const double age = in.t - leader_state_->t;
      out.comm_age = age;
      if (age >= 0.0 && age < config_.explicit_max_age_s) {
        Vector6 x_e = leader_state_->x + age * leader_state_->xdot;
        for (int j = 3; j < 6; ++j) x_e(j) = math::WrapAngle(x_e(j));
        const Vector6 xdot_e = leader_state_->xdot;
        out.x_desired = x_e;
        out.xdot_desired = xdot_e;
        out.xddot_desired = Vector6::Zero();
        out.desired_source = ControllerOutputs::DesiredSource::kLeaderFrame;
        p_d = x_e.head<3>();
        R_d = math::RotationFromRpy(x_e.tail<3>());
        const Matrix6 Jinv_e = math::ObjectRepresentationJacobianInverse(x_e.tail<3>());
        v_d = Jinv_e * xdot_e;
        vdot_d = math::ObjectRepresentationJacobianInverseDot(x_e.tail<3>(), xdot_e.tail<3>()) * xdot_e;
      }
    }
  }

  // ---- object model share and external wrench (momen_obj, lowpass, external_estimate)
  ImpedanceInputs ii;
  ii.p_O = p_O;
  ii.R_WO = R_WO;
  ii.v_O = v_O;
  ii.p_d = p_d;
  ii.R_d = R_d;
  ii.v_d = v_d;
  ii.vdot_d = vdot_d;
  ii.lambda = lambda;
  ii.p_OE_W = p_OE_W;
  // The object's static load (departure 11): what the robots together must apply to hold it at
  // rest: its net weight (the restoring part of n_O), minus the current's wrench on it at this
  // vehicle's own current estimate (ObjectCurrentWrenchW) and minus the force of the current's
  // acceleration ((rho V + M_A) a_c, departure 14).
  const bool follower_carries_load = !leader_ && observer_ && config_.object_load_feedforward;
  Vector6 static_load = Vector6::Zero();
  if (follower_carries_load) {
    static_load = ObjectBiasW(config_.object, Vector6::Zero(), R_WO) -
                  ObjectCurrentWrenchW(config_.object, v_O, R_WO, vc_hat_W_) - ObjectCurrentInertialW(R_WO);
  }
  if (observer_) {
    const Vector6 zeta_i = started_ ? observer_->Step(v_O, R_WO, dt_prev_) : Vector6::Zero();
    // external_estimate, with the reading passed through the observer's own low-pass so that
    // both terms carry the same lag (otherwise every change of the robot's own wrench shows up
    // as an external disturbance for ~1/K_mu).
    const Vector6 JTlambda = math::GraspJacobian(p_OE_W).transpose() * lambda;
    if (!started_) {
      jtl_filtered_ = Vector6::Zero();
    } else {
      for (int j = 0; j < 6; ++j) {
        const double a = 1.0 - std::exp(-config_.K_mu(j) * dt_prev_);
        jtl_filtered_(j) += a * (JTlambda(j) - jtl_filtered_(j));
      }
    }
    ii.lambda_ei = ExternalWrenchEstimate(zeta_i, jtl_filtered_);
    ii.M_Oi = config_.load_share * ObjectInertiaW(config_.object, R_WO);
    ii.n_Oi = config_.load_share * ObjectBiasW(config_.object, v_O, R_WO);
    if (follower_carries_load) {
      // Departure 11: eq. external_estimate reads the follower's own push as everyone's, so at
      // rest its desired wrench is its own push and the adaptation (eq10c) drives that push to
      // zero: the load would land on the leader. The follower expects to carry its share of
      // the static load, so that the law settles where its push is that share.
      ii.lambda_ei += config_.load_share * static_load;
    }
  } else {
    ii.M_Oi.setZero();
    ii.n_Oi.setZero();
  }
  out.external_wrench = ii.lambda_ei;

  // ---- the impedance law (desired_wrench, eq32-eq38, eq10a-eq10c)
  ii.actuators_free = actuators_free_;
  const ImpedanceOutputs io = impedance_.Step(ii, dt);
  out.pose_error = io.pose_error;
  out.z = io.z;
  out.u = io.u;
  out.v_desired = v_d;
  out.theta_norm = io.theta_norm;
  out.theta_d_norm = io.theta_d_norm;

  // ---- task space to actuators: tau = J^T u + N tau_0 (eq. UVMS_task_space)
  // The arm carries u from the vehicle to the object: never ask it for more than its joints
  // hold (departure, docs/CONTROL.md): u is scaled down, direction kept, so that the joint
  // torques J_q^T u stay within 80% of the limits.
  Vector6 u_cmd = io.u;
  if (follower_carries_load) {
    // Departure 11: the follower also feeds its share of the static load (above) forward.
    out.object_load_feedforward =
        config_.load_share * math::GraspJacobianInverseTranspose(p_OE_W) * static_load;
    // u carries -g lambda (eq10a, departure 8): at rest the end effector's push is then
    // u_rest / (1 - g), so (1 - g) of the share goes into u for the push to be the share.
    u_cmd += (1.0 - config_.impedance.force_cancellation_gain) * out.object_load_feedforward;
  }
  {
    const Eigen::Vector4d tq = J.rightCols<4>().transpose() * u_cmd;
    double scale = 1.0;
    for (int j = 0; j < 4; ++j) {
      const double cap = 0.8 * config_.arm.joint_torque_limit_nm(j);
      if (std::abs(tq(j)) > cap) scale = std::min(scale, cap / std::abs(tq(j)));
    }
    u_cmd *= scale;
    out.u = u_cmd;
    // Anti-windup (departure 9): the next adaptation step knows the arm could not carry u.
    // Without an object the arm carries no load, so its cap is not a saturation of the law.
    actuators_free_ = scale >= 1.0 || !config_.has_object;
  }
  math::Vector10d tau = J.transpose() * u_cmd;
  // Vehicle disturbance observer (departure, docs/CONTROL.md; the role of Delta_i theta_d,i
  // for the vehicle's own unmodelled forces, chiefly the current's drag): from the body
  // momentum balance M nudot + C(nu) nu + D(nu) nu + g = tau_thr + tau_arm + d with the nominal
  // vehicle model, d_raw = M (nu_k - nu_k-1)/T - tau_thr - tau_arm + C nu + D nu + g, low-passed.
  Vector6 nu;
  nu << in.v_WB_B, in.w_WB_B;
  Vector6 tau_arm;  // the arm's reaction on the vehicle: the F/T wrench carried to B (J_v^T lambda)
  tau_arm = J.leftCols<6>().transpose() * lambda;
  const Eigen::Matrix3d R_WB = math::RotationFromRpy(in.rpy_WB);
  const Eigen::Vector3d Dl = config_.vehicle_linear_damping.head<3>();
  const Eigen::Vector3d Dq = config_.vehicle_quadratic_damping.head<3>();
  if (started_ && config_.disturbance_observer_rate > 0.0 && dt_prev_ > 0.0) {
    Vector6 Mdiag;
    Mdiag << config_.vehicle_mass_diag, config_.vehicle_inertia_diag;
    const Eigen::Vector3d v = nu.head<3>(), w = nu.tail<3>();
    const Eigen::Vector3d Mv = Mdiag.head<3>().cwiseProduct(v), Mw = Mdiag.tail<3>().cwiseProduct(w);
    Vector6 coriolis;
    coriolis << w.cross(Mv), w.cross(Mw) + v.cross(Mv);
    const Vector6 damping = (config_.vehicle_linear_damping +
                             config_.vehicle_quadratic_damping.cwiseProduct(nu.cwiseAbs()))
                                .cwiseProduct(nu);
    const Eigen::Vector3d fg = R_WB.transpose() * Eigen::Vector3d(0, 0, config_.vehicle_mass_kg * config_.gravity);
    const Eigen::Vector3d fb = -R_WB.transpose() *
                               Eigen::Vector3d(0, 0, config_.water_density * config_.gravity * config_.vehicle_volume_m3);
    Vector6 restoring;  // Fossen's g(eta): minus the applied gravity and buoyancy
    restoring << -(fg + fb), -config_.vehicle_cob_m.cross(fb);
    // The F/T reading of this tick is the mean reaction over the interval that just ended, the
    // same interval over which tau_thr_prev_ acted and nu changed.
    const Vector6 d_raw = Mdiag.cwiseProduct(nu - nu_prev_) / dt_prev_ - tau_thr_prev_ -
                          tau_arm + coriolis + damping + restoring;
    const double a = 1.0 - std::exp(-config_.disturbance_observer_rate * dt_prev_);
    if (config_.current_observer) {
      // Forces: explained by a water current v_c (W) through the nominal drag, so that the
      // velocity-dependent part of the compensation is evaluated at the present velocity (a
      // low-passed force would cancel, with a lag, the extra damping the current gives; that
      // lag acts as negative damping on the team). One Newton step per body axis on the
      // residual, scaled by a: v_c moves towards the value that explains d_raw.
      const Eigen::Vector3d vr = v - R_WB.transpose() * vc_hat_W_;
      const Eigen::Vector3d model = CurrentForce(Dl, Dq, v, vr);
      // The slope d(model)/d(v_c) per axis, Dl + 2 Dq |v_r|, taken at |v_r| >= kCurrentSlopeSpeed:
      // on an axis without linear damping (BlueROV2 sway) the slope at v_r = 0 is 0, and a
      // Newton step there turns a few newtons of residual into metres per second.
      const Eigen::Vector3d slope =
          Dl + 2.0 * Dq.cwiseProduct(vr.cwiseAbs().cwiseMax(kCurrentSlopeSpeed));
      const Eigen::Vector3d step_B = (d_raw.head<3>() - model).cwiseQuotient(slope.cwiseMax(1.0));
      const Eigen::Vector3d vc_before = vc_hat_W_;
      vc_hat_W_ += a * (R_WB * step_B);
      if (vc_hat_W_.norm() > kMaxCurrentEstimate) vc_hat_W_ *= kMaxCurrentEstimate / vc_hat_W_.norm();
      // The current's rate, low-passed at the observer's own rate. Its acceleration pushes the
      // object with (rho V + M_A) a_c (Froude-Krylov and added mass), a quarter period ahead of
      // the drag: the followers' static load carries their share of it (departure 11). The
      // vehicle's own share stays in the fit above (adding it there only added the noise of
      // this derivative to the compensation).
      ac_hat_W_ += a * ((vc_hat_W_ - vc_before) / dt_prev_ - ac_hat_W_);
      d_hat_.tail<3>() += a * (d_raw.tail<3>() - d_hat_.tail<3>());
    } else {
      d_hat_ += a * (d_raw - d_hat_);
    }
  }
  if (config_.current_observer && started_) {
    // The force the estimated current exerts beyond the still-water drag, at the present velocity.
    const Eigen::Vector3d v = nu.head<3>();
    d_hat_.head<3>() = CurrentForce(Dl, Dq, v, v - R_WB.transpose() * vc_hat_W_);
  }
  nu_prev_ = nu;
  out.vehicle_disturbance = d_hat_;

  if (config_.arm_servo) {
    // Joint-servo mode: the arm holds its nominal joints (its own loop), so the end-effector
    // wrench comes from the vehicle: J_v^T u (minus the vehicle's own estimated disturbance);
    // the arm part of J^T u is the servo's feed-forward.
    out.joint_servo = true;
    out.joint_position_ref = config_.nominal_joints;
  } else {
    // Null space: keep the vehicle level and the arm near its nominal pose, without disturbing
    // the end-effector wrench: N = I - J^T (J^+)^T, J^+ = W^-1 J^T (J W^-1 J^T)^-1, W a
    // diagonal inertia-like weight.
    math::Vector10d w_diag;
    w_diag << config_.vehicle_mass_diag, config_.vehicle_inertia_diag, Eigen::Vector4d::Constant(0.05);
    const math::Vector10d Winv = w_diag.cwiseInverse();
    const Matrix6 JWJ = J * Winv.asDiagonal() * J.transpose();
    const Eigen::Matrix<double, 10, 6> Jpinv = Winv.asDiagonal() * J.transpose() * JWJ.inverse();
    const Eigen::Matrix<double, 10, 10> N =
        Eigen::Matrix<double, 10, 10>::Identity() - J.transpose() * Jpinv.transpose();
    math::Vector10d tau0 = math::Vector10d::Zero();
    const auto& ns = config_.null_space;
    tau0(3) = -ns.level_stiffness_nm * math::WrapAngle(in.rpy_WB.x()) - ns.level_damping_nms * in.w_WB_B.x();
    tau0(4) = -ns.level_stiffness_nm * math::WrapAngle(in.rpy_WB.y()) - ns.level_damping_nms * in.w_WB_B.y();
    tau0.tail<4>() = -ns.joint_stiffness_nm * (in.q_m - config_.nominal_joints) - ns.joint_damping_nms * in.qdot_m;
    tau += N * tau0;
  }

  // Body wrench (minus the estimated disturbance) -> 8 thrusters; joint torques within limits.
  const ThrusterAllocationResult a = allocation_.Allocate(tau.head<6>() - d_hat_);
  tau_thr_prev_ = a.achieved_wrench_B;
  out.thrust = a.thrust_N;
  out.thrust_saturated = a.saturated;
  if (a.saturated) actuators_free_ = false;  // anti-windup: the thrusters could not deliver either
  out.joint_torque = tau.tail<4>()
                         .cwiseMax(-config_.arm.joint_torque_limit_nm)
                         .cwiseMin(config_.arm.joint_torque_limit_nm);
  started_ = true;
  dt_prev_ = dt;
  return out;
}

}  // namespace uvms::ctrl
