#include "uvms/ctrl/controller_config.h"

#include <cmath>

#include "uvms/common/placement.h"
#include "uvms/common/rotation.h"
#include "error_text.h"

namespace uvms::ctrl {
namespace {

using config::ConfigError;
using config::Node;

Vector6 Get6(const Node& parent, const std::string& key, const Vector6& fallback) {
  return parent.Has(key) ? config::AsPositive6(parent[key], "") : fallback;
}

Vector10 Get10(const Node& parent, const std::string& key, const Vector10& fallback) {
  if (!parent.Has(key)) return fallback;
  const auto v = parent[key].AsDoubles(10);
  Vector10 out;
  for (int i = 0; i < 10; ++i) out(i) = v[i];
  return out;
}

Vector6 GetAny6(const Node& parent, const std::string& key, const Vector6& fallback) {
  if (!parent.Has(key)) return fallback;
  const auto v = parent[key].AsDoubles(6);
  Vector6 out;
  for (int i = 0; i < 6; ++i) out(i) = v[i];
  return out;
}

void LoadGains(const Node& c, ControllerConfig* cfg) {
  c.CheckKeys({"load_share", "M_dO", "D_dO", "K_dO", "M_d", "D_d", "K_d", "F_root", "K", "Gamma", "Gamma_d",
               "theta0", "theta_min", "theta_max", "theta_d0", "theta_d_min", "theta_d_max",
               "force_cancellation_gain", "internal_wrench", "K_mu", "object_load_feedforward", "estimator", "null_space",
               "arm_mode", "disturbance_observer_rate", "disturbance_observer_model", "disturbance_observer_lead",
               "communication", "explicit"});
  if (c.Has("communication")) {
    const std::string m = c["communication"].AsString();
    if (m != "lean" && m != "explicit") {
      c["communication"].Fail("'lean' (the paper: nothing is sent) or 'explicit' (the leader "
                              "broadcasts its trajectory over the acoustic channel)");
    }
    cfg->explicit_comms = m == "explicit";
  }
  if (c.Has("explicit")) {
    const Node x = c["explicit"];
    x.CheckKeys({"period_s", "offset_s", "max_age_s"});
    if (x.Has("period_s")) cfg->explicit_period_s = x["period_s"].AsInRange(1e-3, 3600.0, "[s]");
    if (x.Has("offset_s")) cfg->explicit_offset_s = x["offset_s"].AsInRange(0.0, 3600.0, "[s]");
    if (x.Has("max_age_s")) cfg->explicit_max_age_s = x["max_age_s"].AsPositive("[s]");
  }
  if (c.Has("disturbance_observer_model")) {
    const std::string m = c["disturbance_observer_model"].AsString();
    if (m != "current" && m != "wrench") c["disturbance_observer_model"].Fail("'current' or 'wrench'");
    cfg->current_observer = (m == "current");
  }
  if (c.Has("disturbance_observer_lead")) cfg->disturbance_observer_lead = c["disturbance_observer_lead"].AsBool();
  if (c.Has("disturbance_observer_rate")) {
    cfg->disturbance_observer_rate = c["disturbance_observer_rate"].AsNonNegative("[1/s]");
  }
  if (c.Has("arm_mode")) {
    const std::string mode = c["arm_mode"].AsString();
    if (mode != "servo" && mode != "torque") c["arm_mode"].Fail("'servo' or 'torque'");
    cfg->arm_servo = mode == "servo";
  }
  ImpedanceGains& g = cfg->impedance;
  g.M_dO = Get6(c, "M_dO", g.M_dO);
  g.D_dO = Get6(c, "D_dO", g.D_dO);
  g.K_dO = Get6(c, "K_dO", g.K_dO);
  g.M_d = Get6(c, "M_d", g.M_d);
  g.D_d = Get6(c, "D_d", g.D_d);
  g.K_d = Get6(c, "K_d", g.K_d);
  if (c.Has("F_root")) {
    const Node r = c["F_root"];
    if (r.size() != 6) r.Fail("a sequence of 6 entries, each 'larger' or 'smaller'");
    for (size_t i = 0; i < 6; ++i) {
      const std::string v = r[i].AsString();
      if (v != "larger" && v != "smaller") r[i].Fail("'larger' or 'smaller'");
      g.F_smaller_root[i] = (v == "smaller");
    }
  }
  g.K = Get6(c, "K", g.K);
  if (c.Has("Gamma")) {
    const double s = c["Gamma"].AsPositive();
    g.Gamma = Vector10::Constant(s);
  }
  if (c.Has("Gamma_d")) g.Gamma_d = Vector6::Constant(c["Gamma_d"].AsPositive());
  g.theta0 = Get10(c, "theta0", g.theta0);
  g.theta_min = Get10(c, "theta_min", g.theta_min);
  g.theta_max = Get10(c, "theta_max", g.theta_max);
  g.theta_d0 = GetAny6(c, "theta_d0", g.theta_d0);
  g.theta_d_min = GetAny6(c, "theta_d_min", g.theta_d_min);
  g.theta_d_max = GetAny6(c, "theta_d_max", g.theta_d_max);
  if (c.Has("force_cancellation_gain")) {
    g.force_cancellation_gain = c["force_cancellation_gain"].AsInRange(0.0, 1.0);
  }
  g.lambda_int = GetAny6(c, "internal_wrench", g.lambda_int);
  if (c.Has("object_load_feedforward")) {
    cfg->object_load_feedforward = c["object_load_feedforward"].AsBool();
  }
  if (c.Has("K_mu")) cfg->K_mu = Vector6::Constant(c["K_mu"].AsPositive("[1/s]"));
  if (cfg->K_mu.maxCoeff() * cfg->control_period_s >= 1.0) {
    c["K_mu"].Fail("K_mu * control_period_s well below 2 (docs/CONTROL.md departure 12); this code asks < 1");
  }
  if (c.Has("estimator")) {
    const Node e = c["estimator"];
    e.CheckKeys({"k", "rho_0", "rho_inf", "lambda", "max_substep_s", "velocity_filter_s", "reacquire",
                 "max_speed_m_s", "max_rate_rad_s", "pose_fusion_time_s", "angular_feedforward",
                 "hold_roll_pitch", "drag_compensation"});
    if (e.Has("drag_compensation")) cfg->follower_drag_compensation = e["drag_compensation"].AsBool();
    if (e.Has("hold_roll_pitch")) cfg->hold_roll_pitch = e["hold_roll_pitch"].AsBool();
    if (e.Has("angular_feedforward")) {
      cfg->estimate_angular_feedforward =
          e["angular_feedforward"].AsInRange(0.0, 1.0, "(1: the paper's eq20; 0: followers damp rotation)");
    }
    if (e.Has("pose_fusion_time_s")) cfg->pose_fusion_time_s = e["pose_fusion_time_s"].AsNonNegative("[s]");
    if (e.Has("reacquire")) cfg->estimator.reacquire = e["reacquire"].AsBool();
    if (e.Has("velocity_filter_s")) cfg->estimate_velocity_filter_s = e["velocity_filter_s"].AsNonNegative("[s]");
    if (e.Has("max_speed_m_s")) cfg->estimate_max_speed_m_s = e["max_speed_m_s"].AsPositive("[m/s]");
    if (e.Has("max_rate_rad_s")) cfg->estimate_max_rate_rad_s = e["max_rate_rad_s"].AsPositive("[rad/s]");
    auto& p = cfg->estimator;
    if (e.Has("k")) p.k = Vector6::Constant(e["k"].AsPositive());
    if (e.Has("rho_0")) p.rho_0 = config::AsPositive6(e["rho_0"], "[m, rad]");
    if (e.Has("rho_inf")) p.rho_inf = Vector6::Constant(e["rho_inf"].AsPositive("[m, rad]"));
    if (e.Has("lambda")) p.lambda = e["lambda"].AsPositive("[1/s]");
    if (e.Has("max_substep_s")) p.max_substep = e["max_substep_s"].AsPositive("[s]");
  }
  if (c.Has("null_space")) {
    const Node n = c["null_space"];
    n.CheckKeys({"level_stiffness_nm", "level_damping_nms", "joint_stiffness_nm", "joint_damping_nms"});
    auto& ns = cfg->null_space;
    ns.level_stiffness_nm = n.GetDouble("level_stiffness_nm", ns.level_stiffness_nm);
    ns.level_damping_nms = n.GetDouble("level_damping_nms", ns.level_damping_nms);
    ns.joint_stiffness_nm = n.GetDouble("joint_stiffness_nm", ns.joint_stiffness_nm);
    ns.joint_damping_nms = n.GetDouble("joint_damping_nms", ns.joint_damping_nms);
  }
}

// The nominal vehicle model (vehicle_model) for the vehicle disturbance observer and the
// null-space weight, and the water.
void LoadVehicleModel(const Node& root, const Node& vm, ControllerConfig* cfg) {
  const double m = vm["mass_kg"].AsPositive("[kg]");
  const auto A = vm["added_mass"].AsDoubles(6);
  cfg->vehicle_mass_diag = Eigen::Vector3d(m + A[0], m + A[1], m + A[2]);
  const Eigen::Vector3d I = vm["inertia_kg_m2"].AsVector3();
  cfg->vehicle_inertia_diag = I + Eigen::Vector3d(A[3], A[4], A[5]);
  cfg->vehicle_mass_kg = m + (vm.Has("ballast_kg") ? vm["ballast_kg"].AsNonNegative("[kg]") : 0.0);
  cfg->vehicle_volume_m3 = vm["volume_m3"].AsNonNegative("[m^3]");
  cfg->vehicle_cob_m = vm["cob_m"].AsVector3();
  cfg->vehicle_linear_damping = config::AsNonNegative6(vm["linear_damping"]);
  cfg->vehicle_quadratic_damping = config::AsNonNegative6(vm["quadratic_damping"]);
  cfg->water_density = root["nominal.water.density_kg_m3"].AsPositive("[kg/m^3]");
  cfg->gravity = root["nominal.water.gravity_m_s2"].AsPositive("[m/s^2]");
}

// A vehicle's payload capability [N] (the default load-share rule, docs/CONTROL.md): the
// net weight in water it can hold up, from its nominal model - the upward force of its
// thrusters (each thruster's vertical component at its limit in the upward sense; body z is
// down) plus its own net buoyancy.
double PayloadCapability(const Node& root, const Node& vm) {
  double up = 0.0;
  for (const auto& t : config::LoadThrusters(vm["thrusters"])) {
    const double dz = t.direction_B.z();
    up += dz > 0.0 ? dz * t.max_reverse_N : -dz * t.max_forward_N;
  }
  const double mass = vm["mass_kg"].AsPositive("[kg]") +
                      (vm.Has("ballast_kg") ? vm["ballast_kg"].AsNonNegative("[kg]") : 0.0);
  const double g = root["nominal.water.gravity_m_s2"].AsPositive("[m/s^2]");
  const double rho = root["nominal.water.density_kg_m3"].AsPositive("[kg/m^3]");
  return up + (rho * vm["volume_m3"].AsNonNegative("[m^3]") - mass) * g;
}

// c_i by the payload capabilities of the team's nominal models: C_i / sum_j C_j (exactly
// 1/(N+1) when every vehicle has the same capability).
double DefaultLoadShare(const Node& root, size_t index, size_t team_size) {
  std::vector<double> cap(team_size);
  for (size_t j = 0; j < team_size; ++j) {
    const Node vm = config::NominalVehicleModel(root, j);
    cap[j] = PayloadCapability(root, vm);
    if (!(cap[j] > 0.0)) {
      vm.Fail("a vehicle that can hold up some weight (its thrusters' upward force plus its "
              "net buoyancy is " + detail::Num(cap[j]) + " N); give controller.load_share");
    }
  }
  bool equal = true;
  double sum = 0.0;
  for (double c : cap) {
    equal = equal && c == cap[0];
    sum += c;
  }
  return equal ? 1.0 / static_cast<double>(team_size) : cap[index] / sum;
}

// The object (or, without one, the end effector as the controlled "object"): its nominal
// model, start pose and the grasp X_EO of this vehicle (`me`).
void LoadObject(const Node& root, const Node& me, ControllerConfig* cfg) {
  cfg->has_object = root.Has("object");
  Eigen::Isometry3d X_WO0 = Eigen::Isometry3d::Identity();
  Eigen::Vector3d grasp_O = Eigen::Vector3d::Zero();
  if (cfg->has_object) {
    // The belief (nominal.object): size and dynamic parameters; the scenario's geometry
    // (object: its start pose): where the team finds it.
    const Node o = root["object"];
    const Node no = root["nominal.object"];
    ObjectNominalModel& on = cfg->object;
    cfg->object_size_m = no["size_m"].AsVector3();
    on.mass_kg = no["mass_kg"].AsPositive("[kg]");
    const double volume = no["volume_m3"].AsNonNegative("[m^3]");
    const double rho = root["nominal.water.density_kg_m3"].AsPositive("[kg/m^3]");
    const double g = root["nominal.water.gravity_m_s2"].AsPositive("[m/s^2]");
    on.net_weight_N = on.mass_kg * g - rho * g * volume;
    const Eigen::Vector3d& s = cfg->object_size_m;
    on.inertia_O_kg_m2 = on.mass_kg / 12.0 *
                       Eigen::Vector3d(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(),
                                       s.x() * s.x() + s.y() * s.y());
    on.added_mass_O = config::AsNonNegative6(no["added_mass"]);
    on.linear_damping_O = config::AsNonNegative6(no["linear_damping"]);
    on.quadratic_damping_O = config::AsNonNegative6(no["quadratic_damping"]);
    X_WO0.translation() = o["initial_position_m"].AsVector3();
    X_WO0.linear() = math::RotationFromRpy(
        o.Has("initial_rpy_rad") ? o["initial_rpy_rad"].AsVector3() : Eigen::Vector3d::Zero());
    grasp_O = me["grasp_point_m"].AsVector3();
    const double heading = me.Has("heading_rad") ? me["heading_rad"].AsDouble()
                                                 : math::DefaultGraspHeading(X_WO0, grasp_O);
    const auto place = math::PlaceOnGrasp(cfg->arm.kinematics, cfg->nominal_joints, X_WO0, grasp_O, heading);
    cfg->X_EO = place.X_WE.inverse() * X_WO0;
    cfg->X_WO0 = X_WO0;
  }
  if (!cfg->has_object) {
    // No object: the controlled "object" is the end effector itself, starting where the
    // vehicle starts (vehicles[i].position_m, heading_rad, the nominal joints).
    const int m = cfg->arm.num_joints();
    math::UvmsVector q = math::UvmsVector::Zero(6 + m);
    q.head<3>() = me["position_m"].AsVector3();
    q(5) = me.GetDouble("heading_rad", 0.0);
    q.tail(m) = cfg->nominal_joints;
    cfg->X_WO0 = math::ForwardKinematics(cfg->arm.kinematics, q);
    cfg->X_EO = Eigen::Isometry3d::Identity();
  }
}

// The leader's mission (`m`, its vehicles[i].mission): goal, sphere world, trajectory limits;
// cfg supplies the object, the arm and the followers' roll-pitch hold.
LeaderMission LoadMission(const Node& m, const Node& vm, const ControllerConfig& cfg) {
  m.CheckKeys({"goal_position_m", "goal_rpy_rad", "workspace", "obstacles", "team_radius_m",
               "k", "k_nf", "max_speed_m_s", "max_angular_rate_rad_s", "ramp_time_s",
               "wait_distance_m"});
  LeaderMission mission;
  if (m.Has("wait_distance_m")) mission.wait_distance_m = m["wait_distance_m"].AsNonNegative("[m]");
  auto& nav = mission.navigation;
  nav.p_W_goal = m["goal_position_m"].AsVector3();
  mission.trajectory.rpy_goal =
      m.Has("goal_rpy_rad") ? m["goal_rpy_rad"].AsVector3() : Eigen::Vector3d::Zero();
  if (cfg.hold_roll_pitch && cfg.has_object) {
    // The followers hold the object's start roll and pitch (departure 7): a goal that
    // changes them would be fought by every follower.
    const Eigen::Vector3d rpy0 = math::RpyFromRotation(cfg.X_WO0.linear());
    const Eigen::Vector3d& g = mission.trajectory.rpy_goal;
    if (std::abs(math::WrapAngle(g.x() - rpy0.x())) > 1e-3 ||
        std::abs(math::WrapAngle(g.y() - rpy0.y())) > 1e-3) {
      m["goal_rpy_rad"].Fail("the object's start roll and pitch (" + detail::Num(rpy0.x()) + ", " +
                             detail::Num(rpy0.y()) + " rad), because controller.estimator.hold_roll_pitch "
                             "is true: the followers hold them. Set it to false for a mission "
                             "that rolls or pitches the object");
    }
  }
  const Node ws = m["workspace"];
  ws.CheckKeys({"center_m", "radius_m"});
  nav.p_W_workspace_center = ws["center_m"].AsVector3();
  nav.workspace_radius = ws["radius_m"].AsPositive("[m]");
  if (m.Has("obstacles")) {
    const Node ob = m["obstacles"];
    if (!ob.IsSequence()) ob.Fail("a list of {center_m, radius_m}");
    for (size_t i = 0; i < ob.size(); ++i) {
      ob[i].CheckKeys({"center_m", "radius_m"});
      SphereObstacle s;
      s.p_W_center = ob[i]["center_m"].AsVector3();
      s.radius = ob[i]["radius_m"].AsPositive("[m]");
      nav.obstacles.push_back(s);
    }
  }
  if (m.Has("team_radius_m")) {
    nav.team_radius = m["team_radius_m"].AsPositive("[m]");
  } else {
    // R = r_o + r_bar (paper Sec. II.C): the object's covering ball plus a ball around the
    // end effector that covers a UVMS in every configuration (end effector to CoG plus the
    // hull's half diagonal, for the nominal arm pose).
    const int nj = cfg.arm.num_joints();
    math::UvmsVector q = math::UvmsVector::Zero(6 + nj);
    q.tail(nj) = cfg.nominal_joints;
    const double ee_to_cog = math::ForwardKinematics(cfg.arm.kinematics, q).translation().norm();
    const double hull = 0.5 * vm["hull_size_m"].AsVector3().norm();
    const double r_o = cfg.has_object ? 0.5 * cfg.object_size_m.norm() : 0.0;
    nav.team_radius = r_o + ee_to_cog + hull;
  }
  if (m.Has("k")) nav.k = m["k"].AsDouble();
  if (m.Has("k_nf")) nav.k_nf = m["k_nf"].AsPositive("[1/s]");
  if (m.Has("max_speed_m_s")) nav.v_max = m["max_speed_m_s"].AsPositive("[m/s]");
  mission.trajectory.ramp_time = m.Has("ramp_time_s") ? m["ramp_time_s"].AsNonNegative("[s]") : 10.0;
  if (m.Has("max_angular_rate_rad_s")) {
    mission.trajectory.max_angular_rate = m["max_angular_rate_rad_s"].AsPositive("[rad/s]");
  }
  try {
    NavigationFunction check(nav);
  } catch (const std::invalid_argument& e) {
    m.Fail(std::string("a valid sphere world (") + e.what() + ")");
  }
  return mission;
}

}  // namespace

std::vector<std::string> VehicleNames(const Node& root) {
  const Node vs = root["vehicles"];
  if (!vs.IsSequence() || vs.size() == 0) vs.Fail("a list of vehicles");
  std::vector<std::string> names;
  for (size_t i = 0; i < vs.size(); ++i) {
    names.push_back(vs[i].GetString("name", "UVMS" + std::to_string(i)));
  }
  return names;
}

ControllerConfig LoadControllerConfig(const Node& scenario, const std::string& vehicle) {
  // Truth and belief: from here on only the belief sections (nominal.*) and the scenario's
  // geometry and mission are read (config::WithNominalDefaults; test/config truth_belief).
  const Node root = config::WithNominalDefaults(scenario);
  ControllerConfig cfg;
  cfg.source_file = root.file();
  cfg.vehicle = vehicle;
  cfg.control_period_s = root["sim.control_period_s"].AsInRange(1e-3, 1.0, "[s]");  // as the plant
  if (root.Has("sim.lockstep.tick_timeout_s")) {
    cfg.tick_timeout_s = root["sim.lockstep.tick_timeout_s"].AsPositive("[s]");
  }

  // Find our own entry; read nothing of the others but their count (c_i = 1/(N+1)).
  const Node vs = root["vehicles"];
  if (!vs.IsSequence() || vs.size() == 0) vs.Fail("a list of vehicles");
  int index = -1;
  const std::vector<std::string> names = VehicleNames(root);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == vehicle) index = static_cast<int>(i);
  }
  if (index < 0) {
    vs.Fail("a vehicle named '" + vehicle + "' (the --vehicle argument)");
  }
  const Node me = vs[index];
  cfg.team_size = static_cast<int>(vs.size());
  cfg.leader = me.GetString("role", index == 0 ? "leader" : "follower") == "leader";
  if (!cfg.leader && me.Has("mission")) {
    me["mission"].Fail(
        "no mission for a follower: followers know neither the goal nor the obstacles (paper "
        "Sec. II); remove this key or make the vehicle the leader");
  }
  if (cfg.leader && !me.Has("mission")) {
    me.Fail("a 'mission' with the goal and the obstacles for the leader");
  }

  cfg.arm = config::LoadArmModel(root["nominal.arm_model"]);
  cfg.nominal_joints = me.Has("joints_rad")
                           ? config::AsJointVector(me["joints_rad"], cfg.arm.num_joints())
                           : cfg.arm.nominal_joints_rad;
  const Node vm = config::NominalVehicleModel(root, static_cast<size_t>(index));
  cfg.thrusters = config::LoadThrusters(vm["thrusters"]);
  LoadVehicleModel(root, vm, &cfg);

  LoadObject(root, me, &cfg);
  // eq. C_I: by payload capability (equal shares for a team of one model)
  cfg.load_share = DefaultLoadShare(root, static_cast<size_t>(index), vs.size());
  cfg.estimator.reacquire = true;        // departure (docs/CONTROL.md)

  if (root.Has("controller")) LoadGains(root["controller"], &cfg);
  if (me.Has("controller")) LoadGains(me["controller"], &cfg);
  cfg.vehicle_index = index;
  cfg.comms = root.Has("comms") && root["comms"].GetBool("enabled", true);
  if (cfg.explicit_comms && !cfg.comms) {
    (me.Has("controller.communication") ? me["controller.communication"]
                                        : root["controller.communication"])
        .Fail("a `comms:` section (an acoustic channel, e.g. include ../params/modem_*.yaml) "
              "for explicit communication, or 'lean'");
  }
  if (!cfg.leader && !cfg.follower_drag_compensation) {
    // Departure 7: the follower's drag stays passive (theta's d and q held at 0).
    for (int j = 4; j < kNumTheta; ++j) {
      cfg.impedance.theta0(j) = cfg.impedance.theta_min(j) = cfg.impedance.theta_max(j) = 0.0;
    }
  }
  if (root.Has("controller.load_share") || me.Has("controller.load_share")) {
    const Node ls = me.Has("controller.load_share") ? me["controller.load_share"]
                                                    : root["controller.load_share"];
    cfg.load_share = ls.AsInRange(1e-6, 1.0, "(c_i in (0, 1], paper eq. C_I)");
  }
  try {
    ImpedanceController check(cfg.impedance);
    PrescribedPerformanceEstimator check_ppe(cfg.estimator);
  } catch (const std::invalid_argument& e) {
    (root.Has("controller") ? root["controller"] : root).Fail(std::string("valid gains (") + e.what() + ")");
  }

  if (cfg.leader) cfg.mission = LoadMission(me["mission"], vm, cfg);
  return cfg;
}

}  // namespace uvms::ctrl
