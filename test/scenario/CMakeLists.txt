# End-to-end regression through the real processes on loopback (label scenario).
# uvms_scenario_test(NAME SCRIPT [SERIAL] [ARGS...]): SCRIPT SOURCE BUILD TMP ARGS..., TMP its own
# directory (named after NAME).
# SERIAL: the test times messages on the wire (lcm-logplayer pacing, real-time latency), so it
# runs alone: under `ctest -j` a descheduled receiver can overflow its UDP socket buffer.
function(uvms_scenario_test name script)
  set(extra ${ARGN})
  list(REMOVE_ITEM extra SERIAL)
  add_test(NAME scenario.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/${name} ${extra})
  set_tests_properties(scenario.${name} PROPERTIES LABELS scenario TIMEOUT 300)
  if("SERIAL" IN_LIST ARGN)
    set_tests_properties(scenario.${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

uvms_scenario_test(two_lockstep_runs_give_identical_truth determinism.sh)
uvms_scenario_test(logplayer_replay_into_a_fresh_follower_gives_the_same_commands replay.sh SERIAL)
uvms_scenario_test(disturbance_observer_matches_the_current_drag current_observer.sh)
uvms_scenario_test(realtime_speed1_latency_median_under_5ms realtime_latency.sh SERIAL)
uvms_scenario_test(paper_4uvms_meets_the_paper_claims goal_claims.sh paper_4uvms)
uvms_scenario_test(team_2uvms_meets_the_paper_claims goal_claims.sh team_2uvms)
