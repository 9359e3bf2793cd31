# Eight UVMSs carry a larger frame (2.4 x 2.4 m), grasped at its corners and edge midpoints.
include:
  - ../params/water.yaml
  - ../params/sim_defaults.yaml
  - ../params/bluerov2_heavy.yaml
  - ../params/reach_alpha5.yaml
  - ../params/object_frame.yaml
  - ../params/controller_defaults.yaml
name: team_8uvms
seed: 20240608
sim: {duration_s: 240.0}            # it arrives at about 100 s; the paper's run is 240 s
object:
  size_m: [2.4, 2.4, 0.3]
  mass_kg: 60.0
  volume_m3: 0.0575
  added_mass: [30.0, 30.0, 60.0, 10.0, 10.0, 15.0]
  linear_damping: [30.0, 30.0, 60.0, 10.0, 10.0, 10.0]
  quadratic_damping: [180.0, 180.0, 450.0, 40.0, 40.0, 40.0]
  initial_position_m: [0.0, 0.0, 10.0]
  initial_rpy_rad: [0.0, 0.0, 0.0]
current:                    # the paper (Sec. IV): v_cx = 0.3 sin(pi t/15), v_cy = 0.3 cos(pi t/15)
  model: sinusoidal
  amplitude_m_s: [0.3, 0.3, 0.0]
  half_period_s: [15.0, 15.0, 15.0]
  phase_rad: [0.0, 1.5707963268, 0.0]
world:
  resolution_m: 0.1
  bounds_min_m: [-8.0, -12.0, 0.0]
  bounds_max_m: [24.0, 12.0, 22.0]
  seabed_depth_m: 20.0
  spheres: &obstacles
    - {center_m: [8.0, 5.0, 10.0], radius_m: 1.0}
vehicles:
  - name: UVMS0
    role: leader
    grasp_point_m: [1.2, 1.2, 0.0]
    mission:
      goal_position_m: [10.0, 0.0, 10.0]
      goal_rpy_rad: [0.0, 0.0, 0.0]
      workspace: {center_m: [5.0, 0.0, 10.0], radius_m: 14.0}
      obstacles: *obstacles
      max_speed_m_s: 0.15
  - {name: UVMS1, role: follower, grasp_point_m: [1.2, 0.0, 0.0]}
  - {name: UVMS2, role: follower, grasp_point_m: [1.2, -1.2, 0.0]}
  - {name: UVMS3, role: follower, grasp_point_m: [0.0, -1.2, 0.0]}
  - {name: UVMS4, role: follower, grasp_point_m: [-1.2, -1.2, 0.0]}
  - {name: UVMS5, role: follower, grasp_point_m: [-1.2, 0.0, 0.0]}
  - {name: UVMS6, role: follower, grasp_point_m: [-1.2, 1.2, 0.0]}
  - {name: UVMS7, role: follower, grasp_point_m: [0.0, 1.2, 0.0]}
sensors:                    # onboard navigation only: the USBL transceiver on the ship, above the route
  usbl: {transceiver_position_m: [5.0, 0.0, 0.0]}
