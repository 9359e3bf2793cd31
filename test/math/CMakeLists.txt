# Unit tests of uvms_common (label: math). Run with: ctest -L math
include(GoogleTest)

foreach(name rotation_test euler_jacobian_test grasp_test orientation_error_test
             uvms_kinematics_test uvms_kinematics_alloc_test placement_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE uvms_common GTest::gtest_main)
  # test_utilities/eigen_compare.h
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  gtest_discover_tests(${name}
    TEST_PREFIX "math."
    PROPERTIES LABELS math)
endforeach()
