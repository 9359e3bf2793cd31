# Tests of the tools (label `tools`). LCM ports used here: 17720-17723 (test_cmd_player.cc).
include(GoogleTest)

# uvms_cmd_script: CSV parsing, zero-order hold, errors with file:line; LCM log reading.
add_executable(test_cmd_script test_cmd_script.cc)
target_link_libraries(test_cmd_script PRIVATE uvms_cmd_script GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_cmd_script TEST_PREFIX "tools." PROPERTIES LABELS tools TIMEOUT 60)

# uvms_cmd_player end to end: the real binary against a LockstepServer over UDP multicast.
add_executable(test_cmd_player test_cmd_player.cc)
target_link_libraries(test_cmd_player PRIVATE uvms_bus GTest::gtest GTest::gtest_main)
target_compile_definitions(test_cmd_player PRIVATE
                           UVMS_CMD_PLAYER_PATH="$<TARGET_FILE:uvms_cmd_player>")
add_dependencies(test_cmd_player uvms_cmd_player)
gtest_discover_tests(test_cmd_player TEST_PREFIX "tools." PROPERTIES LABELS tools TIMEOUT 60)
