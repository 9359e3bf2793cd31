# Tests, by ctest label: math, bus, config, control, physics, scenario, tools, faults, security,
# campaign, ecosystem.
# LCM ports: every test that uses UDP multicast has its own port (17700-17799; faults 17800-17859
# and 17920-17949; campaign 17860-17899, one per sample; security 17900-17919; ecosystem
# 17950-17959)
# so that `ctest -j` never mixes two tests on one group and port (README, "Build and test").

# End-to-end tests through the real processes on loopback (labels scenario, faults).
# uvms_process_test(LABEL NAME SCRIPT [SERIAL] [TIMEOUT S] [ENV VAR=VALUE...] [ARGS...]) runs
# SCRIPT SOURCE BUILD TMP ARGS..., TMP its own directory (named after NAME), as test LABEL.NAME.
# SCRIPT is relative to the calling directory. SERIAL: the test times messages on the wire
# (lcm-logplayer pacing, real-time latency), so it runs alone: under `ctest -j` a descheduled
# receiver can overflow its UDP socket buffer. ENV: environment of the script (and so of every
# process it starts). TIMEOUT: seconds (default 300).
function(uvms_process_test label name script)
  cmake_parse_arguments(PT "SERIAL" "TIMEOUT" "ENV" ${ARGN})
  if(NOT PT_TIMEOUT)
    set(PT_TIMEOUT 300)
  endif()
  add_test(NAME ${label}.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/${name} ${PT_UNPARSED_ARGUMENTS})
  set_tests_properties(${label}.${name} PROPERTIES LABELS ${label} TIMEOUT ${PT_TIMEOUT})
  if(PT_SERIAL)
    set_tests_properties(${label}.${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
  if(PT_ENV)
    set_tests_properties(${label}.${name} PROPERTIES ENVIRONMENT "${PT_ENV}")
  endif()
endfunction()

foreach(dir math bus config control physics_unit physics_world physics nav comms scenario tools faults
        faults_input faults_hosts security campaign ecosystem)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
