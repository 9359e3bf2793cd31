# Sensor grade "poor": the typical suite with a USBL that carries a constant bias, a DVL that
# loses bottom lock more often, a consumer compass and a noisier MEMS IMU.
include:
  - sensors_typical.yaml
sensors:
  imu: {gyro_noise_density: 1.0e-3, gyro_turn_on_bias_std: 5.0e-3, accel_noise_density: 1.0e-2,
        accel_turn_on_bias_std: 0.05}
  dvl: {beam_velocity_noise_m_s: 0.01, scale_factor_error_std: 0.01, beam_dropout_prob: 0.2}
  ahrs: {heading_noise_deg: 1.0, heading_bias_std_deg: 2.0}
  usbl: {noise_fraction_of_range: 0.02, bias_std_m: 0.1, dropout_prob: 0.2, outlier_prob: 0.05}
