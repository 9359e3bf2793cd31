# Control-law unit tests (label: control): navigation function + leader trajectory (eq8, eq9),
# the prescribed-performance estimator (eq11, performane:function, eq12, eq13), thruster
# allocation, and the object-momentum observer (momen_obj, lowpass, external_estimate).
foreach(name navigation_function_test prescribed_performance_estimator_test
             thruster_allocation_test momentum_observer_test)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE uvms_ctrl_core GTest::gtest GTest::gtest_main)
  add_test(NAME control.${name} COMMAND ${name})
  set_tests_properties(control.${name} PROPERTIES LABELS control TIMEOUT 300)
endforeach()
