# End-to-end regression through the real processes on loopback (label scenario);
# uvms_process_test is in test/CMakeLists.txt.
uvms_process_test(scenario two_lockstep_runs_give_identical_truth determinism.sh)
uvms_process_test(scenario logplayer_replay_into_a_fresh_follower_gives_the_same_commands replay.sh SERIAL)
uvms_process_test(scenario disturbance_observer_matches_the_current_drag current_observer.sh)
uvms_process_test(scenario realtime_speed1_latency_median_under_5ms realtime_latency.sh SERIAL)
uvms_process_test(scenario paper_4uvms_meets_the_paper_claims goal_claims.sh paper_4uvms)
uvms_process_test(scenario team_2uvms_meets_the_paper_claims goal_claims.sh team_2uvms)
uvms_process_test(scenario team_8uvms_reaches_the_goal goal_claims.sh team_8uvms --reach-only)
# Large teams (issue 24; bench/make_team.py N ... --leader-grasp edge, 300 s): the paper's claims
# in full. About 40 s (12) and 60 s (16) wall on a free 2-core machine.
uvms_process_test(scenario team_12uvms_meets_the_paper_claims goal_claims.sh team_12uvms)
uvms_process_test(scenario team_16uvms_meets_the_paper_claims goal_claims.sh team_16uvms)
# Onboard navigation (sensors.nav.source: onboard, the "typical" grade): raw sensor buses, one
# uvms_nav per vehicle; the claims judged in truth, widened by the leader's own navigation error.
uvms_process_test(scenario paper_4uvms_onboard_meets_the_paper_claims goal_claims.sh paper_4uvms_onboard)
uvms_process_test(scenario team_2uvms_onboard_meets_the_paper_claims goal_claims.sh team_2uvms_onboard)
uvms_process_test(scenario two_lockstep_onboard_runs_give_identical_truth_and_nav determinism.sh
                  ENV UVMS_DETERMINISM_SCENARIO=team_2uvms_onboard)
# SERIAL: in real time the figures depend on the CPU the processes get.
uvms_process_test(scenario realtime_onboard_nav_every_tick realtime_onboard.sh SERIAL)
# Truth and belief apart (docs/MODEL.md): the paper's claims on a truth 30% off in every mass,
# added mass and damping parameter of the vehicles and the object; a dead thruster on a follower.
uvms_process_test(scenario paper_4uvms_perturbed_truth_meets_the_paper_claims truth_claims.sh
                  paper_4uvms_perturbed 0.3)
uvms_process_test(scenario paper_4uvms_dead_thruster_finishes_and_names_the_vehicle dead_thruster.sh
                  paper_4uvms_dead_thruster UVMS2 4)
# Models other than the shipped ones (docs/MODEL.md): the 6-thruster BlueROV2 standard frame
# (rank-5 allocation) and a 5-joint arm, each holding station in single_vehicle.yaml.
uvms_process_test(scenario single_vehicle_heavy_reference_holds_station station_keeping.sh station_heavy)
uvms_process_test(scenario single_vehicle_bluerov2_standard_holds_station station_keeping.sh station_standard)
uvms_process_test(scenario single_vehicle_5_joint_arm_holds_station station_keeping.sh station_arm5)
# A mixed team (2 BlueROV2 Heavy, 2 six-thruster standard frames, load shares by payload
# capability) on the paper's route meets the paper's claims.
uvms_process_test(scenario paper_4uvms_mixed_team_meets_the_paper_claims mixed_claims.sh paper_4uvms_mixed)
