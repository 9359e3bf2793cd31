include(GoogleTest)
add_executable(test_config test_config.cc)
target_link_libraries(test_config PRIVATE uvms_config GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_config TEST_PREFIX "config." PROPERTIES LABELS config)

# uvms_plant refuses bad scenarios with exit code 2, naming file, key and what is expected.
add_test(NAME config.plant_refuses_bad_scenarios
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plant_bad_config.sh $<TARGET_FILE:uvms_plant>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_configs)
set_tests_properties(config.plant_refuses_bad_scenarios PROPERTIES LABELS config TIMEOUT 120)
