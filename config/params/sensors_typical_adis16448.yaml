# Sensor grade "typical" with an ADIS16448-class IMU in place of the autopilot's MEMS IMU: the
# preset that marine simulators use for a tactical MEMS IMU (gyro white noise 3.4e-4
# rad/s/sqrt(Hz), five times the autopilot IMU's). docs/NAVIGATION.md measures what it costs.
include:
  - sensors_typical.yaml
sensors:
  imu: {gyro_noise_density: 3.4e-4, gyro_bias_walk: 3.9e-5, gyro_turn_on_bias_std: 1.0e-3,
        accel_noise_density: 4.0e-3, accel_bias_walk: 6.0e-3, accel_turn_on_bias_std: 0.02}
