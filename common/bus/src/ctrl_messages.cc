#include "uvms/bus/ctrl_messages.h"

namespace uvms::bus {
namespace {

void Copy6(double* dst, const CtrlStatusValues::Vector6& v) {
  for (int i = 0; i < 6; ++i) dst[i] = v(i);
}

}  // namespace

ctrl_status_t ToCtrlStatusMessage(int64_t utime, int64_t tick, const CtrlStatusValues& v) {
  ctrl_status_t st{};
  st.utime = utime;
  st.tick = tick;
  st.role = v.leader ? ctrl_status_t::ROLE_LEADER : ctrl_status_t::ROLE_FOLLOWER;
  Copy6(st.x_desired, v.x_desired);
  Copy6(st.xdot_desired, v.xdot_desired);
  Copy6(st.xddot_desired, v.xddot_desired);
  Copy6(st.x_object, v.x_object);
  Copy6(st.v_object, v.v_object);
  Copy6(st.pose_error, v.pose_error);
  Copy6(st.estimation_error, v.estimation_error);
  Copy6(st.rho, v.rho);
  Copy6(st.z, v.z);
  st.theta_norm = v.theta_norm;
  st.theta_d_norm = v.theta_d_norm;
  Copy6(st.external_wrench, v.external_wrench);
  Copy6(st.measured_wrench, v.measured_wrench);
  Copy6(st.u, v.u);
  Copy6(st.vehicle_disturbance, v.vehicle_disturbance);
  st.desired_source = v.desired_source;
  st.comm_age = v.comm_age;
  st.step_compute_time = v.step_compute_time;
  st.rejected_msg_count = v.rejected_msg_count;
  st.frames_sent = v.frames_sent;
  st.frames_received = v.frames_received;
  return st;
}

}  // namespace uvms::bus
