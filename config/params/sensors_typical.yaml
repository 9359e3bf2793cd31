# Sensor grade "typical": a BlueROV2 Heavy as sold, with a Water Linked A50-class DVL, a
# Bar30-class depth sensor, the autopilot's MEMS IMU and a USBL of about 1% of slant range (docs/NAVIGATION.md
# gives each figure's source). Include it in a scenario and set sensors.nav.source: onboard.
sensors:
  imu:                          # the autopilot's MEMS IMU (ICM-20602 class): white noise from
    rate_hz: 200                  # its datasheet; bias walks as the ADIS16448 preset; turn-on
    gyro_noise_density: 7.0e-5     # biases: estimates  [rad/s/sqrt(Hz)] (0.004 deg/s/sqrt(Hz))
    gyro_bias_walk: 3.9e-5         # [rad/s^2/sqrt(Hz)]
    gyro_turn_on_bias_std: 5.0e-3  # [rad/s]
    accel_noise_density: 9.8e-4    # [m/s^2/sqrt(Hz)] (100 ug/sqrt(Hz))
    accel_bias_walk: 6.0e-3        # [m/s^3/sqrt(Hz)]
    accel_turn_on_bias_std: 0.05   # [m/s^2]
  dvl:                          # Water Linked A50: 4 beams at 22.5 deg, altitude 0.05-50 m
    rate_hz: 10
    beam_angle_deg: 22.5
    beam_azimuth0_deg: 45.0
    min_altitude_m: 0.05
    max_altitude_m: 50.0
    beam_velocity_noise_m_s: 0.003
    scale_factor_error_std: 0.005
    beam_dropout_prob: 0.01
  depth: {rate_hz: 20, noise_m: 0.005, offset_m: 0.02}     # Bar30 (MS5837-30BA), 2 mm resolution
  ahrs: {rate_hz: 10, roll_pitch_noise_deg: 0.2, heading_noise_deg: 0.5, heading_bias_std_deg: 0.5}
  usbl:                         # ~1% of slant range, no constant bias; the transceiver's
    rate_hz: 1                    # position (the ship) is the scenario's sensors.usbl key
    noise_fraction_of_range: 0.01
    noise_floor_m: 0.02
    bias_std_m: 0.0
    processing_latency_s: 0.2
    dropout_prob: 0.05
    outlier_prob: 0.01
    outlier_magnitude_m: 2.0
