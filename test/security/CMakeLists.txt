# The authenticated bus (label security; docs/SECURITY.md). LCM ports 17900-17919.
include(GoogleTest)
add_executable(test_auth test_auth.cc)
target_link_libraries(test_auth PRIVATE uvms_bus GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_auth TEST_PREFIX "security." PROPERTIES LABELS security TIMEOUT 60)

# The intruder of the process tests: forged <V>_CMD and SIM_TICK, replays of a recording.
add_executable(uvms_bus_inject uvms_bus_inject.cc)
target_link_libraries(uvms_bus_inject PRIVATE uvms_replay uvms_bus uvms_lcmtypes PkgConfig::LCM)

# Through the real processes (uvms_process_test is in test/CMakeLists.txt).
# Forgers on the same host: a wrong key, no trailer, a key holder on another's channel (17900-17902).
uvms_process_test(security forged_cmd_and_tick_same_host_rejected_truth_identical forged_same_host.sh
                  TIMEOUT 120)
# A replayed recording of the run's own genuine commands and ticks, on a lossy bus (17903-17904).
uvms_process_test(security replayed_recording_rejected_lossy_bus_truth_identical replay_rejected.sh
                  TIMEOUT 120)
# Key files group/other readable, too short or missing: every process and run_scenario.sh exit 2
# naming the file and the fix.
uvms_process_test(security bad_key_files_refused_with_the_fix key_file_errors.sh TIMEOUT 60)
# Forgers on another host (network namespaces, scripts/run_netns.sh): authenticated, and the
# source allowlist without a key (17910-17912). Needs root, skipped (77) without it.
uvms_process_test(security netns_forged_cmd_and_tick_rejected_truth_identical netns_forged.sh
                  TIMEOUT 180)
set_tests_properties(security.netns_forged_cmd_and_tick_rejected_truth_identical PROPERTIES
                     SKIP_RETURN_CODE 77)
# The tools read logs with and without trailers: log2csv, plots, summary, --commands-from
# (17915-17918).
uvms_process_test(security tools_read_logs_with_and_without_trailers tools_read_signed_logs.sh
                  TIMEOUT 120)
