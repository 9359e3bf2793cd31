# uvms_common: Eigen-only math shared by the plant and the controllers (rotations, Euler-rate
# Jacobians, grasp Jacobians, the paper's orientation error, UVMS kinematics).
# No LCM, no Bullet, no files, no clock, no globals.
add_library(uvms_common STATIC
  src/rotation.cc
  src/euler_jacobian.cc
  src/grasp.cc
  src/orientation_error.cc
  src/uvms_kinematics.cc
  src/placement.cc
)
target_include_directories(uvms_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_common PUBLIC Eigen3::Eigen)
target_compile_features(uvms_common PUBLIC cxx_std_17)
