# Simulation settings shared by the scenarios. The raw sensors of onboard navigation default to
# the "typical" grade (used only with sensors.nav.source: onboard; docs/NAVIGATION.md).
include:
  - sensors_typical.yaml
sim:
  physics_step_s: 0.0025    # Bullet step (40 per control period; docs/PERFORMANCE.md, issue 22)
  joint_damper: exponential # arm joint dampers exact per joint: stable at this step (docs/MODEL.md)
  control_period_s: 0.1     # the paper's sampling time
  duration_s: 120.0
  truth_rate_hz: 30.0
  solver_iterations: 20
  # lockstep protocol (docs/RELIABILITY.md): re-publish a tick unanswered for retransmit_timeout_s;
  # a controller silent for lost_limit_s is lost: on_lost abort (plant exits 5) or failsafe (zero
  # thrust, the arm holds its joints; with rejoin a restarted controller is waited for again
  # from the next tick); a controller that hears no SIM_TICK for tick_timeout_s (the plant is
  # gone) exits 4. All wall-clock seconds.
  lockstep: {retransmit_timeout_s: 0.05, lost_limit_s: 5.0, hello_timeout_s: 30.0, on_lost: abort,
             rejoin: true, tick_timeout_s: 5.0}
  # real time: a command older than stale_command_limit_s triggers the failsafe; after tick k the
  # plant waits up to command_wait_s (at most half a period) for the commands of tick k before
  # it runs the physics of the period (0: it runs them on the commands of tick k-1). Default: half
  # the period, the longest wait that leaves the other half for the physics and the pacing.
  realtime: {stale_command_limit_s: 0.5, command_wait_s: 0.05}
sensors:
  # navigation fusion output (DVL-aided INS): small white noise on top of a smooth solution
  nav: {rate_hz: 10, position_noise_m: 0.002, rpy_noise_rad: 0.001, velocity_noise_m_s: 0.003, angular_velocity_noise_rad_s: 0.001}
  ft: {rate_hz: 10, force_noise_n: 0.5, torque_noise_nm: 0.05, force_bias_std_n: 0.2, torque_bias_std_nm: 0.02}
  joints: {rate_hz: 10, position_noise_rad: 0.0005, velocity_noise_rad_s: 0.001}
  altimeter: {max_range_m: 30.0, noise_m: 0.01}
