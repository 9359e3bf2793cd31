#pragma once
/// @file
/// The truth the plant simulates, apart from what the controllers believe (docs/MODEL.md,
/// "Truth and belief"): `truth_perturbation:` perturbs the vehicles' and the object's dynamic
/// parameters (seeded relative errors per parameter group, or explicit factors) and adds faults
/// of the hardware (a thruster at reduced thrust or dead, unmodelled joint friction, a biased
/// F/T sensor). The controllers read `nominal:` and never see any of it.
///
///   truth_perturbation:
///     seed: 7            # optional: the draws' seed (default: the scenario's seed)
///     draw: sign         # sign: each parameter off by exactly +-r (random sign; the bound's
///                        #   worst case); uniform: U(-r, r)
///     vehicles: {mass: 0.3, added_mass: 0.3, linear_damping: 0.3, quadratic_damping: 0.3}
///     object:   {mass: 0.3, added_mass: 0.3, linear_damping: 0.3, quadratic_damping: 0.3}
///     faults:
///       - {vehicle: UVMS2, thruster: 4, thrust_scale: 0.0}        # dead (index from 0)
///       - {vehicle: UVMS1, joint: 1, coulomb_friction_nm: 1.0}    # index from 0
///       - {vehicle: UVMS3, ft_bias_force_n: [3, 0, 0], ft_bias_torque_nm: [0, 0, 0.3]}
///
/// Groups: mass (the body as a whole: mass, inertia and displaced volume by one factor, so
/// that its trim - the net weight in water - scales with it: a vehicle is trimmed before it
/// dives), volume (the displaced volume alone: an error of the trim, i.e. a net weight or
/// buoyancy the controllers do not know), inertia (alone), added_mass, linear_damping,
/// quadratic_damping (one factor per component). A group's value is a relative bound r in [0, 0.9] (drawn), or
/// {scale: f} (exactly f, f > 0; for the vector groups also a list of 6 factors).
#include <string>
#include <vector>

#include "uvms/config/config.h"
#include "uvms/plant/plant_config.h"

namespace uvms::plant {

/// Applies `tp` (the `truth_perturbation` node) to the loaded config `c`: the vehicles' own
/// models (VehicleSpec::model) and the object's parameters are scaled, the faults set on the
/// vehicles (VehicleSpec thruster efficiency, joint friction, F/T bias). Fills
/// c->truth_report. @throws config::ConfigError naming the key.
void ApplyTruthPerturbation(const config::Node& tp, PlantConfig* c);

/// The simulated truth as JSON (what `uvms_plant --print-truth` prints and a run directory
/// keeps as truth.json): per vehicle its model's figures, the factors applied and its faults;
/// the object's; `degraded_vehicles` names the vehicles with a fault.
std::string TruthJson(const PlantConfig& c);

}  // namespace uvms::plant
