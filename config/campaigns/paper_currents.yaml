# The paper scenario's success rate against the current's amplitude: the paper's sinusoidal
# current (v_cx = A sin(pi t/15), v_cy = A cos(pi t/15); the paper's A is 0.3 m/s) with A from 0
# to 0.6 m/s, five sensor-noise seeds each (35 whole runs of 240 s).
#   tools/uvms_campaign run config/campaigns/paper_currents.yaml --out out/paper_currents
#   tools/uvms_campaign report out/paper_currents          (docs/CAMPAIGNS.md shows the result)
name: paper_currents
base: ../scenarios/paper_4uvms.yaml
parameters:
  - name: current_amplitude_m_s        # one value for x and y, as in the paper
    key:
      - current.amplitude_m_s[0]
      - current.amplitude_m_s[1]
    grid: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
  - name: seed                         # the scenario's seed: the sensor noise of the run
    key: seed
    grid: [1, 2, 3, 4, 5]
metrics:
  - final_object_position_error_m
  - final_object_orientation_error_rad
  - claims.final_window_max_m
  - claims.final_window_max_rad
  - min_obstacle_clearance_m.team_ball
  - max_estimation_error_ratio
  - collisions
success: claims
