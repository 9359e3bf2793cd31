# The paper's scenario on a truth the controllers do not know: every vehicle's and the object's
# mass (with its inertia), added mass, linear and quadratic damping off by exactly +-30% (each
# parameter its own random sign, seeded), while the controllers read the nominal files
# (`nominal:` defaults to the unperturbed truth files; docs/MODEL.md, "Truth and belief").
include:
  - paper_4uvms.yaml
name: paper_4uvms_perturbed
truth_perturbation:
  draw: sign
  vehicles: {mass: 0.3, added_mass: 0.3, linear_damping: 0.3, quadratic_damping: 0.3}
  object: {mass: 0.3, added_mass: 0.3, linear_damping: 0.3, quadratic_damping: 0.3}
