# 6 UVMSs on team_8uvms's 2.4 m frame (the leader at the corner (+1.2, +1.2), as there);
# a fragment for config/campaigns/team_size.yaml (its vehicles: list replaces the base's).
vehicles:
  - name: UVMS0
    role: leader
    grasp_point_m: [1.2, 1.2, 0.0]
    mission:
      goal_position_m: [10.0, 0.0, 10.0]
      goal_rpy_rad: [0.0, 0.0, 0.0]
      workspace: {center_m: [5.0, 0.0, 10.0], radius_m: 14.0}
      obstacles: [{center_m: [8.0, 5.0, 10.0], radius_m: 1.0}]
      max_speed_m_s: 0.15
  - {name: UVMS1, role: follower, grasp_point_m: [1.2, -1.2, 0.0]}
  - {name: UVMS2, role: follower, grasp_point_m: [0.0, -1.2, 0.0]}
  - {name: UVMS3, role: follower, grasp_point_m: [-1.2, -1.2, 0.0]}
  - {name: UVMS4, role: follower, grasp_point_m: [-1.2, 1.2, 0.0]}
  - {name: UVMS5, role: follower, grasp_point_m: [0.0, 1.2, 0.0]}
