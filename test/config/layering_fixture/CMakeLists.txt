# A miniature of the project's layout for the layering check (cmake/check_layering.cmake):
# plant_sim/fx_plant -> common/fx_common, and with -DFX_BAD=ON common/fx_common -> tools/fx_tool,
# a tools target reached through a common one. Configured by the ctests of test/config.
cmake_minimum_required(VERSION 3.16)
project(layering_fixture NONE)
list(APPEND CMAKE_MODULE_PATH ${UVMS_CMAKE_DIR})
option(FX_BAD "common/fx_common links tools/fx_tool" OFF)
add_subdirectory(tools)
add_subdirectory(common)
add_subdirectory(plant_sim)
include(check_layering)
uvms_check_layering(PRODUCT_DIRS plant_sim FORBIDDEN_DIRS tools)
