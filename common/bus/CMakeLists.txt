# uvms_bus: the code that includes the generated lcmtypes (besides uvms_replay and tools; the
# mains under plant_sim/ and vehicle_ctrl/ get them through uvms/bus/*.h only, checked by
# cmake/check_generated_includes.cmake): channel names, LCM URL checks, the lockstep protocol,
# message validation (validate.h) and every message built or read by the mains (*_messages.h,
# events.h).
# uvms_bus_defaults: the protocol's default timeouts (lockstep_defaults.h), header only and
# without LCM, for the plant's and the controllers' config loaders as well.
add_library(uvms_bus_defaults INTERFACE)
target_include_directories(uvms_bus_defaults INTERFACE defaults/include)

add_library(uvms_bus STATIC
  src/auth.cc
  src/channels.cc
  src/command_messages.cc
  src/ctrl_messages.cc
  src/events.cc
  src/kernel_filter.cc
  src/host_sockets.cc
  src/lcm_open.cc
  src/link_faults.cc
  src/modem_messages.cc
  src/nav_messages.cc
  src/plant_messages.cc
  src/lockstep_server.cc
  src/lockstep_client.cc
  src/udpm_receiver.cc
  src/process_args.cc
  src/tick_watchdog.cc
  src/sensor_messages.cc
  src/validate.cc)
target_include_directories(uvms_bus PUBLIC include)
target_link_libraries(uvms_bus PUBLIC uvms_bus_defaults uvms_lcmtypes uvms_common PkgConfig::LCM Threads::Threads
                      PkgConfig::NETTLE)
