# uvms_ctrl_core: the controller laws as Eigen-only classes with explicit state and
# Step(inputs, dt) -> outputs. No LCM, no files, no clock, no globals (DESIGN section 2).
add_library(uvms_ctrl_core STATIC
  src/navigation_function.cc
  src/prescribed_performance_estimator.cc
)
target_include_directories(uvms_ctrl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_ctrl_core PUBLIC Eigen3::Eigen)
target_compile_features(uvms_ctrl_core PUBLIC cxx_std_17)
