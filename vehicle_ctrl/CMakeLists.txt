# uvms_ctrl_core: the controller laws as Eigen-only classes with explicit state and
# Step(inputs, dt) -> outputs. No LCM, no files, no clock, no globals (docs/CONTROL.md).
add_library(uvms_ctrl_core STATIC
  src/navigation_function.cc
  src/prescribed_performance_estimator.cc
  src/thruster_allocation.cc
  src/momentum_observer.cc
  src/impedance_controller.cc
  src/vehicle_disturbance_observer.cc
)
target_include_directories(uvms_ctrl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_ctrl_core PUBLIC uvms_common Eigen3::Eigen)
target_compile_features(uvms_ctrl_core PUBLIC cxx_std_17)

# uvms_vehicle_controller: one vehicle's controller (the laws wired together) and its config
# loader (which reads the scenario file).
add_library(uvms_vehicle_controller STATIC
  src/controller_config.cc
  src/uvms_controller.cc
)
target_include_directories(uvms_vehicle_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_vehicle_controller PUBLIC uvms_ctrl_core uvms_config uvms_bus_defaults uvms_acomms_channel)

# uvms_ctrl: the process (LCM front end).
add_executable(uvms_ctrl src/ctrl_main.cc)
target_link_libraries(uvms_ctrl PRIVATE uvms_vehicle_controller uvms_bus)

add_subdirectory(nav)  # uvms_nav_filter: the onboard navigation filter (vehicle_ctrl/nav)

# uvms_nav: one vehicle's onboard navigation computer (the raw sensor buses -> <V>_NAV).
add_executable(uvms_nav src/nav_main.cc)
target_link_libraries(uvms_nav PRIVATE uvms_nav_filter uvms_config uvms_bus)
