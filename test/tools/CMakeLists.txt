# Tests of the tools (label `tools`). LCM ports used here: 17720-17723 (test_cmd_player.cc),
# 17724 (test_logger.cc).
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

# uvms_logger end to end: the real binary records a bus on loopback multicast, without the
# start-up self-test channels (LCM_SELF_TEST, UVMS_SELFTEST_*).
add_executable(test_logger test_logger.cc)
target_link_libraries(test_logger PRIVATE uvms_bus PkgConfig::LCM GTest::gtest GTest::gtest_main)
target_compile_definitions(test_logger PRIVATE UVMS_LOGGER_PATH="$<TARGET_FILE:uvms_logger>")
add_dependencies(test_logger uvms_logger)
gtest_discover_tests(test_logger TEST_PREFIX "tools." PROPERTIES LABELS tools TIMEOUT 60)

# uvms_log2csv end to end: the real binary on small logs written with lcm::LogFile (no network).
add_executable(test_log2csv test_log2csv.cc)
target_link_libraries(test_log2csv PRIVATE uvms_lcmtypes PkgConfig::LCM GTest::gtest GTest::gtest_main)
target_compile_definitions(test_log2csv PRIVATE UVMS_LOG2CSV_PATH="$<TARGET_FILE:uvms_log2csv>")
add_dependencies(test_log2csv uvms_log2csv)
gtest_discover_tests(test_log2csv TEST_PREFIX "tools." PROPERTIES LABELS tools TIMEOUT 60)

# uvms_summary.py and uvms_plots.py (Debian python3 + numpy + PyYAML + matplotlib): the
# merged config from uvms_plant --print-config, rotation helpers, FK against the C++ value, the figures of a tiny
# synthetic run; the plots of a synthetic run.
add_test(NAME tools.uvms_summary_self_test
         COMMAND ${UVMS_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/uvms_summary.py --self-test
                 --plant $<TARGET_FILE:uvms_plant>)
add_test(NAME tools.uvms_plots_self_test
         COMMAND ${UVMS_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/uvms_plots.py --self-test)
set_tests_properties(tools.uvms_summary_self_test tools.uvms_plots_self_test PROPERTIES
                     LABELS tools TIMEOUT 120
                     ENVIRONMENT "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")

# uvms_render: the scene model (render_scene.h) and the edge smoothing (render_video.h) as
# libraries, and the real binary end to end on synthetic logs (320x180 MP4 read back with
# OpenCV; same input, same bytes; bad inputs exit 2; --live on port 17730).
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
add_executable(test_render test_render.cc)
target_link_libraries(test_render PRIVATE uvms_render_scene uvms_render_video uvms_lcmtypes
                      PkgConfig::LCM opencv_core opencv_imgproc opencv_videoio GTest::gtest GTest::gtest_main)
target_compile_definitions(test_render PRIVATE UVMS_RENDER_PATH="$<TARGET_FILE:uvms_render>"
                           UVMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_render uvms_render)
gtest_discover_tests(test_render TEST_PREFIX "tools." PROPERTIES LABELS tools TIMEOUT 120)

# uvms::progress: the progress lines of the renderer, the exports and the plant.
add_executable(test_progress test_progress.cc)
target_link_libraries(test_progress PRIVATE uvms_common GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_progress TEST_PREFIX "tools." PROPERTIES LABELS tools TIMEOUT 60)

# tools/uvms_batch (run_scenario.sh --sched batch): SCHED_BATCH, the slice, exit codes, errors.
add_test(NAME tools.uvms_batch_runs_the_command_as_a_batch_process
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/uvms_batch_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(tools.uvms_batch_runs_the_command_as_a_batch_process PROPERTIES LABELS tools TIMEOUT 30)
