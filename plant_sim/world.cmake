# uvms_world: the plant's obstacle world (OctoMap OcTree rasterised from spheres, boxes and a
# seabed, or loaded from a .bt; exact clearance queries; altimeter ray) and the collision
# geometry the plant gives Bullet (world_bullet.h). No LCM, no clock.
#
# include()d from plant_sim/CMakeLists.txt. Finds its own packages when the includer has not:
#   octomap      CMake config /usr/share/octomap/octomap-config.cmake   -> target octomap
#                (links octomath)
#   dynamicEDT3D CMake config /usr/share/dynamicEDT3D/dynamicEDT3DConfig.cmake
#                -> target dynamicedt3d (used by the distance cross-check test)
#   Bullet       pkg-config bullet-float64 (defines BT_USE_DOUBLE_PRECISION)
#                -> target PkgConfig::BULLET
# Every target that links uvms_world compiles with BT_USE_DOUBLE_PRECISION.

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()
if(NOT TARGET octomap)
  find_package(octomap REQUIRED)
endif()
if(NOT TARGET dynamicedt3d)
  find_package(dynamicEDT3D REQUIRED)
endif()
if(NOT TARGET PkgConfig::BULLET)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
endif()

add_library(uvms_world STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/world.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/world_bullet.cc
)
target_include_directories(uvms_world PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(uvms_world PUBLIC Eigen3::Eigen octomap dynamicedt3d PkgConfig::BULLET)
# pkg-config's Cflags already carry it; say it explicitly so it can never be lost.
target_compile_definitions(uvms_world PUBLIC BT_USE_DOUBLE_PRECISION)
target_compile_features(uvms_world PUBLIC cxx_std_17)
