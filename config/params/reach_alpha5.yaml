# Reach Alpha 5 class arm (Reach Robotics), 4 revolute joints (the jaw is not modelled as a
# joint: the object is held rigidly). DH table (classic convention) from the Reach Alpha 5
# product manual, kinematics section. Mass about 1.4 kg in air, about 0.35 kg in water
# (datasheet); split over the links by length. Reach about 0.4 m.
arm_model:
  mount_position_m: [0.25, 0.0, 0.10]     # DH base frame origin in B (bow, below the CoG)
  # DH base frame axes in B: x_M = +z_B (down), y_M = -y_B, z_M = +x_B (joint 1 along forward)
  mount_rotation: [[0, 0, 1], [0, -1, 0], [1, 0, 0]]   # R_BM, columns are x_M y_M z_M
  dh:                                     # a [m], alpha [rad], d [m], theta_offset [rad]
    - {a: 0.020,   alpha: 1.5707963268,  d: 0.0462, theta_offset: 0.0}
    - {a: 0.15071, alpha: 3.1415926536,  d: 0.0,    theta_offset: -1.3004}
    - {a: 0.020,   alpha: -1.5707963268, d: 0.0,    theta_offset: -0.2704}
    - {a: 0.0,     alpha: 1.5707963268,  d: -0.180, theta_offset: 1.5707963268}
  tool_offset_m: [0.0, 0.0, 0.0]          # end effector (grasp point) in DH frame 4
  link_mass_kg: [0.35, 0.45, 0.25, 0.35]  # sums to 1.4 kg
  link_volume_m3: [0.00026, 0.00034, 0.00019, 0.00026]   # sums to 1.05e-3 m^3: 1.4 - 1027 x 1.05e-3 = 0.32 kg in water
  link_radius_m: [0.02, 0.02, 0.02, 0.02] # for drag, added mass and collision (cylinders)
  link_drag_coefficient: 1.0              # cross-flow drag coefficient of a cylinder
  joint_lower_rad: [-3.1, 0.0, 0.0, -3.1]
  joint_upper_rad: [ 3.1, 3.3, 3.3,  3.1]
  joint_torque_limit_nm: [10.0, 10.0, 10.0, 10.0]   # about 2 kg lifted at 0.4 m: ~8 N m
  joint_damping_nm_s: [0.5, 0.5, 0.5, 0.5]          # gearbox viscous friction (estimate)
  nominal_joints_rad: [0.0, 2.5, 1.5, 0.0]          # arm reaching forward and down (grasp pose)
  # Joint-servo mode (the arm's own position loop, run by the plant at the physics rate, as the
  # arm's firmware would): stiffness [N m/rad] and damping [N m s/rad] (estimates).
  servo_stiffness_nm_rad: [40.0, 40.0, 40.0, 20.0]
  servo_damping_nms_rad: [2.0, 2.0, 2.0, 1.0]
