# Control-law unit tests (label: control): navigation function + leader trajectory (eq8, eq9),
# the prescribed-performance estimator (eq11, performane:function, eq12, eq13), thruster
# allocation, the object-momentum observer (momen_obj, lowpass, external_estimate), the
# leader's start-up ramp, and the vehicle disturbance observer (departure 14).
foreach(name navigation_function_test prescribed_performance_estimator_test
             thruster_allocation_test momentum_observer_test leader_ramp_test
             vehicle_disturbance_observer_test)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(${name} PRIVATE uvms_ctrl_core GTest::gtest GTest::gtest_main)
  add_test(NAME control.${name} COMMAND ${name})
  set_tests_properties(control.${name} PROPERTIES LABELS control TIMEOUT 300)
endforeach()

# Tests that read the scenario files (uvms_vehicle_controller: the config loader): the adaptive
# impedance law in closed loop with the configured gains (eq32-eq38, eq10a-eq10c), and the
# controller config loader (leader/follower, mission, c_i).
foreach(name impedance_controller_test controller_config_test follower_rotation_test
             controller_models_test)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(${name} PRIVATE uvms_vehicle_controller GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE UVMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             UVMS_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_test(NAME control.${name} COMMAND ${name})
  set_tests_properties(control.${name} PROPERTIES LABELS control TIMEOUT 300)
endforeach()

# The real uvms_ctrl binary: what it subscribes to, and its refusal of an unknown vehicle.
add_executable(ctrl_subscriptions_test ctrl_subscriptions_test.cc)
target_link_libraries(ctrl_subscriptions_test PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(ctrl_subscriptions_test PRIVATE
                           UVMS_CTRL_PATH="$<TARGET_FILE:uvms_ctrl>"
                           UVMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(ctrl_subscriptions_test uvms_ctrl)
add_test(NAME control.ctrl_subscriptions_test COMMAND ctrl_subscriptions_test)
set_tests_properties(control.ctrl_subscriptions_test PROPERTIES LABELS control TIMEOUT 60)
