#pragma once
/// One vehicle's controller: from its own sensor readings to its actuator setpoints.
///  leader:   navigation function -> desired object trajectory (Sec. III.A, eq8, eq9)
///  follower: prescribed-performance estimate of it (Sec. III.C, eq11-eq13, eq20)
///  both:     momentum observer (momen_obj, lowpass, external_estimate), adaptive impedance law
///            (desired_wrench, eq32-eq38, eq10a-eq10c), tau = J^T u + null-space term,
///            vehicle disturbance observer (VehicleDisturbanceObserver), thruster allocation,
///            joint torques.
/// Explicit state; Step(inputs, dt); time only from the inputs.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/acomms/frame_codec.h"
#include "uvms/common/eigen_types.h"
#include "uvms/ctrl/controller_config.h"
#include "uvms/ctrl/impedance_controller.h"
#include "uvms/ctrl/momentum_observer.h"
#include "uvms/ctrl/thruster_allocation.h"
#include "uvms/ctrl/vehicle_disturbance_observer.h"

namespace uvms::ctrl {

/// The vehicle's own sensors at one tick.
struct ControllerInputs {
  double t = 0.0;                                         ///< simulation time of the tick [s]
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();         ///< nav position (NED) [m]
  Eigen::Vector3d rpy_WB = Eigen::Vector3d::Zero();       ///< nav attitude [rad]
  Eigen::Vector3d v_WB_B = Eigen::Vector3d::Zero();       ///< nav body velocity [m/s]
  Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero();       ///< nav body rate [rad/s]
  math::ArmVector q_m;     ///< joints [rad], the arm's m (arm_model.dh rows)
  math::ArmVector qdot_m;  ///< joint rates [rad/s], m
  Eigen::Vector3d force_E = Eigen::Vector3d::Zero();      ///< F/T force (object on E), in E [N]
  Eigen::Vector3d torque_E = Eigen::Vector3d::Zero();     ///< F/T torque about E, in E [N m]
};

struct ControllerOutputs {
  Eigen::VectorXd thrust;           ///< [N], one per thruster of the vehicle's layout
  math::ArmVector joint_torque;     ///< [N m], m
  bool joint_servo = false;         ///< servo mode
  math::ArmVector joint_position_ref;  ///< [rad], m (servo mode)
  /// The part of the body wrench request (minus d_hat) the thrusters cannot produce at all (a
  /// rank < 6 layout: its component outside range(B)), dropped by the allocation [N, N m].
  Vector6 unachievable_wrench_B = Vector6::Zero();
  // Status (<V>_CTRL).
  Vector6 x_desired = Vector6::Zero(), xdot_desired = Vector6::Zero(), xddot_desired = Vector6::Zero();
  Vector6 x_object = Vector6::Zero(), v_object = Vector6::Zero();
  Vector6 pose_error = Vector6::Zero(), estimation_error = Vector6::Zero(), rho = Vector6::Zero();
  Vector6 z = Vector6::Zero(), external_wrench = Vector6::Zero(), measured_wrench = Vector6::Zero();
  Vector6 u = Vector6::Zero();
  Vector6 v_desired = Vector6::Zero();  ///< v_d the impedance law tracks (W) [m/s, rad/s]
  /// Follower: its share of the object's static load (net weight, current) added to u (at E,
  /// W) [N, N m] (departure 11).
  Vector6 object_load_feedforward = Vector6::Zero();
  double theta_norm = 0.0, theta_d_norm = 0.0;
  bool thrust_saturated = false;
  Vector6 vehicle_disturbance = Vector6::Zero();  ///< d_hat, body frame [N, N m]
  /// Where x_desired came from this step.
  enum class DesiredSource { kPlan, kEstimator, kLeaderFrame };
  DesiredSource desired_source = DesiredSource::kPlan;
  /// Explicit follower: age of the newest leader state held, -1 if none [s].
  double comm_age = -1.0;
};

class UvmsController {
 public:
  /// @throws std::invalid_argument on inconsistent gains (the loader checks them first).
  /// Sizes come from the config: m = config.arm.num_joints() joints (q, zeta of 6 + m, J of
  /// 6 x (6 + m), fixed-capacity storage), n = config.thrusters.size() thrusters.
  explicit UvmsController(ControllerConfig config);

  int num_joints() const { return config_.arm.num_joints(); }
  int num_thrusters() const { return allocation_.size(); }
  ~UvmsController();

  /// One control step at inputs.t; dt is the time to the next step [s] (the tick period).
  /// @throws std::domain_error near the Euler singularity (object pitch +-90 deg).
  ControllerOutputs Step(const ControllerInputs& in, double dt);

  const ControllerConfig& config() const { return config_; }

  /// Explicit communication (config().explicit_comms), before Step: the payloads the modem
  /// delivered this tick. A follower keeps the newest leader trajectory state among them;
  /// anything else is ignored. Returns how many were trajectory states.
  int ReceiveFrames(const std::vector<std::vector<uint8_t>>& payloads);
  /// Explicit communication, after Step: the frame the leader hands its modem at this tick
  /// (empty: none this tick).
  std::vector<uint8_t> TakeOutgoingFrame();

 private:
  // What the vehicle knows of itself and of the object at this tick (the first step of Step).
  struct OwnState {
    math::UvmsJacobian J;         // geometric Jacobian (eq222), 6 x (6 + m)
    Eigen::Isometry3d X_WE;       // end effector pose
    Eigen::Matrix3d R_WO;         // object attitude through the rigid grasp
    Eigen::Vector3d p_O;          // object position (W) [m]
    Eigen::Vector3d p_OE_W;       // l_i: grasp point relative to the object, W [m]
    Eigen::Vector3d rpy_O;        // object roll, pitch, yaw [rad]
    Vector6 v_O;                  // object velocity [pdot; omega], W
    Vector6 x_O;                  // object pose [p_O; rpy_O]
    Vector6 lambda;               // F/T reading in W (object on E, about E) [N; N m]
  };
  // The desired object motion the impedance law tracks.
  struct DesiredMotion {
    Eigen::Vector3d p_d;
    Eigen::Matrix3d R_d;
    Vector6 v_d, vdot_d;  // W [m/s, rad/s], [m/s^2, rad/s^2]
  };

  // Own state: q, zeta, end effector, the object through the rigid grasp (eq4) and the F/T
  // reading rotated to W (lambda_i of eq6).
  OwnState OwnKinematics(const ControllerInputs& in, ControllerOutputs* out) const;
  // First tick: starts the leader plan, the estimator and the momentum observer at x_O, v_O.
  void StartLaws(const OwnState& s, double t);
  // Leader: the plan (eq8, eq9), slowed for a lagging team; advances the plan by dt.
  DesiredMotion LeaderDesired(const OwnState& s, double t, double dt, ControllerOutputs* out);
  // Leader, explicit baseline: the frame of this tick's slot, if any.
  void LeaderSendFrame(const LeaderTrajectorySample& sample, double t);
  // Follower: the estimate (eq12, eq13, eq20), filtered; or the leader's frame while fresh.
  DesiredMotion FollowerDesired(const OwnState& s, double t, double dt, ControllerOutputs* out);
  // Follower: the object pose fused with its velocity (complementary filter) or the raw pose.
  Vector6 FusedObjectPose(const Vector6& x_O, const Vector6& xdot_O);
  // Follower: eq20's v_d bounded and through the second-order filter; its derivative in a_d.
  void FilterDesiredVelocity(const Eigen::Vector3d& rpy_O, const Vector6& xhat_dot, double dt);
  // Follower, explicit baseline: replaces *d by the leader's extrapolated state while fresh.
  void ApplyLeaderFrame(double t, DesiredMotion* d, ControllerOutputs* out) const;
  // The object's static load a follower carries a share of (departure 11), W [N; N m].
  Vector6 StaticLoad(const OwnState& s) const;
  // Object model share and external wrench (momen_obj, lowpass, external_estimate) into *ii.
  void ObjectShare(const OwnState& s, const Vector6& static_load, ImpedanceInputs* ii);
  // u with the follower's load feed-forward, scaled to the joint-torque limits (departure 13).
  Vector6 FeasibleWrench(const OwnState& s, const Vector6& u, const Vector6& static_load,
                         ControllerOutputs* out);
  // The vehicle disturbance observer's sample of this tick; returns d_hat (B).
  Vector6 VehicleDisturbance(const ControllerInputs& in, const OwnState& s);
  // Arm mode: the servo references, or the null-space term added to *tau.
  void ArmAndNullSpace(const ControllerInputs& in, const OwnState& s, math::UvmsVector* tau,
                       ControllerOutputs* out) const;
  // Body wrench minus d_hat to the thrusters; joint torques within their limits.
  void Actuate(const math::UvmsVector& tau, const Vector6& d_hat, ControllerOutputs* out);
  // The force of the estimated current's acceleration on the object (Froude-Krylov + added
  // mass, (rho V + M_A) a_c), in W [N].
  Vector6 ObjectCurrentInertialW(const Eigen::Matrix3d& R_WO) const;

  ControllerConfig config_;
  ImpedanceController impedance_;
  ThrusterAllocation allocation_;
  std::unique_ptr<MomentumObserver> observer_;
  std::unique_ptr<LeaderTrajectory> leader_;
  std::unique_ptr<PrescribedPerformanceEstimator> estimator_;
  Vector6 xddot_estimate_ = Vector6::Zero();
  Vector6 v_d_filtered_ = Vector6::Zero();  // follower: filtered desired velocity (W)
  Vector6 a_d_filtered_ = Vector6::Zero();  // follower: its derivative (second-order filter state)
  Vector6 xdot_prev_ = Vector6::Zero();     // follower: last measured xdot_O (pose fusion)
  Vector6 x_O_fused_ = Vector6::Zero();    // follower: object pose fused with its velocity [m, rad]
  Vector6 jtl_filtered_ = Vector6::Zero();  // J_iO^T lambda_i through the observer's low-pass
  // Vehicle disturbance observer (d_hat in B, the current v_c and its rate in W), and the body
  // wrench the thrusters achieved over the last interval (its input).
  VehicleDisturbanceObserver disturbance_;
  Vector6 tau_thr_prev_ = Vector6::Zero();
  double dt_prev_ = 0.0;
  bool started_ = false;
  bool actuators_free_ = true;  // the last u reached the actuators unscaled (anti-windup)
  Eigen::Vector2d roll_pitch_hold_ = Eigen::Vector2d::Zero();  // follower: held object roll, pitch
  // Explicit communication baseline.
  std::optional<acomms::TrajectoryState> leader_state_;  // follower: newest leader state held
  std::vector<uint8_t> outgoing_;                        // leader: the frame of this tick
  int64_t last_slot_ = -1;                               // leader: last send slot used
};

}  // namespace uvms::ctrl
