# config/scenarios/single_vehicle.yaml as shipped (BlueROV2 Heavy, 4-joint arm), holding
# station: the leader's goal is the end effector's start, 30 s in the paper's current. The
# reference for station_standard.yaml and station_arm5.yaml (test/scenario/station_keeping.sh).
include:
  - ../../../config/scenarios/single_vehicle.yaml
name: station_heavy
sim: {duration_s: 30.0}
vehicles:                   # the single vehicle; its goal: the end effector's start pose
  - name: UVMS0
    role: leader
    position_m: [0.0, 0.0, 9.8]
    heading_rad: 0.0
    mission:
      goal_position_m: [0.61596, 0.0, 10.00006]
      goal_rpy_rad: [-0.03, 0.0, 1.5707963268]
      workspace: {center_m: [3.0, 0.0, 10.0], radius_m: 8.0}
      obstacles: [{center_m: [3.0, 0.3, 10.0], radius_m: 0.5}]
      max_speed_m_s: 0.15
