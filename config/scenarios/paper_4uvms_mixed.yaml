# A mixed team on the paper's route: the leader (UVMS0) and UVMS2 are BlueROV2 Heavy class
# vehicles (8 thrusters), UVMS1 and UVMS3 BlueROV2 standard frames (6 thrusters, no pitch
# authority of their own; config/params/bluerov2_standard.yaml). A vehicle's own truth model is
# its `vehicle_model` (here through an include inside its entry); its controller believes the
# same file (its nominal model defaults to it; docs/MODEL.md, "Truth and belief"). The load
# shares follow the payload capabilities of the models (docs/CONTROL.md, C_I): a Heavy holds up
# twice the net weight of a standard frame, so c = 0.33 for a Heavy and 0.17 for a standard.
include:
  - paper_4uvms.yaml
name: paper_4uvms_mixed
vehicles:
  - name: UVMS0
    role: leader
    grasp_point_m: [0.6, 0.6, 0.0]
    mission:
      goal_position_m: [20.0, 0.0, 10.0]
      goal_rpy_rad: [0.0, 0.0, 0.0]
      workspace: {center_m: [10.0, 0.0, 10.0], radius_m: 16.0}
      obstacles:
        - {center_m: [7.0, 0.0, 10.0], radius_m: 1.0}
        - {center_m: [12.0, -3.4, 10.0], radius_m: 1.0}
        - {center_m: [12.0, 3.4, 10.0], radius_m: 1.0}
      max_speed_m_s: 0.15
  - {name: UVMS1, role: follower, grasp_point_m: [ 0.6, -0.6, 0.0], include: ../params/bluerov2_standard.yaml}
  - {name: UVMS2, role: follower, grasp_point_m: [-0.6, -0.6, 0.0]}
  - {name: UVMS3, role: follower, grasp_point_m: [-0.6,  0.6, 0.0], include: ../params/bluerov2_standard.yaml}
