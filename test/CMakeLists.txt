# Tests, by ctest label: math, bus, config, control, physics, scenario, faults.
# LCM ports: every test that uses UDP multicast has its own port (17700-17799) so that
# `ctest -j` never mixes two tests on one group and port (DESIGN section 6).
# faults_*: reliability (docs/RELIABILITY.md); they reuse uvms_scenario_test of scenario/ and
# use UDP ports 17830-17859.
foreach(dir math bus config control physics_unit physics_world physics scenario tools
        faults_input faults_hosts)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
