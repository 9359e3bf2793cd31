# The campaign of ctest -L campaign: team_2uvms for 20 s, the current's amplitude (x and y) at
# three levels times two seeds: 6 short runs.
name: small
base: ../../config/scenarios/team_2uvms.yaml
duration_s: 20
parameters:
  - name: amplitude
    key:
      - current.amplitude_m_s[0]
      - current.amplitude_m_s[1]
    grid: [0.0, 0.3, 0.6]
  - {key: seed, grid: [11, 12]}
metrics: [final_object_position_error_m, claims.final_window_max_m, min_obstacle_clearance_m.team_ball,
          max_estimation_error_ratio, collisions]
