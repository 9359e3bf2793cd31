# uvms_replay: recorded runs read back, for the plant and the tools alike: the strict LCM log
# reader (log_reader.h) and the <V>_CMD replay by tick (logged_commands.h) behind the
# command-source interface. No network, no clock. uvms_plant links it for --commands-from,
# uvms_cmd_player for --log, the other tools for the reader; it links nothing under tools/.
add_library(uvms_replay STATIC
  src/log_reader.cc
  src/logged_commands.cc)
target_include_directories(uvms_replay PUBLIC include)
target_link_libraries(uvms_replay PUBLIC uvms_lcmtypes uvms_bus)
