// A controller of your own, in C++, on the project's installed libraries (docs/PLUGIN.md):
// one vehicle holding station. Built outside the source tree against the CMake package
// (find_package(uvms_coop), examples/cpp_controller/CMakeLists.txt), and run in place of
// uvms_ctrl:
//
//   scripts/run_scenario.sh examples/station_keeping.yaml --out out/cpp_station \
//       --controller UVMS0=/path/to/build/uvms_station_keeper
//
// It is given what uvms_ctrl is given (--config DIR/belief.json --vehicle V --lcm-url URL),
// reads its vehicle's belief with the project's config loader, allocates with the project's
// thruster allocation (the exact one uvms_ctrl uses) and speaks the lockstep protocol with the
// project's LockstepClient. The law: a PID on the pose in the body frame plus the model's
// gravity and buoyancy; the arm held where it starts by its own joint servo. Time comes from
// the ticks, never from a clock.

#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uvms/bus/auth.h"
#include "uvms/bus/command_messages.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"
#include "uvms/common/rotation.h"
#include "uvms/config/config.h"
#include "uvms/config/models.h"
#include "uvms/ctrl/thruster_allocation.h"

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

struct Model {
  std::vector<uvms::ctrl::ThrusterGeometry> thrusters;
  double weight_N = 0.0, buoyancy_N = 0.0;
  Eigen::Vector3d cog_B = Eigen::Vector3d::Zero(), cob_B = Eigen::Vector3d::Zero();
  int num_joints = 0;
};

// The vehicle's belief: its nominal vehicle model (thrusters, weight, buoyancy), the arm's joint
// count. Throws uvms::config::ConfigError naming the file and key.
Model LoadModel(const std::string& path, const std::string& vehicle) {
  const auto root = uvms::config::WithNominalDefaults(uvms::config::Node::LoadFile(path));
  const auto vehicles = root["vehicles"];
  for (size_t i = 0; i < vehicles.size(); ++i) {
    if (vehicles[i]["name"].AsString() != vehicle) continue;
    const auto vm = uvms::config::NominalVehicleModel(root, i);
    const auto water = root["nominal"]["water"];
    const double g = water["gravity_m_s2"].AsPositive();
    const double rho = water["density_kg_m3"].AsPositive();
    Model m;
    for (const auto& t : uvms::config::LoadThrusters(vm["thrusters"])) {
      m.thrusters.push_back({t.position_B, t.direction_B, t.max_forward_N, t.max_reverse_N});
    }
    const double ballast = vm.Has("ballast_kg") ? vm["ballast_kg"].AsNonNegative() : 0.0;
    m.weight_N = (vm["mass_kg"].AsPositive() + ballast) * g;
    m.buoyancy_N = rho * g * vm["volume_m3"].AsPositive();
    if (vm.Has("cog_m")) m.cog_B = vm["cog_m"].AsVector3();
    if (vm.Has("cob_m")) m.cob_B = vm["cob_m"].AsVector3();
    m.num_joints = static_cast<int>(root["nominal"]["arm_model"]["dh"].size());
    return m;
  }
  throw std::invalid_argument(path + ": no vehicle named '" + vehicle + "' in vehicles");
}

class StationKeeper {
 public:
  explicit StationKeeper(Model model) : model_(std::move(model)), allocation_(model_.thrusters) {}

  uvms::actuator_cmd_t Step(const uvms::tick_t& tick,
                                 const uvms::bus::SensorSnapshot& s) {
    uvms::bus::ActuatorCommand cmd = uvms::bus::ActuatorCommand::Off(
        {static_cast<int>(model_.thrusters.size()), model_.num_joints});
    if (!s.nav) return uvms::bus::ToCommandMessage(cmd);
    const Eigen::Vector3d p(s.nav->position[0], s.nav->position[1], s.nav->position[2]);
    const Eigen::Vector3d rpy(s.nav->rpy[0], s.nav->rpy[1], s.nav->rpy[2]);
    if (!p_ref_) {
      p_ref_ = p;
      yaw_ref_ = rpy.z();
    }
    if (!q_hold_ && s.joints) {
      q_hold_ = Eigen::VectorXd(model_.num_joints);
      for (int j = 0; j < model_.num_joints; ++j) (*q_hold_)(j) = s.joints->position[j];
    }
    const Eigen::Matrix3d R = uvms::math::RotationFromRpy(rpy);
    Vector6d e, rate;
    e << R.transpose() * (*p_ref_ - p), -rpy.x(), -rpy.y(), Wrap(yaw_ref_ - rpy.z());
    for (int i = 0; i < 3; ++i) {
      rate(i) = s.nav->linear_velocity[i];
      rate(3 + i) = s.nav->angular_velocity[i];
    }
    integral_ = (integral_ + kKi.cwiseProduct(e) * tick.dt).cwiseMax(-kILimit).cwiseMin(kILimit);
    Vector6d wrench = kKp.cwiseProduct(e) + integral_ - kKd.cwiseProduct(rate);
    // Cancel the hull's gravity (at the CoG) and buoyancy (at the CoB), in B.
    const Eigen::Vector3d down_B = R.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d f_w = model_.weight_N * down_B, f_b = -model_.buoyancy_N * down_B;
    wrench.head<3>() -= f_w + f_b;
    wrench.tail<3>() -= model_.cog_B.cross(f_w) + model_.cob_B.cross(f_b);
    cmd.thrust = allocation_.Allocate(wrench).thrust_N;
    if (q_hold_) {
      cmd.joint_servo = true;
      cmd.joint_position = *q_hold_;
    }
    return uvms::bus::ToCommandMessage(cmd);
  }

 private:
  // Gains per axis (surge, sway, heave | roll, pitch, yaw), as the Python example's.
  const Vector6d kKp = (Vector6d() << 60, 60, 60, 4, 4, 4).finished();
  const Vector6d kKi = (Vector6d() << 10, 10, 10, 1, 1, 1).finished();
  const Vector6d kKd = (Vector6d() << 60, 60, 60, 2, 2, 2).finished();
  const Vector6d kILimit = (Vector6d() << 20, 20, 20, 2, 2, 2).finished();
  Model model_;
  uvms::ctrl::ThrusterAllocation allocation_;
  std::optional<Eigen::Vector3d> p_ref_;
  double yaw_ref_ = 0.0;
  std::optional<Eigen::VectorXd> q_hold_;
  Vector6d integral_ = Vector6d::Zero();
};

}  // namespace

int main(int argc, char** argv) {
  std::string config, vehicle, url = uvms::bus::DefaultLcmUrl(), bus_key, bus_allow;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--config") config = argv[i + 1];
    else if (a == "--vehicle") vehicle = argv[i + 1];
    else if (a == "--lcm-url") url = argv[i + 1];
    else if (a == "--bus-key") bus_key = argv[i + 1];  // an authenticated bus (docs/SECURITY.md)
    else if (a == "--bus-allow-sources") bus_allow = argv[i + 1];
    else {
      std::cerr << "uvms_station_keeper: error: unknown argument '" << a << "'\n"
                << "usage: uvms_station_keeper --config BELIEF.json --vehicle V [--lcm-url URL] [--bus-key FILE]\n";
      return 2;
    }
  }
  if (config.empty() || vehicle.empty()) {
    std::cerr << "usage: uvms_station_keeper --config BELIEF.json --vehicle V [--lcm-url URL]\n";
    return 2;
  }
  std::optional<StationKeeper> keeper;
  int num_joints = 0;
  try {
    Model model = LoadModel(config, vehicle);
    num_joints = model.num_joints;
    keeper.emplace(std::move(model));
  } catch (const std::exception& e) {
    std::cerr << "uvms_station_keeper[" << vehicle << "]: config error: " << e.what() << "\n";
    return 2;
  }
  // Signs what it publishes and checks what it receives as V's controller, when given a key.
  uvms::bus::ApplyBusSecurityOrExit(bus_key, bus_allow, uvms::bus::CtrlSender(vehicle),
                                    "uvms_station_keeper");
  auto lcm = uvms::bus::OpenLcmOrExit(url, "uvms_station_keeper");
  uvms::bus::LockstepClient client(lcm.get(), vehicle, num_joints,
                                   [&](const uvms::tick_t& t,
                                       const uvms::bus::SensorSnapshot& s) {
                                     return keeper->Step(t, s);
                                   });
  std::cout << "uvms_station_keeper[" << vehicle << "]: listening on " << url << std::endl;
  const int rc = client.Run(60.0, 5.0);
  std::cout << "uvms_station_keeper[" << vehicle << "]: " << client.steps() << " ticks stepped, "
            << client.republished_commands() << " commands re-sent, exit " << rc << std::endl;
  return rc;
}
