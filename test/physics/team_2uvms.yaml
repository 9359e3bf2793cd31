# Two UVMSs holding the paper's object frame at the middles of two opposite sides, the paper's
# sinusoidal current, open water, no sensor noise: a cheaper stand-in for the 4-UVMS scene in
# the step-convergence and solver cross-check tests.
include:
  - ../../config/params/water.yaml
  - ../../config/params/bluerov2_heavy.yaml
  - ../../config/params/reach_alpha5.yaml
  - ../../config/params/object_frame.yaml
name: physics_team_2uvms
seed: 12
sim:
  physics_step_s: 0.001
  control_period_s: 0.1
  duration_s: 60.0
  truth_rate_hz: 10.0
  solver_iterations: 20
current:
  model: sinusoidal         # the paper: v_cx = 0.3 sin(pi t/15), v_cy = 0.3 cos(pi t/15)
  amplitude_m_s: [0.3, 0.3, 0.0]
  half_period_s: [15.0, 15.0, 15.0]
  phase_rad: [0.0, 1.5707963268, 0.0]
object:
  initial_position_m: [0.0, 0.0, 30.0]
  initial_rpy_rad: [0.0, 0.0, 0.0]
world:
  resolution_m: 1.0
  bounds_min_m: [-200.0, -200.0, -50.0]
  bounds_max_m: [200.0, 200.0, 250.0]
vehicles:
  - {name: UVMS0, role: leader,   grasp_point_m: [ 0.6, 0.0, 0.0]}
  - {name: UVMS1, role: follower, grasp_point_m: [-0.6, 0.0, 0.0]}
