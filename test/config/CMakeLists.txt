include(GoogleTest)
add_executable(test_config test_config.cc)
target_link_libraries(test_config PRIVATE uvms_config GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_config TEST_PREFIX "config." PROPERTIES LABELS config)

# uvms_plant refuses bad scenarios with exit code 2, naming file, key and what is expected.
add_test(NAME config.plant_refuses_bad_scenarios
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plant_bad_config.sh $<TARGET_FILE:uvms_plant>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_configs)
set_tests_properties(config.plant_refuses_bad_scenarios PROPERTIES LABELS config TIMEOUT 120)

# The layering check of the top-level CMakeLists.txt (cmake/check_layering.cmake) on a
# miniature layout: it passes as is, and fails naming the link path when a target under
# plant_sim/ reaches a tools/ target through common/.
foreach(case ok bad)
  if(case STREQUAL "bad")
    set(fx_bad ON)
  else()
    set(fx_bad OFF)
  endif()
  add_test(NAME config.layering_check_${case}
           COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering_fixture
                   -B ${CMAKE_CURRENT_BINARY_DIR}/layering_${case}
                   -DUVMS_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake -DFX_BAD=${fx_bad})
  set_tests_properties(config.layering_check_${case} PROPERTIES LABELS config TIMEOUT 60)
endforeach()
set_tests_properties(config.layering_check_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "Layering: target 'fx_plant_lib'")

# Truth and belief apart: no controller or navigation process reads a key the plant reads for
# its truth (outside geometry and mission), and a controller given only the belief runs.
add_test(NAME config.truth_belief_apart
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/truth_belief.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/truth_belief)
set_tests_properties(config.truth_belief_apart PROPERTIES LABELS config TIMEOUT 300)
