# Sensor grade "survey": a fibre-optic gyro class INS, a DVL of 0.2% accuracy, a precise
# depth sensor and a survey USBL (docs/NAVIGATION.md gives each figure's source).
sensors:
  imu:                          # FOG class: noise density and bias walk two orders below MEMS
    rate_hz: 200
    gyro_noise_density: 5.0e-6
    gyro_bias_walk: 1.0e-7
    gyro_turn_on_bias_std: 5.0e-6
    accel_noise_density: 5.0e-4
    accel_bias_walk: 1.0e-4
    accel_turn_on_bias_std: 0.002
  dvl:
    rate_hz: 10
    beam_angle_deg: 30.0
    beam_azimuth0_deg: 45.0
    min_altitude_m: 0.3
    max_altitude_m: 100.0
    beam_velocity_noise_m_s: 0.001
    scale_factor_error_std: 0.002
    beam_dropout_prob: 0.0
  depth: {rate_hz: 20, noise_m: 0.002, offset_m: 0.005}
  ahrs: {rate_hz: 10, roll_pitch_noise_deg: 0.01, heading_noise_deg: 0.05, heading_bias_std_deg: 0.02}
  usbl:
    rate_hz: 1
    noise_fraction_of_range: 0.002
    noise_floor_m: 0.01
    bias_std_m: 0.0
    processing_latency_s: 0.2
    dropout_prob: 0.01
    outlier_prob: 0.0
    outlier_magnitude_m: 2.0
