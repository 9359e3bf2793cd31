# One UVMS in still water: no object, no obstacles, no sensor noise, a constant (zero) current.
# The base scenario of the plant's physics validation tests (test/physics/*_test.cc adjust it
# programmatically: trim, hull-only, initial velocities, currents). Models from config/params.
include:
  - ../../config/params/water.yaml
  - ../../config/params/bluerov2_heavy.yaml
  - ../../config/params/reach_alpha5.yaml
name: physics_single_uvms
seed: 11
sim:
  physics_step_s: 0.001
  control_period_s: 0.1
  duration_s: 60.0
  truth_rate_hz: 10.0
  solver_iterations: 10     # contacts only (none here); the grasps have their own exact solve
current: {model: constant, velocity_m_s: [0.0, 0.0, 0.0]}
world:                      # open water: no obstacle, no seabed
  resolution_m: 1.0
  bounds_min_m: [-200.0, -200.0, -50.0]
  bounds_max_m: [200.0, 200.0, 250.0]
vehicles:
  - {name: UVMS0, role: leader, position_m: [0.0, 0.0, 50.0], heading_rad: 0.3}
