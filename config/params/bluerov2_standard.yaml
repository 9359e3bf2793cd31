# BlueROV2 (standard frame, 6 thrusters): 4 vectored horizontal thrusters and 2 vertical ones
# abeam the CoG. Hull hydrodynamic coefficients (inertia, added mass, damping) as in
# bluerov2_heavy.yaml: von Benzon et al., "An Open-Source Benchmark Simulator: Control of a
# BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10(12), 1898, 2022 (the same hull and frame;
# the Heavy kit adds two vertical thrusters). Mass: Blue Robotics, BlueROV2 product page and
# technical specifications (weight in air about 11-11.5 kg with ballast and battery; 11.5 kg
# here). Volume chosen, like the Heavy file's, so that the hull alone is slightly positively
# buoyant (1027 x 0.01145 = 11.76 kg displaced: +0.26 kg, the Heavy's margin; with the Alpha 5
# class arm, 0.32 kg heavy in water, the UVMS is about neutral). Thrust limits: Blue Robotics
# T200 datasheet (16 V). Body frame: x forward, y starboard, z down, origin at the CoG.
#
# Allocation rank 5 (docs/MODEL.md, "Thrusters"): the verticals at y = +-0.111 m give heave and
# roll, the horizontals surge, sway and yaw (and, 0.085 m below the CoG, a pitch moment tied to
# surge); no thruster combination makes a pitch moment by itself (ArduSub's 6-thruster
# "vectored" frame: vertical motors with roll factors +-1, pitch 0). The controller drops the
# unachievable part of its request (docs/CONTROL.md, "Thruster allocation").
vehicle_model:
  mass_kg: 11.5
  volume_m3: 0.01145                      # displaced volume
  inertia_kg_m2: [0.26, 0.23, 0.37]       # Ixx, Iyy, Izz about the CoG (von Benzon et al.)
  cog_m: [0.0, 0.0, 0.0]                  # r_BG_B
  cob_m: [0.0, 0.0, -0.01]                # r_BB_B: CoB 0.01 m above the CoG
  added_mass: [6.357, 7.121, 18.686, 0.186, 0.135, 0.222]      # Xu',Yv',Zw' [kg]; Kp',Mq',Nr' [kg m^2]
  linear_damping: [13.7, 0.0, 33.0, 0.0, 0.8, 0.0]             # [N s/m] x3, [N m s/rad] x3
  quadratic_damping: [141.0, 217.0, 190.0, 1.19, 0.47, 1.50]   # [N s^2/m^2] x3, [N m s^2/rad^2] x3
  hull_size_m: [0.457, 0.338, 0.254]      # length, width, height (collision box): the standard frame is
                                          # 338 mm wide (Blue Robotics specifications), the Heavy 575 mm
  ballast_kg: 0.0                         # trim mass at the CoG (raises weight, not volume)
  thrusters:
    max_forward_n: 50.0                   # T200 at 16 V: about +51 N
    max_reverse_n: 40.0                   # T200 at 16 V: about -40 N
    time_constant_s: 0.05                 # first-order lag of the ESC + propeller
    # position in B [m], unit direction in B. The 4 horizontals as in bluerov2_heavy.yaml;
    # 2 vertical, abeam the CoG (approximate standard-frame geometry).
    layout:
      - {position_m: [ 0.156,  0.111, 0.085], direction: [ 0.70710678, -0.70710678, 0.0]}  # front-starboard
      - {position_m: [ 0.156, -0.111, 0.085], direction: [ 0.70710678,  0.70710678, 0.0]}  # front-port
      - {position_m: [-0.156,  0.111, 0.085], direction: [-0.70710678, -0.70710678, 0.0]}  # rear-starboard
      - {position_m: [-0.156, -0.111, 0.085], direction: [-0.70710678,  0.70710678, 0.0]}  # rear-port
      - {position_m: [ 0.0,  0.111, 0.0], direction: [0.0, 0.0, 1.0]}   # starboard vertical
      - {position_m: [ 0.0, -0.111, 0.0], direction: [0.0, 0.0, 1.0]}   # port vertical
