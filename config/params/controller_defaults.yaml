# Controller gains shared by every vehicle (docs/CONTROL.md lists each departure from the
# paper's Tables I and II with its reason).
controller:
  # desired object dynamics for y_cmd (paper Table I: M_dO = D_dO = K_dO = I)
  M_dO: [1, 1, 1, 1, 1, 1]
  D_dO: [1, 1, 1, 1, 1, 1]
  K_dO: [1, 1, 1, 1, 1, 1]
  # robot impedance (departure: the paper's I, I, I gives F + Y = 1, F Y = 1 with no real
  # solution). The static compliance is e = J^T lambda_d / K_d (eq32 at rest), so K_d is high
  # in translation (1 mm per N); translation F = 3, Y = 3.33 (the larger root is F), rotation
  # F = 1, Y = 5 (the smaller root is F: a soft position gain on the 0.85 m levers, a fast
  # force filter). docs/CONTROL.md, departure 4.
  M_d: [100, 100, 100, 50, 50, 50]
  D_d: [633.3333333333, 633.3333333333, 633.3333333333, 300, 300, 300]
  K_d: [1000, 1000, 1000, 250, 250, 250]
  F_root: [larger, larger, larger, smaller, smaller, smaller]
  K: [120, 120, 120, 40, 40, 40]       # eq10a: K_i = J_iO^T diag(K) J_iO, K at the end effector (not given in the paper)
  Gamma: 10                            # eq10b: Gamma_i = 10 I_10 (paper Table I)
  Gamma_d: 10                          # eq10c: Gamma_d,i = 10 I_6 (paper Table I)
  # theta = [m_x m_y m_z I d_x d_y d_z q_x q_y q_z] of the robot seen at its end effector:
  # nominal BlueROV2 + arm (mass + added mass per axis, rotational inertia about the end
  # effector, linear and quadratic drag per axis; von Benzon et al. 2022 numbers)
  theta0:    [25, 25, 32, 9, 14, 14, 33, 0, 0, 0]
  theta_min: [1, 1, 1, 0.1, 0, 0, 0, 0, 0, 0]
  theta_max: [200, 200, 200, 50, 500, 500, 500, 1000, 1000, 1000]
  # theta_d = a constant wrench at the end effector [N, N m] (disturbances, net weight:
  # the vehicle + arm sink with 0.86 N, Fossen's sign: -0.86 along z)
  theta_d0: [0, 0, -0.86, 0, 0, 0]
  theta_d_min: [-60, -60, -60, -20, -20, -20]
  theta_d_max: [60, 60, 60, 20, 20, 20]
  force_cancellation_gain: 0.5         # departure: the paper's 1 integrates sensor noise (departure 8)
  internal_wrench: [0, 0, 0, 0, 0, 0]
  object_load_feedforward: true        # followers carry c_i of the object's weight and current drag (departure 11)
  disturbance_observer_rate: 3.0      # vehicle disturbance observer [1/s] (departure 14)
  disturbance_observer_lead: true     # its compensation at v_c + a_c / rate: leads its own lag (departure 14)
  K_mu: 3.0                            # momentum observer [1/s]: K_mu T_s = 0.3 < 2
  estimator:                           # paper Table II
    k: 1.2
    rho_0: [5, 4, 4, 1, 1, 1]
    rho_inf: 0.03
    lambda: 1.0
    max_substep_s: 0.02                # the 0.1 s Euler step leaves the funnel (departure 7)
    velocity_filter_s: 0.2             # follower v_d filter (departure 7)
    pose_fusion_time_s: 1.0            # follower pose fusion before eq12 (departure 7)
    angular_feedforward: 0.0           # follower: gain on the estimated rotation in v_d (eq20: 1);
                                       # 0 = followers damp rotation (departure 7)
    hold_roll_pitch: true              # followers hold the object's start roll and pitch (departure 7)
    drag_compensation: false           # followers leave their own drag passive (theta's d, q = 0;
                                       # departure 7); true: the paper's full regressor
  null_space:
    level_stiffness_nm: 20.0
    level_damping_nms: 10.0
    joint_stiffness_nm: 2.0
    joint_damping_nms: 0.5
