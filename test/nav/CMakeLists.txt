# Navigation tests (ctest label "nav"). Run with: ctest -L nav

# ---- raw sensor models (plant_sim/sensors) and their config loader (sensor_config.h) ------
# Each test is one executable, listed here; the navigation filter's tests have their own block.
set(UVMS_NAV_SENSOR_TESTS
  sensor_imu_test
  sensor_dvl_test
  sensor_depth_ahrs_test
  sensor_usbl_test
  sensor_ft_drift_test
  sensor_config_test
  sensor_dvl_world_test
)
foreach(name ${UVMS_NAV_SENSOR_TESTS})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE uvms_plant_sensors GTest::gtest GTest::gtest_main)
  add_test(NAME nav.${name} COMMAND ${name})
  set_tests_properties(nav.${name} PROPERTIES LABELS nav TIMEOUT 60)
endforeach()
target_link_libraries(sensor_config_test PRIVATE uvms_config)
target_link_libraries(sensor_dvl_world_test PRIVATE uvms_world)
# ---- end of the sensor model tests ----------------------------------------------------------
