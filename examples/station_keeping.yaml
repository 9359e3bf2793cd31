# The examples' scenario (examples/python_controller, examples/cpp_controller; docs/PLUGIN.md):
# one free UVMS in a steady 0.1 m/s current, asked to hold the pose it starts at for 40 s. The
# mission below is only for uvms_ctrl (a leader's config needs one); an example controller
# ignores it and holds station.
include:
  - ../config/params/water.yaml
  - ../config/params/sim_defaults.yaml
  - ../config/params/bluerov2_heavy.yaml
  - ../config/params/reach_alpha5.yaml
  - ../config/params/controller_defaults.yaml
name: station_keeping
seed: 20241218
sim: {duration_s: 40.0}
current:
  model: constant
  velocity_m_s: [0.1, 0.0, 0.0]
world:
  resolution_m: 0.1
  bounds_min_m: [-6.0, -6.0, 0.0]
  bounds_max_m: [6.0, 6.0, 22.0]
  seabed_depth_m: 20.0
vehicles:
  - name: UVMS0
    role: leader
    position_m: [0.0, 0.0, 10.0]
    heading_rad: 0.3
    mission:
      goal_position_m: [0.0, 0.0, 10.0]
      goal_rpy_rad: [0.0, 0.0, 0.3]
      workspace: {center_m: [0.0, 0.0, 10.0], radius_m: 5.0}
      obstacles: []
      max_speed_m_s: 0.15
