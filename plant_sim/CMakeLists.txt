# uvms_plant_core: the plant's pure-physics library (hydrodynamics as pure functions, current
# models, thrusters). Eigen and uvms_common only: no Bullet, no LCM, no files, no clock, no globals.
# Bullet-based sources and the uvms_plant executable are added by the lead.
add_library(uvms_plant_core STATIC
  src/hydrodynamics.cc
  src/current_model.cc
  src/thrusters.cc
)
target_include_directories(uvms_plant_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_plant_core PUBLIC uvms_common Eigen3::Eigen)
target_compile_features(uvms_plant_core PUBLIC cxx_std_17)

# uvms_world: OctoMap world and its Bullet collision shape.
include(${CMAKE_CURRENT_SOURCE_DIR}/world.cmake)

# uvms_plant_sensors: the raw sensor models (IMU, DVL, depth, AHRS, USBL, F/T bias drift),
# each seeded and pure (docs/NAVIGATION.md "Sensor models"). Eigen and uvms_common only: the
# DVL's rays come from an injected function (sensors/world_ray_cast.h binds World::CastRay).
add_library(uvms_plant_sensors STATIC
  src/sensors/imu_model.cc
  src/sensors/dvl_model.cc
  src/sensors/depth_model.cc
  src/sensors/ahrs_model.cc
  src/sensors/usbl_model.cc
  src/sensors/ft_drift.cc
)
target_include_directories(uvms_plant_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_plant_sensors PUBLIC uvms_common Eigen3::Eigen)
target_compile_features(uvms_plant_sensors PUBLIC cxx_std_17)

# uvms_plant_sim: the Bullet plant (multibodies, grasps, sensors) and its config loader.
add_library(uvms_plant_sim STATIC
  src/plant_config.cc
  src/truth_perturbation.cc
  src/plant.cc
  src/plant_impl.cc
  src/plant_build.cc
  src/plant_step.cc
  src/plant_readings.cc
  src/grasp_solver.cc
  src/arm_dynamics.cc
  src/cover_spheres.cc
  src/raw_sensor_suite.cc
)
target_include_directories(uvms_plant_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uvms_plant_sim PUBLIC uvms_plant_core uvms_plant_sensors uvms_world
                      uvms_common uvms_config uvms_bus_defaults uvms_bullet)

add_executable(uvms_plant src/plant_main.cc)
target_link_libraries(uvms_plant PRIVATE uvms_plant_sim uvms_bus uvms_replay)

# uvms_acomms: the acoustic channel between the vehicles' modems as a lockstep client (the
# water between the modems; docs/COMMS.md).
add_executable(uvms_acomms src/acomms_main.cc)
target_link_libraries(uvms_acomms PRIVATE uvms_acomms_channel uvms_config uvms_bus)
