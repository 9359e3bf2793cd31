# The paper's scenario with a dead thruster on a follower: UVMS2's front-starboard vertical
# thruster (index 4 of the layout) delivers nothing, and no controller knows it (a fault of the
# truth, truth_perturbation.faults; docs/MODEL.md). The summary names the degraded vehicle
# (summary.json truth.degraded_vehicles); docs/CONTROL.md gives what it costs the paper's claims.
include:
  - paper_4uvms.yaml
name: paper_4uvms_dead_thruster
truth_perturbation:
  faults:
    - {vehicle: UVMS2, thruster: 4, thrust_scale: 0.0}
