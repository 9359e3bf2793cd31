#pragma once
/// <V>_CTRL (ctrl_status_t, docs/ICD.md) from plain values: what a controller reports after
/// each step. Eigen values in, so that the bus does not depend on the controller
/// (vehicle_ctrl/): uvms_ctrl copies its step's outputs into these.
#include <cstdint>

#include <Eigen/Core>

#include "uvms/ctrl_status_t.hpp"

namespace uvms::bus {

/// The fields of ctrl_status_t besides utime and tick (frames and units as there).
struct CtrlStatusValues {
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  bool leader = false;
  Vector6 x_desired = Vector6::Zero(), xdot_desired = Vector6::Zero(),
          xddot_desired = Vector6::Zero();
  Vector6 x_object = Vector6::Zero(), v_object = Vector6::Zero();
  Vector6 pose_error = Vector6::Zero(), estimation_error = Vector6::Zero(), rho = Vector6::Zero();
  Vector6 z = Vector6::Zero();
  double theta_norm = 0.0, theta_d_norm = 0.0;
  Vector6 external_wrench = Vector6::Zero(), measured_wrench = Vector6::Zero();
  Vector6 u = Vector6::Zero(), vehicle_disturbance = Vector6::Zero();
  int8_t desired_source = 0;  ///< ctrl_status_t::DESIRED_*
  double comm_age = -1.0;     ///< [s], -1: none
  double step_compute_time = 0.0;
  int32_t rejected_msg_count = 0;
  int32_t frames_sent = 0, frames_received = 0;
};

ctrl_status_t ToCtrlStatusMessage(int64_t utime, int64_t tick, const CtrlStatusValues& v);

}  // namespace uvms::bus
