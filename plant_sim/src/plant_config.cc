#include "uvms/plant/plant_config.h"

#include <cmath>
#include <set>

#include "uvms/common/rotation.h"
#include "uvms/config/sensor_config.h"
#include "uvms/plant/truth_perturbation.h"

namespace uvms::plant {
namespace {

using config::ConfigError;
using config::Node;

Vector6 AsVector6(const Node& n) {
  const auto v = n.AsDoubles(6);
  Vector6 out;
  for (int i = 0; i < 6; ++i) {
    if (!(v[i] >= 0.0) || !std::isfinite(v[i])) n[i].Fail("a finite number >= 0");
    out(i) = v[i];
  }
  return out;
}


double RequirePositive(const Node& parent, const std::string& key, const std::string& unit) {
  return parent[key].AsPositive(unit);
}

// ---- the sections of a scenario, one function each; LoadPlantConfig calls them in the order
// the keys were always checked, so that the first error reported stays the same.

void LoadLockstepSection(const Node& l, SimSpec* cfg) {
  l.CheckKeys({"retransmit_timeout_s", "lost_limit_s", "hello_timeout_s", "on_lost", "rejoin",
               "tick_timeout_s"});
  cfg->retransmit_timeout_s = l.Has("retransmit_timeout_s")
                                   ? l["retransmit_timeout_s"].AsPositive("[s]")
                                   : cfg->retransmit_timeout_s;
  cfg->lost_limit_s = l.Has("lost_limit_s") ? l["lost_limit_s"].AsPositive("[s]")
                                              : cfg->lost_limit_s;
  cfg->hello_timeout_s = l.Has("hello_timeout_s") ? l["hello_timeout_s"].AsPositive("[s]")
                                                    : cfg->hello_timeout_s;
  cfg->on_lost = l.GetString("on_lost", "abort");
  if (cfg->on_lost != "abort" && cfg->on_lost != "failsafe") {
    l["on_lost"].Fail("'abort' or 'failsafe'");
  }
  cfg->rejoin = l.Has("rejoin") ? l["rejoin"].AsBool() : cfg->rejoin;
  // Read by the controllers (LoadControllerConfig); checked here too so that --check sees it.
  cfg->tick_timeout_s = l.Has("tick_timeout_s") ? l["tick_timeout_s"].AsPositive("[s]")
                                                  : cfg->tick_timeout_s;
}

void LoadRealtimeSection(const Node& r, SimSpec* cfg) {
  r.CheckKeys({"stale_command_limit_s", "command_wait_s"});
  cfg->stale_command_limit_s = r["stale_command_limit_s"].AsPositive("[s]");
  if (r.Has("command_wait_s")) cfg->command_wait_s = r["command_wait_s"].AsNonNegative("[s]");
}

void LoadSimSection(const Node& sim, SimSpec* cfg) {
  sim.CheckKeys({"physics_step_s", "control_period_s", "duration_s", "truth_rate_hz",
                 "solver_iterations", "grasp_solver", "joint_damper", "lockstep", "realtime"});
  cfg->physics_step_s = sim["physics_step_s"].AsInRange(1e-5, 0.01, "[s]");
  cfg->control_period_s = sim["control_period_s"].AsInRange(1e-3, 1.0, "[s]");
  const double ratio = cfg->control_period_s / cfg->physics_step_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-6) {
    sim["control_period_s"].Fail("an integer multiple of sim.physics_step_s");
  }
  cfg->duration_s = sim["duration_s"].AsPositive("[s]");
  cfg->truth_rate_hz = sim.Has("truth_rate_hz") ? sim["truth_rate_hz"].AsPositive("[Hz]") : 30.0;
  if (cfg->truth_rate_hz > 1.0 / cfg->physics_step_s) {
    sim["truth_rate_hz"].Fail("at most 1 / sim.physics_step_s");
  }
  cfg->solver_iterations =
      sim.Has("solver_iterations") ? static_cast<int>(sim["solver_iterations"].AsInt()) : 50;
  if (cfg->solver_iterations < 1 || cfg->solver_iterations > 1000) {
    sim["solver_iterations"].Fail("an integer in [1, 1000]");
  }
  cfg->grasp_solver = sim.GetString("grasp_solver", "direct");
  if (cfg->grasp_solver != "direct" && cfg->grasp_solver != "bullet") {
    sim["grasp_solver"].Fail("'direct' (exact grasp solve) or 'bullet' (btMultiBodyFixedConstraint)");
  }
  cfg->joint_damper = sim.GetString("joint_damper", "explicit");
  if (cfg->joint_damper != "explicit" && cfg->joint_damper != "exponential") {
    sim["joint_damper"].Fail("'explicit' (c qdot, stable while h g c < 2) or 'exponential' (exact for the "
                             "joint's damper alone, stable at any step)");
  }
  if (sim.Has("lockstep")) LoadLockstepSection(sim["lockstep"], cfg);
  if (sim.Has("realtime")) LoadRealtimeSection(sim["realtime"], cfg);
}

void LoadWaterSection(const Node& water_node, HydroEnvironment* water) {
  water_node.CheckKeys({"density_kg_m3", "gravity_m_s2", "sound_speed_m_s"});
  water->rho_water = water_node["density_kg_m3"].AsPositive("[kg/m^3]");
  water->g = water_node["gravity_m_s2"].AsPositive("[m/s^2]");
}

// `seed` and `duration_s` seed and size the Gauss-Markov current.
void LoadCurrentSection(const Node& cur, uint64_t seed, double duration_s, PlantConfig* c) {
  c->current_model = cur["model"].AsString();
  if (c->current_model == "sinusoidal") {
    cur.CheckKeys({"model", "amplitude_m_s", "half_period_s", "phase_rad"});
    if (cur.Has("amplitude_m_s")) c->current.sinusoidal.amplitude_W = cur["amplitude_m_s"].AsVector3();
    if (cur.Has("half_period_s")) {
      c->current.sinusoidal.half_period_s = cur["half_period_s"].AsVector3();
      for (int i = 0; i < 3; ++i) {
        if (!(c->current.sinusoidal.half_period_s(i) > 0)) {
          cur["half_period_s"][i].Fail("a number > 0 [s]");
        }
      }
    }
    if (cur.Has("phase_rad")) c->current.sinusoidal.phase_rad = cur["phase_rad"].AsVector3();
  } else if (c->current_model == "constant") {
    cur.CheckKeys({"model", "velocity_m_s"});
    c->current.constant_v_W = cur["velocity_m_s"].AsVector3();
  } else if (c->current_model == "gauss_markov") {
    cur.CheckKeys({"model", "mean_m_s", "mu_per_s", "sigma", "min_m_s", "max_m_s", "dt_s"});
    auto& g = c->current.gauss_markov;
    if (cur.Has("mean_m_s")) g.mean_W = cur["mean_m_s"].AsVector3();
    if (cur.Has("mu_per_s")) g.mu_per_s = cur["mu_per_s"].AsVector3();
    if (cur.Has("sigma")) g.sigma = cur["sigma"].AsVector3();
    if (cur.Has("min_m_s")) g.v_min_W = cur["min_m_s"].AsVector3();
    if (cur.Has("max_m_s")) g.v_max_W = cur["max_m_s"].AsVector3();
    if (cur.Has("dt_s")) g.dt_s = cur["dt_s"].AsPositive("[s]");
    g.seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    g.history_s = duration_s + 10.0;
  } else {
    cur["model"].Fail("one of: sinusoidal, constant, gauss_markov");
  }
  try {
    MakeCurrentModel(c->current_model, c->current);
  } catch (const std::exception& e) {
    cur.Fail(std::string("valid current parameters (") + e.what() + ")");
  }
}

void LoadWorldSection(const Node& world, PlantConfig* c) {
  world.CheckKeys({"resolution_m", "bounds_min_m", "bounds_max_m", "seabed_depth_m",
                   "seabed_thickness_m", "spheres", "boxes", "octomap_file", "max_distance_m"});
  c->world.resolution_m = world["resolution_m"].AsInRange(0.01, 2.0, "[m]");
  c->world.min_W = world["bounds_min_m"].AsVector3();
  c->world.max_W = world["bounds_max_m"].AsVector3();
  for (int i = 0; i < 3; ++i) {
    if (!(c->world.min_W(i) < c->world.max_W(i))) {
      world["bounds_max_m"][i].Fail("a number above bounds_min_m[" + std::to_string(i) + "]");
    }
  }
  if (world.Has("seabed_depth_m")) c->world.seabed_depth_m = world["seabed_depth_m"].AsDouble();
  if (world.Has("seabed_thickness_m")) {
    c->world.seabed_thickness_m = world["seabed_thickness_m"].AsPositive("[m]");
  }
  if (world.Has("max_distance_m")) c->world.max_distance_m = world["max_distance_m"].AsPositive("[m]");
  if (world.Has("spheres")) {
    const Node s = world["spheres"];
    if (!s.IsSequence()) s.Fail("a list of {center_m: [x, y, z], radius_m: r}");
    for (size_t i = 0; i < s.size(); ++i) {
      s[i].CheckKeys({"center_m", "radius_m"});
      Sphere sp;
      sp.center_W = s[i]["center_m"].AsVector3();
      sp.radius_m = s[i]["radius_m"].AsPositive("[m]");
      c->world.spheres.push_back(sp);
    }
  }
  if (world.Has("boxes")) {
    const Node b = world["boxes"];
    if (!b.IsSequence()) b.Fail("a list of {center_m, size_m, yaw_rad}");
    for (size_t i = 0; i < b.size(); ++i) {
      b[i].CheckKeys({"center_m", "size_m", "yaw_rad"});
      Box bx;
      bx.center_W = b[i]["center_m"].AsVector3();
      bx.size_m = b[i]["size_m"].AsVector3();
      for (int k = 0; k < 3; ++k) {
        if (!(bx.size_m(k) > 0)) b[i]["size_m"][k].Fail("a number > 0 [m]");
      }
      bx.yaw_rad = b[i].GetDouble("yaw_rad", 0.0);
      c->world.boxes.push_back(bx);
    }
  }
  if (world.Has("octomap_file")) {
    const std::string f = world["octomap_file"].AsString();
    // Relative to the scenario file.
    const std::string dir = world["octomap_file"].file();
    const auto slash = dir.find_last_of('/');
    c->world_bt_file = (f.empty() || f[0] == '/' || slash == std::string::npos)
                          ? f
                          : dir.substr(0, slash + 1) + f;
  } else {
    try {
      ValidateWorldSpec(c->world);
    } catch (const std::invalid_argument& e) {
      world.Fail(std::string("a valid world (") + e.what() + ")");
    }
  }
}

void LoadObjectSection(const Node& o, ObjectModel* obj) {
  o.CheckKeys({"size_m", "mass_kg", "volume_m3", "added_mass", "linear_damping",
               "quadratic_damping", "initial_position_m", "initial_rpy_rad", "cob_m"});
  obj->present = true;
  obj->size_m = o["size_m"].AsVector3();
  for (int i = 0; i < 3; ++i) {
    if (!(obj->size_m(i) > 0)) o["size_m"][i].Fail("a number > 0 [m]");
  }
  auto& h = obj->hydro;
  h.mass = o["mass_kg"].AsPositive("[kg]");
  h.volume = o["volume_m3"].AsNonNegative("[m^3]");
  const Eigen::Vector3d& s = obj->size_m;
  h.inertia_diag_G = h.mass / 12.0 *
                     Eigen::Vector3d(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(),
                                     s.x() * s.x() + s.y() * s.y());
  h.r_BB_B = o.Has("cob_m") ? o["cob_m"].AsVector3() : Eigen::Vector3d::Zero();
  h.added_mass_diag = AsVector6(o["added_mass"]);
  h.linear_damping = AsVector6(o["linear_damping"]);
  h.quadratic_damping = AsVector6(o["quadratic_damping"]);
  obj->X_WO0 = Eigen::Isometry3d::Identity();
  obj->X_WO0.translation() = o["initial_position_m"].AsVector3();
  const Eigen::Vector3d rpy =
      o.Has("initial_rpy_rad") ? o["initial_rpy_rad"].AsVector3() : Eigen::Vector3d::Zero();
  if (std::cos(rpy.y()) < 0.1) o["initial_rpy_rad"][1].Fail("a pitch within +-84 deg");
  obj->X_WO0.linear() = math::RotationFromRpy(rpy);
}

// Vehicle i of the list, `v`; `c` holds the arm and the object (loaded before), `names` the
// names of the vehicles before it.
VehicleSpec LoadVehicleSpec(const Node& v, size_t i, const Node& root, const PlantConfig& c,
                            std::set<std::string>* names) {
  VehicleSpec spec;
  spec.name = v.GetString("name", "UVMS" + std::to_string(i));
  bool valid = !spec.name.empty() && std::isalpha(static_cast<unsigned char>(spec.name[0]));
  for (char ch : spec.name) valid = valid && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
  if (!valid) v["name"].Fail("a name of letters, digits and '_' starting with a letter");
  if (!names->insert(spec.name).second) v["name"].Fail("a name used by no other vehicle");
  spec.role = v.GetString("role", i == 0 ? "leader" : "follower");
  if (spec.role != "leader" && spec.role != "follower") v["role"].Fail("'leader' or 'follower'");
  spec.joints_rad = v.Has("joints_rad") ? config::AsJointVector(v["joints_rad"], c.arm.num_joints())
                                        : c.arm.nominal_joints_rad;
  for (int j = 0; j < c.arm.num_joints(); ++j) {
    if (spec.joints_rad(j) < c.arm.joint_lower_rad(j) ||
        spec.joints_rad(j) > c.arm.joint_upper_rad(j)) {
      (v.Has("joints_rad") ? v["joints_rad"][j] : root["arm_model.nominal_joints_rad"][j])
          .Fail("an angle within the joint limits [" + std::to_string(c.arm.joint_lower_rad(j)) +
                ", " + std::to_string(c.arm.joint_upper_rad(j)) + "] rad");
    }
  }
  if (c.object.present) {
    spec.grasp_point_O = v["grasp_point_m"].AsVector3();
    // The gripper holds the object at its surface: a point inside the box or away from it
    // cannot be grasped.
    const Eigen::Vector3d half = 0.5 * c.object.size_m;
    const Eigen::Vector3d p = spec.grasp_point_O.cwiseAbs();
    const Eigen::Vector3d outside = (p - half).cwiseMax(0.0);
    const double inside_depth = (half - p).minCoeff();
    const double surface_distance = outside.norm() > 0 ? outside.norm() : inside_depth;
    if (surface_distance > 0.05) {
      v["grasp_point_m"].Fail("a point on the object's surface (within 0.05 m of the " +
                              std::to_string(c.object.size_m.x()) + " x " +
                              std::to_string(c.object.size_m.y()) + " x " +
                              std::to_string(c.object.size_m.z()) +
                              " m box); this point is unreachable for a gripper");
    }
    spec.heading_rad = v.Has("heading_rad") ? v["heading_rad"].AsDouble()
                                            : std::nan("");  // default: face the centre
    v.CheckKeys({"name", "role", "grasp_point_m", "heading_rad", "joints_rad",
                 "mission", "controller", "vehicle_model", "nominal"});
  } else {
    spec.position_W = v["position_m"].AsVector3();
    spec.heading_rad = v.GetDouble("heading_rad", 0.0);
    if (v.Has("velocity_m_s")) spec.velocity_B = v["velocity_m_s"].AsVector3();
    if (v.Has("angular_velocity_rad_s")) spec.angular_velocity_B = v["angular_velocity_rad_s"].AsVector3();
    v.CheckKeys({"name", "role", "position_m", "heading_rad", "joints_rad", "velocity_m_s",
                 "angular_velocity_rad_s", "mission", "controller", "vehicle_model", "nominal"});
  }
  // The vehicle's own truth model (a mixed team), else the scenario's vehicle_model. Its
  // `nominal` (what its controller believes) is not the plant's to read.
  if (v.Has("vehicle_model")) spec.model = LoadVehicleModel(v["vehicle_model"], c.water);
  return spec;
}

void LoadVehiclesSection(const Node& vs, const Node& root, PlantConfig* c) {
  if (!vs.IsSequence() || vs.size() < 1 || vs.size() > 64) vs.Fail("a list of 1 to 64 vehicles");
  std::set<std::string> names;
  int leaders = 0;
  for (size_t i = 0; i < vs.size(); ++i) {
    c->vehicles.push_back(LoadVehicleSpec(vs[i], i, root, *c, &names));
    leaders += c->vehicles.back().role == "leader" ? 1 : 0;
  }
  if (leaders != 1) vs.Fail("exactly one vehicle with role 'leader' (found " + std::to_string(leaders) + ")");
  if (!c->object.present && vs.size() != 1) {
    vs.Fail("one vehicle when the scenario has no object (a team needs an 'object')");
  }
}

// Sensor rates and noise; `control_period_s` is the tick the rates must divide.
// The speed of sound of `water:` (optional, 1500 m/s; only the USBL's travel time uses it).
double SoundSpeed(const Node& water) {
  return water.Has("sound_speed_m_s") ? water["sound_speed_m_s"].AsPositive("[m/s]") : 1500.0;
}

void LoadSensorsSection(const Node& s, double control_period_s, double sound_speed_m_s,
                        SensorSpec* sensors) {
  s.CheckKeys({"nav", "ft", "joints", "altimeter", "imu", "dvl", "depth", "ahrs", "usbl"});
  auto& o = *sensors;
  // The raw sensors of onboard navigation (every key optional; docs/NAVIGATION.md).
  o.raw = config::LoadSensorSuite(s, sound_speed_m_s);
  if (s.Has("nav")) {
    const Node n = s["nav"];
    n.CheckKeys({"source", "rate_hz", "position_noise_m", "rpy_noise_rad", "velocity_noise_m_s",
                 "angular_velocity_noise_rad_s", "filter"});
    if (n.Has("source")) {
      o.nav_source = n["source"].AsString();
      if (o.nav_source != "plant" && o.nav_source != "onboard") {
        n["source"].Fail("'plant' (the plant publishes <V>_NAV) or 'onboard' (raw sensors "
                         "and one uvms_nav per vehicle)");
      }
    }
    o.nav_rate_hz = n.Has("rate_hz") ? n["rate_hz"].AsPositive("[Hz]") : o.nav_rate_hz;
    o.nav_position_noise_m = n.GetDouble("position_noise_m", 0.0);
    o.nav_rpy_noise_rad = n.GetDouble("rpy_noise_rad", 0.0);
    o.nav_velocity_noise_m_s = n.GetDouble("velocity_noise_m_s", 0.0);
    o.nav_angular_velocity_noise_rad_s = n.GetDouble("angular_velocity_noise_rad_s", 0.0);
  }
  if (s.Has("ft")) {
    const Node n = s["ft"];
    n.CheckKeys({"rate_hz", "force_noise_n", "torque_noise_nm", "force_bias_std_n",
                 "torque_bias_std_nm", "force_bias_walk_n_per_sqrt_s",
                 "torque_bias_walk_nm_per_sqrt_s"});
    o.ft_force_bias_walk = n.GetDouble("force_bias_walk_n_per_sqrt_s", 0.0);
    o.ft_torque_bias_walk = n.GetDouble("torque_bias_walk_nm_per_sqrt_s", 0.0);
    o.ft_rate_hz = n.Has("rate_hz") ? n["rate_hz"].AsPositive("[Hz]") : o.ft_rate_hz;
    o.ft_force_noise_n = n.GetDouble("force_noise_n", 0.0);
    o.ft_torque_noise_nm = n.GetDouble("torque_noise_nm", 0.0);
    o.ft_force_bias_std_n = n.GetDouble("force_bias_std_n", 0.0);
    o.ft_torque_bias_std_nm = n.GetDouble("torque_bias_std_nm", 0.0);
  }
  if (s.Has("joints")) {
    const Node n = s["joints"];
    n.CheckKeys({"rate_hz", "position_noise_rad", "velocity_noise_rad_s"});
    o.joints_rate_hz = n.Has("rate_hz") ? n["rate_hz"].AsPositive("[Hz]") : o.joints_rate_hz;
    o.joints_position_noise_rad = n.GetDouble("position_noise_rad", 0.0);
    o.joints_velocity_noise_rad_s = n.GetDouble("velocity_noise_rad_s", 0.0);
  }
  if (s.Has("altimeter")) {
    const Node n = s["altimeter"];
    n.CheckKeys({"max_range_m", "noise_m"});
    o.altimeter_max_range_m = n.Has("max_range_m") ? n["max_range_m"].AsPositive("[m]") : o.altimeter_max_range_m;
    o.altimeter_noise_m = n.GetDouble("noise_m", 0.0);
  }
  for (double* rate : {&o.nav_rate_hz, &o.ft_rate_hz, &o.joints_rate_hz}) {
    const double per_tick = (1.0 / *rate) / control_period_s;
    if (per_tick < 1.0 - 1e-9 || std::abs(per_tick - std::round(per_tick)) > 1e-6) {
      s.Fail("sensor rates that divide the control rate 1/sim.control_period_s (a sensor "
             "publishes on tick boundaries)");
    }
  }
  for (double noise : {o.nav_position_noise_m, o.nav_rpy_noise_rad, o.nav_velocity_noise_m_s,
                       o.nav_angular_velocity_noise_rad_s, o.ft_force_noise_n,
                       o.ft_torque_noise_nm, o.ft_force_bias_std_n, o.ft_torque_bias_std_nm,
                       o.joints_position_noise_rad, o.joints_velocity_noise_rad_s,
                       o.altimeter_noise_m, o.ft_force_bias_walk, o.ft_torque_bias_walk}) {
    if (!(noise >= 0.0) || !std::isfinite(noise)) s.Fail("noise standard deviations >= 0");
  }
}

}  // namespace

VehicleModel LoadVehicleModel(const Node& n, const HydroEnvironment& /*water*/) {
  n.CheckKeys({"mass_kg", "volume_m3", "inertia_kg_m2", "cog_m", "cob_m", "added_mass",
               "linear_damping", "quadratic_damping", "hull_size_m", "ballast_kg", "thrusters"});
  VehicleModel m;
  const double ballast = n.Has("ballast_kg") ? n["ballast_kg"].AsNonNegative("[kg]") : 0.0;
  m.hydro.mass = RequirePositive(n, "mass_kg", "[kg]") + ballast;
  m.hydro.volume = n["volume_m3"].AsNonNegative("[m^3]");
  const Eigen::Vector3d inertia = n["inertia_kg_m2"].AsVector3();
  for (int i = 0; i < 3; ++i) {
    if (!(inertia(i) > 0.0)) n["inertia_kg_m2"][i].Fail("a number > 0 [kg m^2]");
  }
  m.hydro.inertia_diag_G = inertia;
  const Eigen::Vector3d cog = n.Has("cog_m") ? n["cog_m"].AsVector3() : Eigen::Vector3d::Zero();
  if (cog.norm() > 1e-12) {
    n["cog_m"].Fail("[0, 0, 0]: the body frame's origin is the centre of gravity; give cob_m "
                    "relative to it");
  }
  m.hydro.r_BB_B = n["cob_m"].AsVector3();
  m.hydro.added_mass_diag = AsVector6(n["added_mass"]);
  m.hydro.linear_damping = AsVector6(n["linear_damping"]);
  m.hydro.quadratic_damping = AsVector6(n["quadratic_damping"]);
  const Eigen::Vector3d hull = n["hull_size_m"].AsVector3();
  for (int i = 0; i < 3; ++i) {
    if (!(hull(i) > 0.0)) n["hull_size_m"][i].Fail("a number > 0 [m]");
  }
  m.hull_size_m = hull;
  for (const auto& spec : config::LoadThrusters(n["thrusters"])) {
    ThrusterConfig c;
    c.position_B = spec.position_B;
    c.direction_B = spec.direction_B;
    c.max_forward_N = spec.max_forward_N;
    c.max_reverse_N = spec.max_reverse_N;
    c.time_constant_s = spec.time_constant_s;
    m.thrusters.push_back(c);
  }
  return m;
}

PlantConfig LoadPlantConfig(const Node& root) {
  // Every top-level key of a scenario (after its includes are merged): a misspelt section
  // would otherwise be ignored silently and the run would use the defaults.
  // `nominal` is the controllers' belief (config::WithNominalDefaults): never read here.
  root.CheckKeys({"name", "seed", "sim", "water", "current", "world", "vehicle_model", "arm_model",
                  "object", "vehicles", "sensors", "controller", "comms", "nominal",
                  "truth_perturbation"});
  PlantConfig c;
  // Acoustic communication (docs/COMMS.md): the channel itself is uvms_acomms's; the plant only
  // needs to know that there is one (tick_t.modem_utime, SIM_MODEM_GEOMETRY).
  c.comms = root.Has("comms") && root["comms"].GetBool("enabled", true);
  c.source_file = root.file();
  c.name = root.GetString("name", "scenario");
  c.seed = static_cast<uint64_t>(root["seed"].AsInt());

  LoadSimSection(root["sim"], &c.sim);
  LoadWaterSection(root["water"], &c.water);
  if (root.Has("current")) LoadCurrentSection(root["current"], c.seed, c.sim.duration_s, &c);
  LoadWorldSection(root["world"], &c);
  c.vehicle = LoadVehicleModel(root["vehicle_model"], c.water);
  if (root["arm_model"].IsScalar() && root["arm_model"].AsString() == "none") {
    c.hull_only = true;  // validation: vehicles without arm links
    if (root.Has("object")) root["arm_model"].Fail("an arm model: a scenario with an object needs arms");
  } else {
    c.arm = LoadArmModel(root["arm_model"]);
  }

  if (root.Has("object")) LoadObjectSection(root["object"], &c.object);
  LoadVehiclesSection(root["vehicles"], root, &c);
  if (root.Has("truth_perturbation")) ApplyTruthPerturbation(root["truth_perturbation"], &c);
  const double sound_speed = SoundSpeed(root["water"]);
  c.sensors.raw.usbl.sound_speed_m_s = sound_speed;
  if (root.Has("sensors")) {
    LoadSensorsSection(root["sensors"], c.sim.control_period_s, sound_speed, &c.sensors);
  }
  return c;
}

}  // namespace uvms::plant
