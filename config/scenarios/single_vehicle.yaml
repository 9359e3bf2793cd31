# One free UVMS, no object: the leader's "object" is its own end effector.
include:
  - ../params/water.yaml
  - ../params/sim_defaults.yaml
  - ../params/bluerov2_heavy.yaml
  - ../params/reach_alpha5.yaml
  - ../params/controller_defaults.yaml
name: single_vehicle
seed: 20240601
sim: {duration_s: 60.0}
current:                    # the paper (Sec. IV): v_cx = 0.3 sin(pi t/15), v_cy = 0.3 cos(pi t/15)
  model: sinusoidal
  amplitude_m_s: [0.3, 0.3, 0.0]
  half_period_s: [15.0, 15.0, 15.0]
  phase_rad: [0.0, 1.5707963268, 0.0]
world:
  resolution_m: 0.1
  bounds_min_m: [-6.0, -6.0, 0.0]
  bounds_max_m: [10.0, 6.0, 22.0]
  seabed_depth_m: 20.0
  spheres: &obstacles
    - {center_m: [3.0, 0.3, 10.0], radius_m: 0.5}
vehicles:
  - name: UVMS0
    role: leader
    position_m: [0.0, 0.0, 9.8]
    heading_rad: 0.0
    mission:
      goal_position_m: [6.0, 0.0, 10.0]
      goal_rpy_rad: [0.0, 0.0, 0.0]
      workspace: {center_m: [3.0, 0.0, 10.0], radius_m: 8.0}
      obstacles: *obstacles
      max_speed_m_s: 0.15
sensors:                    # onboard navigation only: the USBL transceiver on the ship, above the route
  usbl: {transceiver_position_m: [3.0, 0.0, 0.0]}
