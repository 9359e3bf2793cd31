// truth_perturbation: the plant's truth apart from the controllers' belief (truth_perturbation.h).
#include "uvms/plant/truth_perturbation.h"

#include <cmath>
#include <optional>
#include <sstream>

#include "uvms/common/random.h"

namespace uvms::plant {
namespace {

using config::Node;

// Stream ids of the draws (random.h MixSeed(seed, body, kStream...)); the object is body 1000.
constexpr uint64_t kStreamFactors = 41;
constexpr uint64_t kObjectBody = 1000;

// One group's factors: n components (1 for mass/volume, 3 inertia, 6 the vector groups).
class GroupDraw {
 public:
  GroupDraw(uint64_t seed, uint64_t body, bool uniform)
      : rng_(random::MixSeed(seed, body, kStreamFactors)), uniform_(uniform) {}

  // Factors for `group` (absent: ones; the draws are made anyway so that adding a group to a
  // scenario never changes another group's factors).
  Eigen::VectorXd Factors(const std::optional<Node>& groups, const std::string& group, int n) {
    Eigen::VectorXd f = Eigen::VectorXd::Ones(n);
    Eigen::VectorXd u(n);
    for (int i = 0; i < n; ++i) u(i) = rng_.Uniform();
    if (!groups || !groups->Has(group)) return f;
    const Node g = (*groups)[group];
    if (g.IsMap()) {
      g.CheckKeys({"scale"});
      const Node s = g["scale"];
      if (s.IsSequence() && n > 1) {
        const auto v = s.AsDoubles(n);
        for (int i = 0; i < n; ++i) {
          if (!(v[static_cast<size_t>(i)] > 0.0)) s[static_cast<size_t>(i)].Fail("a factor > 0");
          f(i) = v[static_cast<size_t>(i)];
        }
      } else {
        f.setConstant(s.AsPositive("(a factor, e.g. 1.3 = 30% more)"));
      }
      return f;
    }
    const double r = g.AsInRange(0.0, 0.9, "(a relative bound: 0.3 = +-30%; or {scale: F})");
    for (int i = 0; i < n; ++i) {
      f(i) = uniform_ ? 1.0 + r * (2.0 * u(i) - 1.0) : (u(i) < 0.5 ? 1.0 - r : 1.0 + r);
    }
    return f;
  }

 private:
  random::Gaussian rng_;
  bool uniform_;
};

// The factors of one body from truth_perturbation's `section` (vehicles or object; absent:
// all ones, drawn all the same so that the streams stay aligned).
TruthFactors DrawFactors(const Node& tp, const std::string& section, uint64_t seed, uint64_t body,
                         bool uniform) {
  TruthFactors f;
  GroupDraw d(seed, body, uniform);
  std::optional<Node> g;
  if (tp.Has(section)) {
    g = tp[section];
    g->CheckKeys({"mass", "volume", "inertia", "added_mass", "linear_damping", "quadratic_damping"});
  }
  f.mass = d.Factors(g, "mass", 1)(0);
  f.volume = d.Factors(g, "volume", 1)(0);
  f.inertia = d.Factors(g, "inertia", 3);
  f.added_mass = d.Factors(g, "added_mass", 6);
  f.linear_damping = d.Factors(g, "linear_damping", 6);
  f.quadratic_damping = d.Factors(g, "quadratic_damping", 6);
  return f;
}

// `mass` scales the body as a whole: its mass, its inertia and its displaced volume (the same
// mean density, so its trim - net buoyancy / weight - scales by the same factor); `volume`
// alone is an error of the trim (a ballast or a payload weight the controllers do not know).
void Scale(const TruthFactors& f, HydroParams* h) {
  h->mass *= f.mass;
  h->inertia_diag_G *= f.mass;
  h->volume *= f.mass * f.volume;
  h->inertia_diag_G = h->inertia_diag_G.cwiseProduct(f.inertia);
  h->added_mass_diag = h->added_mass_diag.cwiseProduct(f.added_mass);
  h->linear_damping = h->linear_damping.cwiseProduct(f.linear_damping);
  h->quadratic_damping = h->quadratic_damping.cwiseProduct(f.quadratic_damping);
}

int VehicleIndex(const PlantConfig& c, const Node& name) {
  const std::string n = name.AsString();
  for (size_t i = 0; i < c.vehicles.size(); ++i) {
    if (c.vehicles[i].name == n) return static_cast<int>(i);
  }
  name.Fail("the name of a vehicle of the scenario");
}

void LoadFault(const Node& f, PlantConfig* c) {
  f.CheckKeys({"vehicle", "thruster", "thrust_scale", "joint", "coulomb_friction_nm",
               "ft_bias_force_n", "ft_bias_torque_nm"});
  const int vi = VehicleIndex(*c, f["vehicle"]);
  VehicleSpec& v = c->vehicles[static_cast<size_t>(vi)];
  HardwareFault fault;
  const int kinds = (f.Has("thruster") ? 1 : 0) + (f.Has("joint") ? 1 : 0) +
                    (f.Has("ft_bias_force_n") || f.Has("ft_bias_torque_nm") ? 1 : 0);
  if (kinds != 1) {
    f.Fail("one fault per entry: 'thruster' with 'thrust_scale', 'joint' with "
           "'coulomb_friction_nm', or 'ft_bias_force_n' / 'ft_bias_torque_nm'");
  }
  if (f.Has("thruster")) {
    VehicleModel& m = *v.model;
    const int64_t k = f["thruster"].AsInt();
    if (k < 0 || k >= static_cast<int64_t>(m.thrusters.size())) {
      f["thruster"].Fail("a thruster index from 0 to " + std::to_string(m.thrusters.size() - 1) +
                         " (the order of vehicle_model.thrusters.layout)");
    }
    fault.kind = "thruster";
    fault.index = static_cast<int>(k);
    fault.value = f["thrust_scale"].AsInRange(0.0, 1.0, "(the fraction of the thrust delivered; 0 = dead)");
    m.thrusters[static_cast<size_t>(k)].efficiency *= fault.value;
  } else if (f.Has("joint")) {
    const int64_t j = f["joint"].AsInt();
    const int64_t joints = static_cast<int64_t>(c->arm.joint_lower_rad.size());
    if (j < 0 || j >= joints) {
      f["joint"].Fail("a joint index from 0 to " + std::to_string(joints - 1));
    }
    fault.kind = "joint_friction";
    fault.index = static_cast<int>(j);
    fault.value = f["coulomb_friction_nm"].AsInRange(0.0, 100.0, "[N m]");
  } else {
    fault.kind = "ft_bias";
    if (f.Has("ft_bias_force_n")) fault.ft_bias.head<3>() = f["ft_bias_force_n"].AsVector3();
    if (f.Has("ft_bias_torque_nm")) fault.ft_bias.tail<3>() = f["ft_bias_torque_nm"].AsVector3();
  }
  v.faults.push_back(fault);
}

void Json(std::ostringstream& o, const Eigen::VectorXd& v) {
  o << '[';
  for (int i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v(i);
  o << ']';
}

// "name": value pairs, comma-separated: scalars as numbers, vectors as lists.
void JsonFields(std::ostringstream& o,
                const std::vector<std::pair<const char*, Eigen::VectorXd>>& fields) {
  for (size_t i = 0; i < fields.size(); ++i) {
    o << (i ? ", " : "") << '"' << fields[i].first << "\": ";
    if (fields[i].second.size() == 1) o << fields[i].second(0);
    else Json(o, fields[i].second);
  }
}

Eigen::VectorXd One(double x) { return Eigen::VectorXd::Constant(1, x); }

void JsonFactors(std::ostringstream& o, const TruthFactors& f) {
  o << '{';
  JsonFields(o, {{"mass", One(f.mass)}, {"volume", One(f.volume)}, {"inertia", f.inertia},
                 {"added_mass", f.added_mass}, {"linear_damping", f.linear_damping},
                 {"quadratic_damping", f.quadratic_damping}});
  o << '}';
}

void JsonHydro(std::ostringstream& o, const HydroParams& h) {
  JsonFields(o, {{"mass_kg", One(h.mass)}, {"volume_m3", One(h.volume)},
                 {"inertia_kg_m2", h.inertia_diag_G}, {"added_mass", h.added_mass_diag},
                 {"linear_damping", h.linear_damping}, {"quadratic_damping", h.quadratic_damping}});
}

}  // namespace

void ApplyTruthPerturbation(const Node& tp, PlantConfig* c) {
  tp.CheckKeys({"seed", "draw", "vehicles", "object", "faults"});
  c->truth_perturbed = true;
  c->truth_seed = tp.Has("seed") ? static_cast<uint64_t>(tp["seed"].AsInt()) : c->seed;
  if (tp.Has("draw")) {
    c->truth_draw = tp["draw"].AsString();
    if (c->truth_draw != "sign" && c->truth_draw != "uniform") {
      tp["draw"].Fail("'sign' (each parameter off by exactly +-r) or 'uniform' (U(-r, r))");
    }
  }
  const bool uniform = c->truth_draw == "uniform";
  for (size_t i = 0; i < c->vehicles.size(); ++i) {
    VehicleSpec& v = c->vehicles[i];
    if (!v.model) v.model = c->vehicle;
    v.truth_factors = DrawFactors(tp, "vehicles", c->truth_seed, i, uniform);
    Scale(v.truth_factors, &v.model->hydro);
  }
  if (tp.Has("object")) {
    if (!c->object.present) tp["object"].Fail("no object section (the scenario has no object)");
    c->object_truth_factors = DrawFactors(tp, "object", c->truth_seed, kObjectBody, uniform);
    Scale(c->object_truth_factors, &c->object.hydro);
  }
  if (tp.Has("faults")) {
    const Node fs = tp["faults"];
    if (!fs.IsSequence()) fs.Fail("a list of faults");
    for (size_t i = 0; i < fs.size(); ++i) LoadFault(fs[i], c);
  }
}

std::string TruthJson(const PlantConfig& c) {
  std::ostringstream o;
  o.precision(15);  // a record for people and tools; the run itself uses the doubles
  o << "{\n  \"perturbed\": " << (c.truth_perturbed ? "true" : "false") << ",\n  \"seed\": " << c.truth_seed
    << ",\n  \"draw\": \"" << c.truth_draw << "\",\n  \"vehicles\": [";
  std::vector<std::string> degraded;
  for (size_t i = 0; i < c.vehicles.size(); ++i) {
    const VehicleSpec& v = c.vehicles[i];
    const VehicleModel& m = c.VehicleModelOf(i);
    o << (i ? "," : "") << "\n    {\"name\": \"" << v.name << "\", ";
    JsonHydro(o, m.hydro);
    o << ", \"thrusters\": " << m.thrusters.size() << ", \"factors\": ";
    JsonFactors(o, v.truth_factors);
    o << ", \"faults\": [";
    for (size_t k = 0; k < v.faults.size(); ++k) {
      const HardwareFault& f = v.faults[k];
      o << (k ? ", " : "") << "{\"kind\": \"" << f.kind << "\"";
      if (f.kind == "thruster") o << ", \"thruster\": " << f.index << ", \"thrust_scale\": " << f.value;
      if (f.kind == "joint_friction") o << ", \"joint\": " << f.index << ", \"coulomb_friction_nm\": " << f.value;
      if (f.kind == "ft_bias") {
        o << ", \"force_n\": ";
        Json(o, f.ft_bias.head<3>());
        o << ", \"torque_nm\": ";
        Json(o, f.ft_bias.tail<3>());
      }
      o << '}';
    }
    o << "]}";
    if (!v.faults.empty()) degraded.push_back(v.name);
  }
  o << "\n  ],\n  \"object\": ";
  if (c.object.present) {
    o << '{';
    JsonHydro(o, c.object.hydro);
    o << ", \"factors\": ";
    JsonFactors(o, c.object_truth_factors);
    o << '}';
  } else {
    o << "null";
  }
  o << ",\n  \"degraded_vehicles\": [";
  for (size_t i = 0; i < degraded.size(); ++i) o << (i ? ", " : "") << '"' << degraded[i] << '"';
  o << "]\n}\n";
  return o.str();
}

}  // namespace uvms::plant
