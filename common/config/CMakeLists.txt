# uvms_config: scenario files (YAML with `include:`), typed access with errors that name the
# file, the line and the key. Used by the plant, the controllers and the tools.
add_library(uvms_config STATIC src/config.cc)
target_include_directories(uvms_config PUBLIC include)
target_link_libraries(uvms_config PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
