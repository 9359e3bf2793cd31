# Tests, by ctest label: math, bus, config, control, physics, scenario.
# LCM ports: every test that uses UDP multicast has its own port (17700-17799) so that
# `ctest -j` never mixes two tests on one group and port (DESIGN section 6).
foreach(dir math bus config control physics_unit physics_world physics scenario tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
