# Tools: one block per tool. Python and shell tools (icd.py, lcm_spy.sh) need no build.

# uvms_cmd_player: plays <V>_CMD in lockstep in place of the controllers (CSV script or LCM
# log; format in `uvms_cmd_player --help`). The parsing is its own library, unit-tested
# without LCM processes (test/tools/).
add_library(uvms_cmd_script STATIC cmd_script.cc)
target_include_directories(uvms_cmd_script PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvms_cmd_script PUBLIC uvms_bus uvms_lcmtypes PkgConfig::LCM)
add_executable(uvms_cmd_player uvms_cmd_player.cc)
target_link_libraries(uvms_cmd_player PRIVATE uvms_cmd_script uvms_bus)
