# uvms_acomms_channel: the acoustic channel between the modems (docs/COMMS.md) as a pure,
# seeded model: Eigen and uvms_common only; no LCM, no clock, no files. uvms_acomms
# (plant_sim) puts it on the bus.
add_library(uvms_acomms_channel STATIC src/channel.cc src/frame_codec.cc)
target_include_directories(uvms_acomms_channel PUBLIC include)
target_link_libraries(uvms_acomms_channel PUBLIC uvms_common Eigen3::Eigen)
target_compile_features(uvms_acomms_channel PUBLIC cxx_std_17)
