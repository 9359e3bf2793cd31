# End-to-end regression through the real processes on loopback (label scenario).
# uvms_scenario_test(NAME SCRIPT [SERIAL] [LABEL L] [ARGS...]): SCRIPT SOURCE BUILD TMP ARGS...,
# TMP its own directory (named after NAME); the test is L.NAME with label L (default scenario;
# other directories of test/ call this function too, e.g. with LABEL faults).
# SERIAL: the test times messages on the wire (lcm-logplayer pacing, real-time latency), so it
# runs alone: under `ctest -j` a descheduled receiver can overflow its UDP socket buffer.
function(uvms_scenario_test name script)
  cmake_parse_arguments(PARSE_ARGV 2 opt "SERIAL" "LABEL" "")
  if(NOT opt_LABEL)
    set(opt_LABEL scenario)
  endif()
  add_test(NAME ${opt_LABEL}.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/${name} ${opt_UNPARSED_ARGUMENTS})
  set_tests_properties(${opt_LABEL}.${name} PROPERTIES LABELS ${opt_LABEL} TIMEOUT 300)
  if(opt_SERIAL)
    set_tests_properties(${opt_LABEL}.${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

uvms_scenario_test(two_lockstep_runs_give_identical_truth determinism.sh)
uvms_scenario_test(logplayer_replay_into_a_fresh_follower_gives_the_same_commands replay.sh SERIAL)
uvms_scenario_test(disturbance_observer_matches_the_current_drag current_observer.sh)
uvms_scenario_test(realtime_speed1_latency_median_under_5ms realtime_latency.sh SERIAL)
uvms_scenario_test(paper_4uvms_meets_the_paper_claims goal_claims.sh paper_4uvms)
uvms_scenario_test(team_2uvms_meets_the_paper_claims goal_claims.sh team_2uvms)
