# uvms_nav_filter: the onboard navigation filter (error-state EKF on IMU, DVL, depth, AHRS,
# USBL samples). Eigen and uvms_common only: no LCM, no files, no clock, no globals.
add_library(uvms_nav_filter STATIC
  src/nav_filter_config.cc
  src/nav_filter.cc
)
target_include_directories(uvms_nav_filter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_nav_filter PUBLIC uvms_common Eigen3::Eigen)
target_compile_features(uvms_nav_filter PUBLIC cxx_std_17)
