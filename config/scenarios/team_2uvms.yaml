# Two UVMSs carry the object, grasped at opposite corners, past one obstacle (leader UVMS0).
include:
  - ../params/water.yaml
  - ../params/sim_defaults.yaml
  - ../params/bluerov2_heavy.yaml
  - ../params/reach_alpha5.yaml
  - ../params/object_frame.yaml
  - ../params/controller_defaults.yaml
name: team_2uvms
seed: 20240602
sim: {duration_s: 120.0}
object:
  initial_position_m: [0.0, 0.0, 10.0]
  initial_rpy_rad: [0.0, 0.0, 0.0]
current:                    # the paper (Sec. IV): v_cx = 0.3 sin(pi t/15), v_cy = 0.3 cos(pi t/15)
  model: sinusoidal
  amplitude_m_s: [0.3, 0.3, 0.0]
  half_period_s: [15.0, 15.0, 15.0]
  phase_rad: [0.0, 1.5707963268, 0.0]
world:
  resolution_m: 0.1
  bounds_min_m: [-6.0, -10.0, 0.0]
  bounds_max_m: [20.0, 10.0, 22.0]
  seabed_depth_m: 20.0
  spheres: &obstacles
    - {center_m: [5.0, 3.5, 10.0], radius_m: 1.0}
vehicles:
  - name: UVMS0
    role: leader
    grasp_point_m: [0.6, 0.6, 0.0]
    mission:
      goal_position_m: [8.0, 0.0, 10.0]
      goal_rpy_rad: [0.0, 0.0, 0.0]
      workspace: {center_m: [4.0, 0.0, 10.0], radius_m: 12.0}
      obstacles: *obstacles
      max_speed_m_s: 0.15
  - {name: UVMS1, role: follower, grasp_point_m: [-0.6, -0.6, 0.0]}
sensors:                    # onboard navigation only: the USBL transceiver on the ship, above the route
  usbl: {transceiver_position_m: [4.0, 0.0, 0.0]}
