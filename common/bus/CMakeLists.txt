# uvms_bus: the only code that includes the generated lcmtypes (besides the mains and tools):
# channel names, LCM URL checks, the lockstep protocol, message validation (validate.h).
add_library(uvms_bus STATIC
  src/channels.cc
  src/kernel_filter.cc
  src/lcm_open.cc
  src/link_faults.cc
  src/lockstep_server.cc
  src/lockstep_client.cc
  src/udpm_receiver.cc
  src/sensor_messages.cc
  src/validate.cc)
target_include_directories(uvms_bus PUBLIC include)
target_link_libraries(uvms_bus PUBLIC uvms_lcmtypes uvms_common PkgConfig::LCM Threads::Threads)
