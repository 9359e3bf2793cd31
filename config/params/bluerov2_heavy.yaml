# BlueROV2 Heavy class vehicle (8 thrusters). Published figures: von Benzon et al., "An
# Open-Source Benchmark Simulator: Control of a BlueROV2
# Underwater Robot", J. Mar. Sci. Eng. 10(12), 1898, 2022. Body frame: x forward,
# y starboard, z down, origin at the CoG. Thrust limits: Blue Robotics T200 datasheet (16 V).
vehicle_model:
  mass_kg: 13.5
  volume_m3: 0.0134                       # displaced volume
  inertia_kg_m2: [0.26, 0.23, 0.37]       # Ixx, Iyy, Izz about the CoG
  cog_m: [0.0, 0.0, 0.0]                  # r_BG_B
  cob_m: [0.0, 0.0, -0.01]                # r_BB_B: CoB 0.01 m above the CoG
  added_mass: [6.357, 7.121, 18.686, 0.186, 0.135, 0.222]      # Xu',Yv',Zw' [kg]; Kp',Mq',Nr' [kg m^2]
  linear_damping: [13.7, 0.0, 33.0, 0.0, 0.8, 0.0]             # [N s/m] x3, [N m s/rad] x3
  quadratic_damping: [141.0, 217.0, 190.0, 1.19, 0.47, 1.50]   # [N s^2/m^2] x3, [N m s^2/rad^2] x3
  hull_size_m: [0.457, 0.575, 0.254]      # length, width, height (collision box)
  ballast_kg: 0.0                         # trim mass at the CoG (raises weight, not volume)
  thrusters:
    max_forward_n: 50.0                   # T200 at 16 V: about +51 N
    max_reverse_n: 40.0                   # T200 at 16 V: about -40 N
    time_constant_s: 0.05                 # first-order lag of the ESC + propeller
    # position in B [m], unit direction in B. 4 vectored horizontal (45 deg), 4 vertical.
    # Approximate Heavy-configuration geometry, symmetric about the body axes.
    layout:   # see docs/MODEL.md (approximate Heavy geometry; verticals push down for +thrust)
      - {position_m: [ 0.156,  0.111, 0.085], direction: [ 0.70710678, -0.70710678, 0.0]}  # front-starboard
      - {position_m: [ 0.156, -0.111, 0.085], direction: [ 0.70710678,  0.70710678, 0.0]}  # front-port
      - {position_m: [-0.156,  0.111, 0.085], direction: [-0.70710678, -0.70710678, 0.0]}  # rear-starboard
      - {position_m: [-0.156, -0.111, 0.085], direction: [-0.70710678,  0.70710678, 0.0]}  # rear-port
      - {position_m: [ 0.120,  0.218, 0.0], direction: [0.0, 0.0, 1.0]}   # front-starboard vertical
      - {position_m: [ 0.120, -0.218, 0.0], direction: [0.0, 0.0, 1.0]}   # front-port vertical
      - {position_m: [-0.120,  0.218, 0.0], direction: [0.0, 0.0, 1.0]}   # rear-starboard vertical
      - {position_m: [-0.120, -0.218, 0.0], direction: [0.0, 0.0, 1.0]}   # rear-port vertical
