include(GoogleTest)
foreach(t test_lockstep test_lcm_open test_kernel_filter test_udpm_receiver
          test_raw_sensor_messages test_raw_sensor_sync test_bus_messages test_fits)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE uvms_bus GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${t} TEST_PREFIX "bus." PROPERTIES LABELS bus TIMEOUT 60)
endforeach()

# docs/ICD.md and the .lcm files must agree (field names, types, dimensions, comments).
add_test(NAME bus.icd_matches_lcmtypes
         COMMAND ${UVMS_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/icd.py --check
                 --icd ${PROJECT_SOURCE_DIR}/docs/ICD.md ${UVMS_LCM_FILES})
set_tests_properties(bus.icd_matches_lcmtypes PROPERTIES LABELS bus)
# The checker must be able to fail: a deliberately altered copy of ICD.md must be refused.
add_test(NAME bus.icd_check_detects_drift
         COMMAND ${UVMS_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/icd.py --self-test
                 --icd ${PROJECT_SOURCE_DIR}/docs/ICD.md ${UVMS_LCM_FILES})
set_tests_properties(bus.icd_check_detects_drift PROPERTIES LABELS bus)

# lcm-gen accepts every .lcm file on its own (C, C++, Java, Python back ends).
add_test(NAME bus.lcm_gen_accepts_every_type
         COMMAND ${CMAKE_COMMAND} -DLCM_GEN=${LCM_GEN} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/lcmgen_check
                 "-DFILES=${UVMS_LCM_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/lcm_gen_check.cmake)
set_tests_properties(bus.lcm_gen_accepts_every_type PROPERTIES LABELS bus)

# tools/lcm_spy.sh finds java, lcm.jar and the project's types jar.
add_test(NAME bus.lcm_spy_finds_jar
         COMMAND ${PROJECT_SOURCE_DIR}/tools/lcm_spy.sh --check --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(bus.lcm_spy_finds_jar PROPERTIES LABELS bus)

# Only common/bus includes the generated LCM headers: no source under plant_sim/ or
# vehicle_ctrl/ (tests excepted) does (cmake/check_generated_includes.cmake, also run at
# configure time).
add_test(NAME bus.mains_include_no_generated_headers
         COMMAND ${CMAKE_COMMAND} -DUVMS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_generated_includes.cmake)
set_tests_properties(bus.mains_include_no_generated_headers PROPERTIES LABELS "bus;config")
# The check must be able to fail: a tree whose plant main includes truth_t.hpp is refused,
# naming the file and line; the same include in a test/ directory is allowed.
set(_fixture ${CMAKE_CURRENT_BINARY_DIR}/generated_include_fixture)
file(WRITE ${_fixture}/plant_sim/src/bad_main.cc
     "// fixture of bus.generated_include_check_detects_violation\n#include <string>\n#include \"uvms/truth_t.hpp\"\n")
file(WRITE ${_fixture}/vehicle_ctrl/test/allowed_test.cc "#include \"uvms/nav_t.hpp\"\n")
file(WRITE ${_fixture}/vehicle_ctrl/src/clean.cc "#include \"uvms/bus/ctrl_messages.h\"\n")
add_test(NAME bus.generated_include_check_detects_violation
         COMMAND ${CMAKE_COMMAND} -DUVMS_SOURCE_DIR=${_fixture}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_generated_includes.cmake)
set_tests_properties(bus.generated_include_check_detects_violation PROPERTIES LABELS "bus;config"
  PASS_REGULAR_EXPRESSION "plant_sim/src/bad_main.cc:3: #include \"uvms/truth_t.hpp\""
  FAIL_REGULAR_EXPRESSION "allowed_test|clean.cc")

# The generated Fits<T> (lcmtypes/gen_fits.py) on test-only types with nested structs and other
# constructs the bus types do not use yet, headers generated here like lcmtypes/ does.
set(fitsnest_dir ${CMAKE_CURRENT_BINARY_DIR}/fits_nested/include)
set(fitsnest_lcm ${CMAKE_CURRENT_SOURCE_DIR}/fits_nested/fitsnest.lcm)
set(fitsnest_hpp ${fitsnest_dir}/fitsnest/inner_t.hpp ${fitsnest_dir}/fitsnest/outer_t.hpp
                 ${fitsnest_dir}/fitsnest/uvms_fits.hpp ${fitsnest_dir}/fitsnest/uvms_fits_samples.hpp)
add_custom_command(
  OUTPUT ${fitsnest_hpp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fitsnest_dir}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${fitsnest_dir} ${fitsnest_lcm}
  COMMAND ${UVMS_PYTHON3} ${PROJECT_SOURCE_DIR}/lcmtypes/gen_fits.py --out-dir ${fitsnest_dir}
          --package fitsnest ${fitsnest_lcm}
  DEPENDS ${fitsnest_lcm} ${PROJECT_SOURCE_DIR}/lcmtypes/gen_fits.py
          ${PROJECT_SOURCE_DIR}/lcmtypes/lcm_parse.py
  COMMENT "lcm-gen + gen_fits.py: test types fitsnest"
  VERBATIM)
add_executable(test_fits_nested test_fits_nested.cc ${fitsnest_hpp})
target_include_directories(test_fits_nested SYSTEM PRIVATE ${fitsnest_dir})
target_link_libraries(test_fits_nested PRIVATE uvms_bus GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_fits_nested TEST_PREFIX "bus." PROPERTIES LABELS bus TIMEOUT 60)
