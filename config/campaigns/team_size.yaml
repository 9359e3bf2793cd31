# How many vehicles the 2.4 m, 60 kg frame of team_8uvms needs: 2, 3, 4, 6 or 8 UVMSs carry it
# along the same route (open water, one sphere off the route, the paper's current), each with
# three draws of the model error (every mass, added mass and damping parameter of the vehicles
# and the object off by up to +-30%, uniformly; docs/MODEL.md "Truth and belief").
#   tools/uvms_campaign run config/campaigns/team_size.yaml --out out/team_size
name: team_size
base: ../scenarios/team_8uvms.yaml
seed: 8
samples: 3
duration_s: 150                        # the 8-vehicle team arrives at about 100 s
overrides:
  truth_perturbation:
    draw: uniform
    vehicles: {mass: 0.3, added_mass: 0.3, linear_damping: 0.3, quadratic_damping: 0.3}
    object: {mass: 0.3, added_mass: 0.3, linear_damping: 0.3, quadratic_damping: 0.3}
parameters:
  - name: team                         # the vehicles: list of each team (team_8uvms is 8)
    key: include
    grid: [teams/uvms_2.yaml, teams/uvms_3.yaml, teams/uvms_4.yaml, teams/uvms_6.yaml, teams/uvms_8.yaml]
  - name: model_error_seed             # truth_perturbation's own random stream
    key: truth_perturbation.seed
    distribution: {name: integers, low: 1, high: 1000000}
metrics:
  - final_object_position_error_m
  - claims.final_10s_median_m
  - claims.final_window_max_m
  - min_obstacle_clearance_m.team_ball
  - max_estimation_error_ratio
  - internal_force.median_n
  - collisions
success: reach                         # the team reaches the goal (uvms_claims.py --reach-only)
