// The Bullet plant. See plant.h and docs/MODEL.md ("Bullet multibody and constraints").
// The implementation is split by concern:
//   plant_impl.h / .cc       Plant::Impl: the state, the kinematics cache, clearance queries
//   plant_build.cc           Plant::Plant: the scene built from the config, in named steps
//   plant_step.cc            Plant::StepPhysics: hydrodynamics, actuators, Bullet, F/T, contacts
//   plant_readings.cc        sensors, truth, energy
//   grasp_solver.h / .cc     the grasp constraints solved exactly, and Bullet's world around it
//   arm_dynamics.h / .cc     the joint-space mass matrix of a UVMS
//   small_cholesky.h         the small dense Cholesky solver both use
//   cover_spheres.h / .cc    spheres covering a body, for clearance queries
//   bullet_conversions.h     Eigen <-> Bullet
// This file: the small accessors and commands.
#include <string>
#include "uvms/plant/plant.h"

#include <stdexcept>

#include "plant_impl.h"

namespace uvms::plant {

Plant::~Plant() = default;

int Plant::num_vehicles() const { return static_cast<int>(impl_->vehicles.size()); }
const World& Plant::world() const { return *impl_->world; }
Eigen::VectorXd Plant::StartConfiguration(int v) const { return impl_->vehicles.at(v).q0; }
int Plant::num_thrusters(int v) const { return impl_->vehicles.at(v).thrusters->size(); }
int Plant::num_joints(int v) const { return impl_->vehicles.at(v).joint_count; }
void Plant::SetHydroSwitches(const HydroSwitches& s) { impl_->switches = s; }
double Plant::HullSimulatedMass() const { return impl_->bodies[impl_->vehicles[0].bodies[0]].fold.mass_sim; }

Eigen::Isometry3d Plant::EndEffectorPose(int v) const {
  const auto& veh = impl_->vehicles.at(v);
  if (veh.num_links == 0) {
    throw std::logic_error("Plant::EndEffectorPose: vehicle " + veh.name + " has no arm (arm_model: none)");
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = impl_->EndEffectorPosition(veh);
  X.linear() = impl_->EndEffectorRotation(veh);
  return X;
}

void Plant::EnableProfiling(bool on) {
  impl_->profiling = on;
  impl_->profile = StepProfile();
  impl_->dyn->set_profiling(on);
}

Plant::StepProfile Plant::Profile() const {
  StepProfile p = impl_->profile;
  p.grasp_s = impl_->dyn->grasp_seconds();
  p.bullet_s -= p.grasp_s;
  return p;
}

void Plant::SetCommand(int v, const Eigen::VectorXd& thrust_N, const Eigen::VectorXd& tau_Nm) {
  auto& veh = impl_->vehicles.at(v);
  if (thrust_N.size() != veh.thrusters->size() || tau_Nm.size() != veh.joint_count) {
    throw std::invalid_argument("Plant::SetCommand: vehicle " + veh.name + " has " +
                                std::to_string(veh.thrusters->size()) + " thrusters and " +
                                std::to_string(veh.joint_count) + " joints, got " +
                                std::to_string(thrust_N.size()) + " thrust and " +
                                std::to_string(tau_Nm.size()) + " torque values");
  }
  veh.thrust_cmd = thrust_N;
  veh.tau_cmd = tau_Nm.cwiseMax(-config_.arm.joint_torque_limit_nm).cwiseMin(config_.arm.joint_torque_limit_nm);
}

void Plant::SetJointServo(int v, const Eigen::VectorXd& q_ref) {
  auto& veh = impl_->vehicles.at(v);
  if (q_ref.size() != veh.joint_count) {
    throw std::invalid_argument("Plant::SetJointServo: vehicle " + veh.name + " has " +
                                std::to_string(veh.joint_count) + " joints, got " +
                                std::to_string(q_ref.size()) + " references");
  }
  veh.servo = true;
  veh.q_ref = q_ref.cwiseMax(config_.arm.joint_lower_rad).cwiseMin(config_.arm.joint_upper_rad);
}

void Plant::ClearJointServo(int v) { impl_->vehicles.at(v).servo = false; }

}  // namespace uvms::plant

namespace uvms::plant {

Plant::HullKinematics Plant::Hull(int v) const {
  const Impl::Body& hull = impl_->bodies[impl_->vehicles.at(v).bodies[0]];
  HullKinematics k;
  k.p_WB = hull.p;
  k.R_WB = hull.R;
  k.v_WB_W = hull.v;
  k.w_WB_B = hull.R.transpose() * hull.w;
  return k;
}

}  // namespace uvms::plant
