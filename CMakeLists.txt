cmake_minimum_required(VERSION 3.16)
project(uvms_coop LANGUAGES C CXX VERSION 0.1.0)

# Release by default: the plant and controllers are meant to run faster than real time.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings on for our code; the build must stay warning-free.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
option(UVMS_WERROR "Treat warnings as errors" ON)
if(UVMS_WERROR)
  add_compile_options(-Werror)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# ---- dependencies, found the ordinary way --------------------------------------------
find_package(PkgConfig REQUIRED)
# Debian's LCM 1.3.1 ships no CMake package: pkg-config it is (needs libglib2.0-dev).
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
# The authenticated bus (common/bus auth.h): HMAC-SHA256 from Nettle (nettle-dev; pkg-config).
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle>=3.4)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(yaml-cpp REQUIRED)
# Bullet in double precision (Debian's bullet-float64.pc defines BT_USE_DOUBLE_PRECISION);
# uvms_bullet adds the define explicitly to every target that sees Bullet.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
add_library(uvms_bullet INTERFACE)
target_link_libraries(uvms_bullet INTERFACE PkgConfig::BULLET)
target_compile_definitions(uvms_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
find_package(octomap REQUIRED)
find_package(Java COMPONENTS Development)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
# Debian's python3 (with python3-matplotlib, python3-yaml) for docs checks and plots.
find_program(UVMS_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

enable_testing()

# ---- the fuzz build (scripts/run_fuzz.sh): clang, libFuzzer + ASan, only what the targets need
option(UVMS_FUZZ "Build only the fuzz targets of test/fuzz (clang; scripts/run_fuzz.sh)" OFF)
if(UVMS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
  add_subdirectory(lcmtypes)
  add_subdirectory(common)
  add_subdirectory(common/bus)
  add_subdirectory(common/config)
  add_subdirectory(common/acomms)
  add_subdirectory(vehicle_ctrl)
  add_subdirectory(test/fuzz)
  return()
endif()

# ---- the project -----------------------------------------------------------------------
add_subdirectory(lcmtypes)      # uvms_lcmtypes (C++ headers), uvms_types.jar
add_subdirectory(common)        # uvms_common: Eigen-only math and kinematics
add_subdirectory(common/bus)    # uvms_bus: message conversion, lockstep protocol, URL checks
add_subdirectory(common/config) # uvms_config: YAML scenarios with includes and precise errors
add_subdirectory(common/replay) # uvms_replay: LCM logs read back, <V>_CMD replay by tick
add_subdirectory(common/acomms) # uvms_acomms_channel: the acoustic channel model (docs/COMMS.md)
foreach(dir plant_sim vehicle_ctrl tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# Dependencies point one way: nothing under plant_sim/ or vehicle_ctrl/ links a tools target
# (cmake/check_layering.cmake; the configuration fails naming the link path otherwise).
include(check_layering)
uvms_check_layering(PRODUCT_DIRS plant_sim vehicle_ctrl FORBIDDEN_DIRS tools)
# Only common/bus includes the generated LCM headers (uvms/*_t.hpp): nothing under plant_sim/,
# vehicle_ctrl/, tools/, bench/ or the rest of common/ outside test/ does
# (cmake/check_generated_includes.cmake; the configuration fails naming the file and line). The ctest
# bus.mains_include_no_generated_headers repeats the scan without a reconfiguration.
include(check_generated_includes)
uvms_check_generated_includes(DIRS ${UVMS_GENERATED_INCLUDE_CHECK_DIRS})
add_subdirectory(test)
# cmake --install: libraries, headers, executables, bus types and the CMake package uvms_coop.
include(uvms_install)
# Benchmarks (not tests): build/bench/uvms_bench_plant, see docs/PERFORMANCE.md.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
