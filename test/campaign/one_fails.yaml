# Three short runs of team_2uvms, the second with a negative object mass (refused by the plant's
# config check: that run fails with exit code 2, the others finish), the third with a drawn
# load share of the follower (a key the base leaves out and the controller reads).
name: one_fails
base: ../../config/scenarios/team_2uvms.yaml
duration_s: 15
seed: 5
parameters:
  - {key: object.mass_kg, grid: [20.0, -5.0, 24.0]}
  - name: follower_load_share
    key: vehicles[1].controller.load_share
    distribution: {name: uniform, low: 0.4, high: 0.6}
metrics: [final_object_position_error_m, collisions]
