# A controller of your own in C++, built against the installed project (docs/PLUGIN.md):
#   cmake --install build --prefix /opt/uvms
#   cmake -S examples/cpp_controller -B /tmp/sk -DCMAKE_PREFIX_PATH=/opt/uvms
#   cmake --build /tmp/sk
cmake_minimum_required(VERSION 3.16)
project(uvms_station_keeper LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(uvms_coop 0.1 REQUIRED)

add_executable(uvms_station_keeper station_keeper.cc)
target_link_libraries(uvms_station_keeper PRIVATE
  uvms_coop::uvms_bus uvms_coop::uvms_config uvms_coop::uvms_ctrl_core)
