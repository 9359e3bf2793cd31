# Arm joint count from the model: a 5-joint variant of the Reach Alpha 5 class arm (its four DH
# rows, then a wrist pitch: joint 5 about z_4, a 0.08 m link of 0.3 kg, 1.8e-4 m^3 (0.115 kg in
# water), with its own limits and drives). For the closed-loop station-keeping run
# (test/scenario/station_keeping.sh).
arm_model:
  mount_position_m: [0.25, 0.0, 0.10]
  mount_rotation: [[0, 0, 1], [0, -1, 0], [1, 0, 0]]
  dh:
    - {a: 0.020,   alpha: 1.5707963268,  d: 0.0462, theta_offset: 0.0}
    - {a: 0.15071, alpha: 3.1415926536,  d: 0.0,    theta_offset: -1.3004}
    - {a: 0.020,   alpha: -1.5707963268, d: 0.0,    theta_offset: -0.2704}
    - {a: 0.0,     alpha: 1.5707963268,  d: -0.180, theta_offset: 1.5707963268}
    - {a: 0.08,    alpha: 0.0,           d: 0.0,    theta_offset: 0.0}
  tool_offset_m: [0.0, 0.0, 0.0]
  link_mass_kg: [0.35, 0.45, 0.25, 0.35, 0.30]
  link_volume_m3: [0.00026, 0.00034, 0.00019, 0.00026, 0.00018]
  link_radius_m: [0.02, 0.02, 0.02, 0.02, 0.02]
  link_drag_coefficient: 1.0
  joint_lower_rad: [-3.1, 0.0, 0.0, -3.1, -1.5]
  joint_upper_rad: [ 3.1, 3.3, 3.3,  3.1,  1.5]
  joint_torque_limit_nm: [10.0, 10.0, 10.0, 10.0, 5.0]
  joint_damping_nm_s: [0.5, 0.5, 0.5, 0.5, 0.2]
  nominal_joints_rad: [0.0, 2.5, 1.5, 0.0, 0.0]
  servo_stiffness_nm_rad: [40.0, 40.0, 40.0, 20.0, 20.0]
  servo_damping_nms_rad: [2.0, 2.0, 2.0, 1.0, 0.5]
