# uvms_config: scenario files (YAML with `include:`), typed access with errors that name the
# file, the line and the key; the models shared by the plant and the controllers (models.h);
# the raw sensor specs (sensor_config.h).
add_library(uvms_config STATIC src/config.cc src/models.cc src/sensor_config.cc)
target_include_directories(uvms_config PUBLIC include)
target_link_libraries(uvms_config PUBLIC Eigen3::Eigen uvms_common PRIVATE yaml-cpp)
