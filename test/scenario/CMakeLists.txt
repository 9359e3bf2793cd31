# End-to-end regression through the real processes on loopback (label scenario).
add_test(NAME scenario.two_lockstep_runs_give_identical_truth
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/determinism.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/determinism)
set_tests_properties(scenario.two_lockstep_runs_give_identical_truth PROPERTIES LABELS scenario
                     TIMEOUT 300)
add_test(NAME scenario.logplayer_replay_into_a_fresh_follower_gives_the_same_commands
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/replay)
set_tests_properties(scenario.logplayer_replay_into_a_fresh_follower_gives_the_same_commands
                     PROPERTIES LABELS scenario TIMEOUT 300)
add_test(NAME scenario.disturbance_observer_matches_the_current_drag
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/current_observer.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/current_observer)
set_tests_properties(scenario.disturbance_observer_matches_the_current_drag PROPERTIES LABELS scenario
                     TIMEOUT 300)
add_test(NAME scenario.realtime_speed1_latency_median_under_5ms
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/realtime_latency.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/realtime_latency)
set_tests_properties(scenario.realtime_speed1_latency_median_under_5ms PROPERTIES LABELS scenario
                     TIMEOUT 300)
