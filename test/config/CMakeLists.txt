include(GoogleTest)
add_executable(test_config test_config.cc)
target_link_libraries(test_config PRIVATE uvms_config GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_config TEST_PREFIX "config." PROPERTIES LABELS config)
